// Escapes inside a transit (paper section 4.4) on data/scenes/shelf_reach.json: the figure squats
// (Stand -> Squat, arc a) and its right hand, rising forward to chest height, comes up under a
// shelf board. Each run is `posture transit` as a user runs it; every frame is re-checked here,
// independently of the filter: the whole body against the scene and itself with a fresh analytic
// BodyProximity, the straight motion between consecutive frames sampled every 0.01 rad (five
// times finer than the filter's own motion check; the floor aside, which a motion between two
// poses above it cannot pass through), and the
// palm against the reach's goal (the pelvis where the reach starts + [0.45, -0.2, 0.3], from
// data/motions/a_stand_to_squat.json).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "posture/avoidance_model.hpp"
#include "posture/goal_escape.hpp"
#include "posture/kinematics.hpp"
#include "posture/trajectory_io.hpp"
#include "planner/reach_recheck.hpp"
#include "support/cli_run.hpp"

using namespace posture;

namespace {

const char* kScene = POSTURE_DATA_DIR "/scenes/shelf_reach.json";

struct ShelfRun {
  int code = -1;
  std::string out;
  Trajectory t;
  int penetrating = 0;        // frames with a pair deeper than 1 mm
  int blocked_moves = 0;      // frame-to-frame motions that pass through something (deeper than 1 mm)
  int escape_frames = 0;      // frames recording an escape
  double final_goal_error = 1e9;
  std::string file;
};

ShelfRun run(const std::string& args, const std::string& tag) {
  ShelfRun r;
  r.file = ::testing::TempDir() + "/shelf_" + tag + ".json";
  std::filesystem::remove(r.file);
  const auto cli = test::posture_cli_merged("transit --from Stand --to Squat --scene " + std::string(kScene) + " " +
                                            args + " --out " + r.file);
  r.code = cli.code;
  r.out = cli.out;
  if (!std::filesystem::exists(r.file)) return r;
  r.t = read_trajectory(r.file);
  // The reach "right arm forward" starts at 0.3 s.
  const test::ReachRecheck c = test::recheck_reach(r.t, kScene, 0.3, Eigen::Vector3d(0.45, -0.2, 0.3));
  r.penetrating = c.penetrating;
  r.blocked_moves = c.blocked_moves;
  r.escape_frames = c.escape_frames;
  r.final_goal_error = c.final_error;
  return r;
}

}  // namespace

TEST(AvoidEscape, WithoutAvoidanceTheHandGoesThroughTheShelf) {
  const ShelfRun off = run("--avoid off", "off");
  ASSERT_EQ(off.code, 0) << off.out;
  EXPECT_GT(off.penetrating, 5) << "the hand rises through the board";
  EXPECT_LT(off.final_goal_error, 0.01) << "and reaches its goal above it";
}

// Full avoidance: no frame penetrates, and the held reach is detected and escaped (the walk or
// the search runs and is recorded in the frames and the summary). Where the hand ends is printed,
// not asserted: it changes with the motion data (see docs/avoidance.md).
TEST(AvoidEscape, FullAvoidanceDetectsTheHeldReachAndRunsTheEscapes) {
  const ShelfRun full = run("--avoid full --seed 5", "full");
  ASSERT_FALSE(full.t.frames.empty()) << full.out;
  EXPECT_EQ(full.penetrating, 0) << "no frame penetrates";
  EXPECT_EQ(full.blocked_moves, 0) << "no move between two frames passes through the board";
  EXPECT_GT(full.escape_frames, 0) << "the walk or the search ran (recorded in the frames)";
  for (const TrajectoryFrame& f : full.t.frames) EXPECT_TRUE(f.balanced) << "frame at " << f.t << " s";
  EXPECT_NE(full.out.find("motion goals escaped"), std::string::npos) << full.out;
  EXPECT_EQ(full.out.find(" 0 random walks"), std::string::npos) << full.out;
  std::printf("shelf full: final palm error %.4f m, %d escape frames\n", full.final_goal_error, full.escape_frames);
}

TEST(AvoidEscape, ReactiveRunsNoEscape) {
  const ShelfRun reactive = run("--avoid reactive", "reactive");
  ASSERT_FALSE(reactive.t.frames.empty()) << reactive.out;
  EXPECT_EQ(reactive.penetrating, 0);
  EXPECT_EQ(reactive.blocked_moves, 0) << "no move between two frames passes through the board";
  EXPECT_EQ(reactive.escape_frames, 0);
  EXPECT_NE(reactive.out.find("0 random walks, 0 searches"), std::string::npos) << reactive.out;
}

TEST(AvoidEscape, SameSeedSameFrames) {
  const ShelfRun a = run("--avoid full --seed 5", "seed_a");
  const ShelfRun b = run("--avoid full --seed 5", "seed_b");
  ASSERT_EQ(a.t.frames.size(), b.t.frames.size());
  for (std::size_t i = 0; i < a.t.frames.size(); ++i) {
    EXPECT_EQ(a.t.frames[i].q, b.t.frames[i].q) << "frame " << i;
    EXPECT_EQ(a.t.frames[i].escape, b.t.frames[i].escape) << "frame " << i;
  }
}

// escape_goal alone, from the first held pose of the full run, towards a target just above the
// board: whatever it reaches, its path is collision-free, in steps of at most 0.05 rad, moves the
// arm chain only, and ends no farther from the target than it started.
TEST(AvoidEscape, EscapeGoalReturnsAFreePathToTheTarget) {
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const ShelfRun full = run("--avoid full --seed 5", "unit");
  ASSERT_FALSE(full.t.frames.empty());
  // The first frame whose hand is held under the board: the frame before the first escape.
  std::size_t first = 0;
  while (first < full.t.frames.size() && full.t.frames[first].escape.empty()) ++first;
  ASSERT_GT(first, 0u);
  ASSERT_LT(first, full.t.frames.size());
  const Eigen::VectorXd stuck = full.t.frames[first].q;
  const Scene s = load_scene(kScene);
  BodyProximity body(f, &s);
  ASSERT_TRUE(body.evaluate(stuck).free);
  KinematicsData d(f);
  forward_kinematics(f, d, stuck);
  const Eigen::Vector3d palm = site_position(f, d, f.site_index("right_palm"));
  const Eigen::Vector3d target(palm.x() + 0.1, palm.y(), 1.12);  // just above the board (top 1.04 m)
  IkConstraint goal = IkConstraint::point_to_point(f, "right_palm", target, JointSet::chain("right_clavicle"));
  const std::vector<bool> dofs = goal.joints.resolve(f, goal.point.segment);
  const GoalEscapeResult r = escape_goal(body, stuck, goal, dofs, 0.03);
  EXPECT_GT(r.walks, 0);
  if (!r.success) {
    EXPECT_EQ(r.searches, 1) << "a failed walk is followed by the search";
  }
  EXPECT_LE(r.goal_error, r.start_error + 1e-12);
  if (r.success) {
    EXPECT_LE(r.goal_error, 0.03);
  }
  ASSERT_GE(r.path.size(), 1u);
  EXPECT_EQ(r.path.front(), stuck);
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    EXPECT_LE((r.path[i] - r.path[i - 1]).lpNorm<Eigen::Infinity>(), 0.05 + 1e-9);
    EXPECT_TRUE(body.evaluate(r.path[i]).free) << "path pose " << i;
    for (int k = 0; k < f.dof_count(); ++k)
      if (!dofs[std::size_t(k)]) {
        EXPECT_EQ(r.path[i][k], stuck[k]) << "only the arm chain moves";
      }
  }
  forward_kinematics(f, d, r.path.back());
  EXPECT_NEAR((site_position(f, d, f.site_index("right_palm")) - target).norm(), r.goal_error, 1e-9);
}

// resample_path cuts each segment into exactly motion_sample's poses (no other pose), keeps the
// corners exactly (from a non-zero start, where a + 1.0·(b − a) can differ from b by rounding), a
// path already within the step comes back unchanged (the filter plays it pose by pose), and a
// segment a hair longer than a whole number of steps is not given an extra pose.
TEST(AvoidEscape, ResampledPathKeepsItsCornersExactly) {
  const double step = 0.05;
  Eigen::VectorXd a(4), b(4), c(4);
  a << 0.1234567, -0.7654321, 0.108, 0.3;
  b = a;
  b[0] += 0.3 * (1 + 1e-12);  // 6 steps of 0.05 (plus rounding)
  b[1] -= 0.1;
  b[2] -= 0.233;              // 0.108 + (b - 0.108) is not b here
  b[3] += 0.02;
  c = b;
  c[0] += 0.01;  // one step
  c[2] += 0.04;
  ASSERT_NE(a + 1.0 * (b - a), b) << "the corner case this test is about (pick other numbers if rounding hides it)";
  const std::vector<Eigen::VectorXd> out = resample_path({a, b, c}, step);
  ASSERT_EQ(motion_steps(a, b, step), 6);
  ASSERT_EQ(motion_steps(b, c, step), 1);
  ASSERT_EQ(out.size(), 1u + 6u + 1u);
  EXPECT_EQ(out.front(), a);
  for (int k = 1; k <= 6; ++k) EXPECT_EQ(out[std::size_t(k)], motion_sample(a, b, k, 6)) << k;
  EXPECT_EQ(out[6], b) << "corners are kept exactly";
  EXPECT_EQ(out.back(), c);
  for (std::size_t i = 1; i < out.size(); ++i)
    EXPECT_LE((out[i] - out[i - 1]).lpNorm<Eigen::Infinity>(), step * (1 + 1e-9));
  EXPECT_EQ(resample_path(out, step), out) << "a path already within the step is returned as it is";
  EXPECT_EQ(resample_path(out, 2 * step), out) << "and at a coarser step too (the filter plays it pose by pose)";
}

// escape_goal returns exactly the poses its motion checks found free, run on the trap box
// (data/scenes/trap_box.json: the right hand in a box open towards the figure, the target above
// the lid), with a recording check: every pose of the returned path after the stuck pose is one
// the escape checked and found free (bit for bit), and the path ends exactly where the escape
// measured its goal error (the corner the walk or the search ended at, not a rounded copy of it).
TEST(AvoidEscape, EscapePathIsThePosesItsChecksFoundFree) {
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Scene s = load_scene(POSTURE_DATA_DIR "/scenes/trap_box.json");
  BodyProximity body(f, &s);
  Eigen::VectorXd stuck = f.neutral();
  stuck[f.dof_id("right_shoulder_flex")] = 1.2;  // the hand in the box (as test_escape_trap.cpp)
  stuck[f.dof_id("right_shoulder_abduct")] = 0.0;
  ASSERT_TRUE(body.evaluate(stuck).free);
  IkConstraint goal = IkConstraint::point_to_point(f, "right_palm", Eigen::Vector3d(0.57, -0.18, 1.55),
                                                   JointSet::chain("right_clavicle"));
  const std::vector<bool> dofs = goal.joints.resolve(f, goal.point.segment);
  std::vector<Eigen::VectorXd> found_free;
  GoalEscapeOptions o;
  o.on_check = [&](const Eigen::VectorXd& q, bool free) {
    if (free) found_free.push_back(q);
  };
  const GoalEscapeResult r = escape_goal(body, stuck, goal, dofs, 0.01, o);
  ASSERT_GT(r.path.size(), 2u) << "the escape moved (walk or search)";
  EXPECT_EQ(r.which, "search") << "the search ran (the random walk does not free the hand)";
  EXPECT_LT(r.goal_error, r.start_error) << "the search's path brings the palm nearer the target";
  EXPECT_EQ(r.path.front(), stuck);
  for (std::size_t i = 1; i < r.path.size(); ++i)  // the checked poses are the motion's samples
    EXPECT_LE((r.path[i] - r.path[i - 1]).lpNorm<Eigen::Infinity>(), 0.05 + 1e-12) << "path step " << i;
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    bool checked = false;
    for (const Eigen::VectorXd& q : found_free) checked = checked || q == r.path[i];
    EXPECT_TRUE(checked) << "path pose " << i << " of " << r.path.size() << " was never checked free";
  }
  KinematicsData d(f);
  forward_kinematics(f, d, r.path.back());
  EXPECT_EQ((site_position(f, d, f.site_index("right_palm")) - goal.target).norm(), r.goal_error)
      << "the path ends exactly at the pose whose goal error was measured";
}
