// ClearancePlanes (clearance_constraints.hpp): one set of planes per body pair, a segment and an
// obstacle or two segments, each replaced by its pair's newest measurement.
#include <gtest/gtest.h>

#include <cmath>

#include "posture/clearance_constraints.hpp"

using namespace posture;

namespace {

// A near pair of a sphere (radius 5 cm, centre at the origin, on segment 5) and obstacle
// `obstacle`, the sphere's witness at 5 cm along `direction` and the obstacle's `gap` beyond it.
NearPair sphere_near(int obstacle, const Eigen::Vector3d& direction, double gap) {
  NearPair p;
  p.kind = ProximityTerm::Kind::Obstacle;
  p.distance = gap;
  p.point = 0.05 * direction;
  p.other_point = (0.05 + gap) * direction;
  p.part.segment = 5;
  p.part.shape.geometry = Sphere{0.05};
  p.obstacle = obstacle;
  return p;
}

int rows_with_normal(const std::vector<IkConstraint>& rows, const Eigen::Vector3d& n) {
  int count = 0;
  for (const IkConstraint& c : rows) count += (c.normal - n).norm() < 1e-12 ? 1 : 0;
  return count;
}

}  // namespace

// A segment near two obstacles measured in two evaluations keeps the planes of both: a later
// measurement near one obstacle (the chair, a box wall) does not replace its planes against the
// other (the beam, the lid). Keyed by segment alone, the second update replaced the first.
TEST(ClearancePlanes, OneSetPerSegmentAndObstacle) {
  ClearancePlanes planes;
  BodyEvaluation near_lid, near_wall;
  near_lid.near = {sphere_near(0, Eigen::Vector3d::UnitZ(), 0.004)};
  near_wall.near = {sphere_near(3, Eigen::Vector3d::UnitX(), 0.006)};
  const int lid_rows = planes.update(near_lid);
  const int wall_rows = planes.update(near_wall);
  ASSERT_GT(lid_rows, 0);
  ASSERT_GT(wall_rows, 0);
  std::vector<IkConstraint> rows;
  planes.append_to(rows);
  EXPECT_EQ(int(rows.size()), lid_rows + wall_rows);
  EXPECT_EQ(rows_with_normal(rows, -Eigen::Vector3d::UnitZ()), lid_rows) << "the lid's planes are kept";
  EXPECT_EQ(rows_with_normal(rows, -Eigen::Vector3d::UnitX()), wall_rows);

  // The same pair measured again replaces its own planes only.
  BodyEvaluation lid_again;
  lid_again.near = {sphere_near(0, Eigen::Vector3d::UnitZ(), 0.002)};
  planes.update(lid_again);
  rows.clear();
  planes.append_to(rows);
  EXPECT_EQ(int(rows.size()), lid_rows + wall_rows);
  // The witness's row: the plane 3 mm (the margin) inside the lid's witness, now 2 mm out, not 4.
  const double margin = ClearanceConstraintOptions{}.margin;
  int newest = 0, older = 0;
  for (const IkConstraint& c : rows) {
    if ((c.normal + Eigen::Vector3d::UnitZ()).norm() > 1e-12) continue;
    newest += std::abs(c.target.z() - (0.05 + 0.002 - margin)) < 1e-12 ? 1 : 0;
    older += std::abs(c.target.z() - (0.05 + 0.004 - margin)) < 1e-12 ? 1 : 0;
  }
  EXPECT_EQ(newest, 1);
  EXPECT_EQ(older, 0);
  EXPECT_EQ(rows_with_normal(rows, -Eigen::Vector3d::UnitX()), wall_rows);
}
