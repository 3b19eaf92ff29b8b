// Support contacts as allowed touches (collision_filter.hpp, AllowedTouch), with mesh depth on
// (BodyProximityOptions::default_proximity): the seated figure's thighs sit 1.6 cm inside the
// chair's seat mesh; while the buttocks contact is planted on the seat that is not corrected,
// but the same pose without the planted contact is, and so is a hand pushed into the chair back.
#include <gtest/gtest.h>

#include <cstdlib>

#include "posture/behaviour_state.hpp"
#include "posture/collision_filter.hpp"
#include "posture/kinematics.hpp"
#include "posture/trajectory_io.hpp"

using namespace posture;

namespace {

const char* kScene = POSTURE_DATA_DIR "/scenes/chair_low_beam.json";

// The seated pose: frame 0 of Sit on Chair -> Stand without avoidance.
Eigen::VectorXd seated_pose() {
  const std::string out = ::testing::TempDir() + "/touch_seated.json";
  const std::string cmd = std::string(POSTURE_CLI) + " --quiet transit --from \"Sit on Chair\" --to Stand --scene " +
                          kScene + " --avoid off --out " + out;
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  return read_trajectory(out).frames.at(0).q;
}

// The buttocks contact planted on the seat top under the pelvis (as build_constraints plants it).
IkConstraint seat_contact(const Figure& f, const Eigen::VectorXd& q) {
  KinematicsData d(f);
  forward_kinematics(f, d, q);
  IkConstraint k;
  k.name = "buttocks planted";
  k.point.segment = f.segment_index("pelvis");
  k.target = Eigen::Vector3d(d.world[std::size_t(k.point.segment)].translation().x(), 0.0, 0.45);
  k.point.local = d.world[std::size_t(k.point.segment)].inverse() * k.target;
  k.weight = kWeightSupport;
  k.is_support = true;
  return k;
}

FrameVerdict filter_once(const Figure& f, const Scene& s, const Eigen::VectorXd& q,
                         const std::vector<IkConstraint>& constraints) {
  AvoidanceOptions o;
  o.mode = AvoidMode::Reactive;
  CollisionFilter filter(f, &s, o);
  filter.begin(f, q);
  const std::vector<bool> free(std::size_t(f.dof_count()), true);
  ProposedFrame fr{0, 0.0, 0, &f, &q, &q, &constraints, &free};
  return filter.accept(fr);
}

double chair_depth(BodyProximity& body, const Eigen::VectorXd& q, int segment) {
  body.evaluate(q);
  double d = 1.0;
  for (const ProximityTerm& t : body.report().terms)
    if (t.kind == ProximityTerm::Kind::Obstacle && body.shape_segment(t.shape) == segment) d = std::min(d, t.distance);
  return d;
}

// The figure seated on the chair of the Figs. 9-11 scene, with a checker that has no touches.
struct AvoidSupportTouch : ::testing::Test {
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Scene s = load_scene(kScene);
  const Eigen::VectorXd seated = seated_pose();
  BodyProximity body{f, &s, {}};
};

}  // namespace

TEST_F(AvoidSupportTouch, PlantedSeatContactIsLeftAloneWithoutItTheThighsArePushedOut) {
  const Eigen::VectorXd& q = seated;
  const int thigh = f.segment_index("right_thigh");
  const double depth = chair_depth(body, q, thigh);
  EXPECT_LT(depth, -5e-3) << "with mesh depth the seated thigh is measured inside the seat";
  EXPECT_GT(depth, -AvoidanceOptions{}.support_depth) << "within the allowed touch";

  const FrameVerdict kept = filter_once(f, s, q, {seat_contact(f, q)});
  EXPECT_LT((kept.q - q).norm(), 1e-12) << "the seated pose is accepted as it is";
  EXPECT_GE(kept.clearance, -1e-3);

  const FrameVerdict pushed = filter_once(f, s, q, {});
  EXPECT_GT((pushed.q - q).norm(), 1e-3) << "without the planted contact the thigh in the seat is a collision";
  EXPECT_GE(pushed.clearance, -1e-3);
}

TEST_F(AvoidSupportTouch, HandInTheChairBackIsCorrectedWhileSeated) {
  const int hand = f.segment_index("right_hand");
  // Swing the right shoulder back (deterministic scan) to the angle that puts the hand deepest
  // into the chair back, the rest of the body seated.
  const Segment& arm = f.segments[std::size_t(f.segment_index("right_upper_arm"))];
  Eigen::VectorXd q = seated;
  double best = 1.0;
  KinematicsData d(f);
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 8; ++j) {
      Eigen::VectorXd x = seated;
      x[arm.first_dof] = -3.0 + 0.2 * i;
      x[arm.first_dof + 1] = -1.0 + 0.25 * j;
      forward_kinematics(f, d, x);
      if (d.world[std::size_t(hand)].translation().x() > -0.15) continue;  // the back, not the seat
      const double depth = chair_depth(body, x, hand);
      if (depth < best) best = depth, q = x;
    }
  ASSERT_LT(best, -0.005) << "the scan found the hand inside the chair back";

  const FrameVerdict v = filter_once(f, s, q, {seat_contact(f, q)});
  EXPECT_GT((v.q - q).norm(), 1e-3) << "a hand in the chair is not an allowed touch";
  EXPECT_GE(v.clearance, -1e-3) << "the accepted pose is free";
  BodyProximity check(f, &s, {});
  EXPECT_GT(chair_depth(check, v.q, hand), -1e-3) << "the hand is out of the chair back";
}

// The goal escape measures with the frame's allowed touches: seated, the right thigh rests 1.6 cm
// inside the seat mesh; an escape moving the right leg (its knee 3 cm outwards) can only move
// where the thigh may stay in the seat. With the seat touches it finds a
// path (every pose free for the checker with those touches); without them no pose of the leg is
// free and it finds none.
TEST_F(AvoidSupportTouch, GoalEscapeKeepsTheFramesAllowedTouches) {
  const Eigen::VectorXd& q = seated;
  KinematicsData d(f);
  forward_kinematics(f, d, q);
  const Eigen::Vector3d knee = site_position(f, d, f.site_index("right_knee_front"));
  const IkConstraint goal = IkConstraint::point_to_point(f, "right_knee_front", knee + Eigen::Vector3d(0.0, -0.03, 0.0),
                                                         JointSet::chain("right_thigh"));
  GoalEscapeOptions small;  // each check measures the thighs' mesh depth: a small budget
  small.walk.max_walks = 3;
  small.search_budget.max_checks = 100;
  const std::vector<bool> dofs = goal.joints.resolve(f, goal.point.segment);
  const double depth = AvoidanceOptions{}.support_depth;
  BodyProximity touching(f, &s, {});
  touching.set_allowed_touches({{f.segment_index("pelvis"), "chair", depth},
                                {f.segment_index("left_thigh"), "chair", depth},
                                {f.segment_index("right_thigh"), "chair", depth}});
  ASSERT_TRUE(touching.evaluate(q).free) << "seated, with the seat touches";
  ASSERT_FALSE(body.evaluate(q).free) << "seated, without them";

  const GoalEscapeResult with = escape_goal(touching, q, goal, dofs, 0.01, small);
  EXPECT_TRUE(with.success) << "goal error " << with.goal_error;
  ASSERT_GT(with.path.size(), 1u);
  for (const Eigen::VectorXd& p : with.path) EXPECT_TRUE(touching.evaluate(p).free);
  forward_kinematics(f, d, with.path.back());
  EXPECT_LE((site_position(f, d, f.site_index("right_knee_front")) - goal.target).norm(), 0.01);

  const GoalEscapeResult without = escape_goal(body, q, goal, dofs, 0.01, small);
  EXPECT_FALSE(without.success);
  EXPECT_EQ(without.path.size(), 1u) << "no free pose to go to";
}
