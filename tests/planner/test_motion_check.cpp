// The one motion check (motion_check.hpp): a straight joint motion between two free poses is
// measured at its samples in between, against the body's penetration tolerance, the floor aside.
#include <gtest/gtest.h>

#include "posture/avoidance_model.hpp"
#include "posture/goal_escape.hpp"
#include "posture/motion_check.hpp"

using namespace posture;

namespace {

Figure human() { return load_figure(POSTURE_DATA_DIR "/figures/human.json"); }

// A 10 cm block at the standing figure's head height, at x = 0.
Scene block_scene() {
  Scene s;
  s.obstacles.push_back({"block", Shape{Box{Eigen::Vector3d(0.05, 0.05, 0.05)}, make_pose({0.0, 0.0, 1.6})}});
  return s;
}

Eigen::VectorXd standing_at(const Figure& f, double x) {
  Eigen::VectorXd q = f.neutral();
  q[0] = x;
  return q;
}

}  // namespace

TEST(MotionCheck, AMotionThroughAnObstacleBetweenTwoFreePosesIsBlocked) {
  const Figure f = human();
  const Scene s = block_scene();
  BodyProximity body(f, &s);
  const Eigen::VectorXd a = standing_at(f, -0.5), b = standing_at(f, 0.5);
  ASSERT_TRUE(body.evaluate(a).free);
  ASSERT_TRUE(body.evaluate(b).free);
  const MotionCheck m = check_motion(body, a, b, 0.01);
  EXPECT_FALSE(m.free) << "the head passes through the block";
  EXPECT_EQ(m.steps, motion_steps(a, b, 0.01));
  EXPECT_EQ(m.steps, 100);
  ASSERT_GT(m.blocked_at, 0);
  EXPECT_LT(m.blocked_at, m.steps);
  EXPECT_EQ(m.checked, m.blocked_at) << "it stops at the first impassable sample";
  EXPECT_LT(m.hit.clearance, -body.options().penetration_tolerance);
  // The sample before the hit is passable, the hit is where the evaluation says.
  EXPECT_GE(body.evaluate(motion_sample(a, b, m.blocked_at - 1, m.steps)).clearance,
            -body.options().penetration_tolerance);
  EXPECT_EQ(body.evaluate(motion_sample(a, b, m.blocked_at, m.steps)).clearance, m.hit.clearance);
  // The same motion at a coarser step is cut into fewer samples, and still hits the block.
  const MotionCheck coarse = check_motion(body, a, b, 0.05);
  EXPECT_EQ(coarse.steps, 20);
  EXPECT_FALSE(coarse.free);
}

TEST(MotionCheck, AMotionThatStaysClearIsFreeAndEverySampleBetweenIsMeasured) {
  const Figure f = human();
  const Scene s = block_scene();
  BodyProximity body(f, &s);
  const Eigen::VectorXd a = standing_at(f, -0.5), b = standing_at(f, -0.4);
  const MotionCheck m = check_motion(body, a, b, 0.01);
  EXPECT_TRUE(m.free);
  EXPECT_EQ(m.steps, 10);
  EXPECT_EQ(m.checked, 9) << "the samples strictly between a and b";
  EXPECT_EQ(m.blocked_at, -1);
  // A zero motion has one step and nothing between.
  const MotionCheck still = check_motion(body, a, a, 0.01);
  EXPECT_TRUE(still.free);
  EXPECT_EQ(still.steps, 1);
  EXPECT_EQ(still.checked, 0);
}

// The criterion: nothing measured deeper than the tolerance. The floor is not in the clearance
// (a pose sunk into it is not free, but passable: a half-space cannot be passed through).
TEST(MotionCheck, PassableIsTheClearanceAgainstTheTolerance) {
  BodyEvaluation e;
  e.free = false;  // as a foot dipping into the floor leaves it
  e.clearance = 0.01;
  EXPECT_TRUE(passable(e, 1e-3));
  e.clearance = -0.9e-3;
  EXPECT_TRUE(passable(e, 1e-3));
  e.clearance = -1.1e-3;
  EXPECT_FALSE(passable(e, 1e-3));
  e.free = true;
  EXPECT_FALSE(passable(e, 1e-3)) << "the clearance decides, not the free flag";
}
