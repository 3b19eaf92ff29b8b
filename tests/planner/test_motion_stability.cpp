// With the regularised per-frame IK (IkOptions::regularization, TimelineOptions::regularized_ik)
// the motion is a continuous function of its inputs (issue 4): a change of the size of rounding
// errors in the figure changes the frames of a whole transit by rounding-sized amounts, not by a
// different choice of motion. Without it (default_ik), multiplying the head's mass by (1 + 1e-9)
// changes Stand -> Prone joints by up to 2.9 rad, and in arc a (both feet planted, a left-right
// symmetric squat) the centre of mass swings 12 cm sideways over the foot rounding chose.
// Not yet covered: an asymmetric 1e-9 rad change of the start pose still grows to 0.05 rad in
// arc a (docs/kinematics.md).
#include <gtest/gtest.h>

#include <cmath>

#include "motion_fixture.hpp"
#include "posture/timeline.hpp"
#include "posture/transition_matrix.hpp"

using namespace posture;
using posture::testing_motion::data;
using posture::testing_motion::shipped;

namespace {

constexpr double kRoundingBound = 1e-4;  // rad (m for the root's position), every DOF, every frame

TimelineOptions regularized() {
  TimelineOptions o;
  o.ik = TimelineOptions::regularized_ik();
  return o;
}

std::vector<std::size_t> stand_to_prone(const PostureGraph& g) {
  return transit(TransitionMatrix(g), g.resolve("Stand", ""), g.resolve("Prone", ""));
}

struct FrameDifference {
  double largest = 0.0;
  std::size_t frame = 0;
  std::string dof;
};

FrameDifference compare(const Figure& f, const Trajectory& a, const Trajectory& b) {
  FrameDifference out;
  for (std::size_t i = 0; i < a.frames.size() && i < b.frames.size(); ++i) {
    Eigen::Index d = 0;
    const double x = (a.frames[i].q - b.frames[i].q).cwiseAbs().maxCoeff(&d);
    if (x > out.largest) out = {x, i, f.dof_names()[static_cast<std::size_t>(d)]};
  }
  return out;
}

}  // namespace

TEST(MotionStability, StandToProneIgnoresARoundingSizedChangeOfTheHeadMass) {
  auto& s = shipped();
  const std::vector<std::size_t> arcs = stand_to_prone(s.graph);
  const Eigen::VectorXd q0 = s.library->reference_pose(s.graph.resolve("Stand", ""));
  const Trajectory base = run_arcs(*s.library, arcs, q0, regularized());

  // The same figure with the head 1e-9 heavier (its own library: every reference pose solved again).
  Figure heavier = s.figure;
  heavier.segments[static_cast<std::size_t>(heavier.segment("head"))].mass *= 1.0 + 1e-9;
  heavier.finalize();
  MotionLibrary library(heavier, load_body_map(heavier, data("postures/body.json")), s.graph, Seat{},
                        std::string(POSTURE_DATA_DIR));
  const Trajectory other = run_arcs(library, arcs, q0, regularized());

  ASSERT_EQ(base.frames.size(), other.frames.size());
  ASSERT_GT(base.frames.size(), 200u);
  const FrameDifference d = compare(s.figure, base, other);
  EXPECT_LT(d.largest, kRoundingBound) << d.dof << " differs by " << d.largest << " at frame " << d.frame << " (arc "
                                       << base.frames[d.frame].arc << ")";
  RecordProperty("largest_difference_rad", std::to_string(d.largest));
}

TEST(MotionStability, SymmetricSquatKeepsTheCentreOfMassBetweenTheFeet) {
  // Arc a (Stand -> Squat) plants both feet and moves only the pelvis and the torso in the
  // sagittal plane: the centre of mass has no reason to leave the line midway between the feet.
  auto& s = shipped();
  const auto arc = s.graph.arc_by_letter("a");
  ASSERT_TRUE(arc);
  const Eigen::VectorXd& q0 = s.library->reference_pose(s.graph.resolve("Stand", ""));
  const Trajectory t = run_arcs(*s.library, {*arc}, q0, regularized());
  KinematicsData k(s.figure);
  forward_kinematics(s.figure, k, q0);
  const Eigen::Vector3d left = site_position(s.figure, k, s.figure.site_index("left_sole"));
  const Eigen::Vector3d right = site_position(s.figure, k, s.figure.site_index("right_sole"));
  const Eigen::Vector2d mid = 0.5 * (left + right).head<2>();
  const Eigen::Vector2d across = Eigen::Vector2d(left.x() - right.x(), left.y() - right.y()).normalized();
  double worst = 0.0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < t.frames.size(); ++i) {
    const double side = std::abs(across.dot(t.frames[i].com.head<2>() - mid));
    if (side > worst) {
      worst = side;
      at = i;
    }
  }
  EXPECT_LT(worst, 0.02) << "the COM is " << 100 * worst << " cm to the side of the mid-feet line at frame " << at;
  RecordProperty("largest_sideways_cm", std::to_string(100 * worst));
}
