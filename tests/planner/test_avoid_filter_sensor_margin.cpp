// Sensor mode's conservative acceptance (sensor_margin.hpp, BodyProximityOptions::obstacle_margins):
// a flat obstacle can reach a sensor set's gap into a body part while every sensor reads free, so
// a pose is free in sensor mode only if each obstacle reading is at least its segment's gap less
// the penetration tolerance. Then no pose accepted as free penetrates a flat obstacle deeper than
// the tolerance by exact (analytic) distances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "posture/avoidance_model.hpp"
#include "posture/collision_filter.hpp"
#include "posture/sensor_margin.hpp"

using namespace posture;

namespace {

const Figure& human() {
  static const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  return f;
}

// Obstacles only: the flat top face of a large box; part-part pairs and the floor left out.
BodyProximityOptions obstacles_only(const std::string& distance) {
  BodyProximityOptions o;
  o.distance = distance;
  o.proximity.self_collision = false;
  o.proximity.include_floor = false;
  return o;
}

}  // namespace

TEST(SensorMargin, GapsArePerSegmentCachedAndBoundedBySpacing) {
  const Figure& f = human();
  const std::vector<double> a = segment_sensor_gaps(f, 0.03);
  ASSERT_EQ(a.size(), std::size_t(f.segment_count()));
  EXPECT_EQ(segment_sensor_gaps(f, 0.03), a) << "same figure, same spacing: the same gaps (cached)";
  double largest = 0.0;
  for (double g : a) {
    EXPECT_GE(g, 0.0);
    largest = std::max(largest, g);
  }
  EXPECT_GT(largest, 5e-4) << "sparse rims leave gaps of a millimetre or more at 3 cm";
  EXPECT_LT(largest, 0.03) << "never as deep as the spacing itself";
  // Denser sensors leave smaller gaps.
  const std::vector<double> fine = segment_sensor_gaps(f, 0.015);
  EXPECT_LT(*std::max_element(fine.begin(), fine.end()), largest);
}

TEST(SensorMargin, TheFilterSetsTheGapsInSensorModeOnly) {
  const Figure& f = human();
  AvoidanceOptions o;
  o.body.distance = "sensor";
  EXPECT_EQ(CollisionFilter(f, nullptr, o).options().body.obstacle_margins, segment_sensor_gaps(f, 0.03));
  o.sensor_gap_margins = false;
  EXPECT_TRUE(CollisionFilter(f, nullptr, o).options().body.obstacle_margins.empty());
  o.sensor_gap_margins = true;
  o.body.distance = "analytic";
  EXPECT_TRUE(CollisionFilter(f, nullptr, o).options().body.obstacle_margins.empty());
}

// Random orientations of the figure, each lowered onto the flat top of a large box until its
// exact clearance is a random value between -4 mm and +2 mm: with the gaps as margins no pose the
// sensors accept as free penetrates deeper than the tolerance by exact distances; without them
// some do (the sensors on a forearm's rim miss up to 3 mm).
TEST(SensorMargin, NoPoseAcceptedAsFreePenetratesAFlatObstacleBeyondTheTolerance) {
  const Figure& f = human();
  Scene scene;
  Box box;
  box.size = Eigen::Vector3d(4.0, 4.0, 1.0);
  Pose at = Pose::Identity();
  at.translation() = Eigen::Vector3d(0, 0, 0.5);  // top face at z = 1 m
  scene.obstacles.push_back({"slab", Shape{box, at}});
  BodyProximity exact(f, &scene, obstacles_only("analytic"));
  BodyProximity plain(f, &scene, obstacles_only("sensor"));
  BodyProximityOptions with = obstacles_only("sensor");
  with.obstacle_margins = segment_sensor_gaps(f, with.sensor_spacing);
  BodyProximity conservative(f, &scene, with);
  const double tol = with.penetration_tolerance;

  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), depth(-0.004, 0.002);
  int plain_accepted_deep = 0, conservative_accepted_deep = 0, accepted = 0, tried = 0;
  double worst_conservative = 1.0;
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::VectorXd q = f.neutral();
    q[3] = angle(rng);
    q[4] = 0.5 * angle(rng);
    q[5] = angle(rng);
    // Lower it onto the slab: the exact clearance moves one for one with the height while the
    // closest point stays on the top face (a few corrections converge).
    q[2] = 3.0;
    const double want = depth(rng), horizon = with.proximity.horizon;
    double c = exact.evaluate(q).clearance;
    for (int k = 0; k < 200 && c >= horizon - 1e-9; ++k) {  // 4 cm steps down to within the horizon
      q[2] -= 0.04;
      c = exact.evaluate(q).clearance;
    }
    if (c >= horizon - 1e-9) continue;
    for (int it = 0; it < 6; ++it) {
      q[2] += want - c;
      c = exact.evaluate(q).clearance;
    }
    if (std::abs(c - want) > 1e-5) continue;
    ++tried;
    const double e = exact.evaluate(q).clearance;
    if (plain.evaluate(q).free && e < -tol - 1e-6) ++plain_accepted_deep;
    if (conservative.evaluate(q).free) {
      ++accepted;
      worst_conservative = std::min(worst_conservative, e);
      if (e < -tol - 1e-6) ++conservative_accepted_deep;
    }
  }
  ASSERT_GT(tried, 200) << "most poses are placed at their clearance";
  EXPECT_GT(accepted, 20) << "the margins still accept the poses that clear the slab";
  EXPECT_GT(plain_accepted_deep, 0) << "without the margins some accepted poses penetrate beyond the tolerance";
  EXPECT_EQ(conservative_accepted_deep, 0) << "worst accepted exact clearance " << worst_conservative << " m";
  std::printf("sensor margins: %d poses placed, %d accepted with margins (worst exact %.5f m), %d accepted too deep without\n",
              tried, accepted, worst_conservative, plain_accepted_deep);
}
