// escape_goal with a choice of targets (goal_escape.hpp): the escape of a held motion goal aims at
// where the goal's motion ends when the limb can get there free, else at the frame's own target
// (collision_filter.cpp, watch_goals; ProposedFrame::final_constraints).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "posture/avoidance_model.hpp"
#include "posture/collision_filter.hpp"
#include "posture/goal_escape.hpp"
#include "posture/graph_file.hpp"
#include "posture/kinematics.hpp"
#include "posture/motion_library.hpp"
#include "posture/scene.hpp"
#include "posture/timeline.hpp"

using namespace posture;

namespace {

// The right hand in the box of data/scenes/trap_box.json (open towards the figure), as in
// test_avoid_escape.cpp's EscapePathIsThePosesItsChecksFoundFree.
struct HandInBox {
  Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  Scene s = load_scene(POSTURE_DATA_DIR "/scenes/trap_box.json");
  Eigen::VectorXd stuck = f.neutral();
  HandInBox() {
    stuck[f.dof_id("right_shoulder_flex")] = 1.2;
    stuck[f.dof_id("right_shoulder_abduct")] = 0.0;
  }
  IkConstraint palm_to(const Eigen::Vector3d& target) const {
    return IkConstraint::point_to_point(f, "right_palm", target, JointSet::chain("right_clavicle"));
  }
};

const Eigen::Vector3d kAboveLid(0.57, -0.18, 1.55);    // reachable, free: above the lid
const Eigen::Vector3d kBeyondReach(2.5, -0.18, 1.20);  // 2.5 m ahead: no arm gets there

void expect_same_escape(const GoalEscapeResult& a, const GoalEscapeResult& b) {
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.which, b.which);
  EXPECT_EQ(a.cells_checked, b.cells_checked);
  EXPECT_EQ(a.search_checks, b.search_checks);
  EXPECT_EQ(a.goal_error, b.goal_error);
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i], b.path[i]) << "path pose " << i;
}

// The trap transit (Stand -> Hand over Box, arc u, data/scenes/hand_in_box.json) through the library.
struct TrapTransit {
  std::string data = POSTURE_DATA_DIR;
  Figure figure = load_figure(data + "/figures/human.json");
  PostureGraph graph = load_posture_graph(data + "/graphs/hand_in_box.json");
  MotionLibrary lib{figure, load_body_map(figure, data + "/postures/body.json"), graph,
                    seat_from_scene(data + "/scenes/hand_in_box.json"), data};
  Scene scene = load_scene(data + "/scenes/hand_in_box.json");
  Trajectory run(PoseFilter* filter) const {
    return run_arcs(lib, {*graph.arc_by_letter("u")}, lib.start_pose(graph.resolve("Stand", "from"), scene.figure_root), {},
                    filter);
  }
};

}  // namespace

// A first target the arm can reach free is aimed at: the escape is the one-target escape towards
// it (same walk, same goal configuration, same search, same path).
TEST(GoalEscapeAims, AimsAtTheFirstTargetWithAFreeGoalConfiguration) {
  HandInBox h;
  BodyProximity body(h.f, &h.s);
  ASSERT_TRUE(body.evaluate(h.stuck).free);
  const IkConstraint above = h.palm_to(kAboveLid), beyond = h.palm_to(kBeyondReach);
  const std::vector<bool> dofs = above.joints.resolve(h.f, above.point.segment);
  const GoalEscapeResult one = escape_goal(body, h.stuck, above, dofs, 0.01);
  const GoalEscapeResult two = escape_goal(body, h.stuck, std::vector<IkConstraint>{above, beyond}, dofs, 0.01);
  EXPECT_EQ(two.aim, 0);
  EXPECT_EQ(one.which, "search") << "the walk does not free the hand (test_avoid_escape.cpp)";
  ASSERT_GT(one.goal_configuration.size(), 0) << "the search knew a goal configuration";
  expect_same_escape(two, one);
  EXPECT_EQ(two.goal_configuration, one.goal_configuration);
}

// A first target no goal configuration reaches (beyond the arm's reach) is passed over: the
// escape aims at the next one, as the one-target escape towards it, and counts the checks the
// unreachable target's goal configuration spent on top.
TEST(GoalEscapeAims, FallsBackWhenTheFirstTargetHasNoFreeGoalConfiguration) {
  HandInBox h;
  BodyProximity body(h.f, &h.s);
  const IkConstraint above = h.palm_to(kAboveLid), beyond = h.palm_to(kBeyondReach);
  const std::vector<bool> dofs = above.joints.resolve(h.f, above.point.segment);
  const GoalEscapeResult one = escape_goal(body, h.stuck, above, dofs, 0.01);
  const GoalEscapeResult two = escape_goal(body, h.stuck, std::vector<IkConstraint>{beyond, above}, dofs, 0.01);
  EXPECT_EQ(two.aim, 1);
  expect_same_escape(two, one);
  EXPECT_EQ(two.goal_configuration_checks, one.goal_configuration_checks)
      << "the target beyond the arm's reach is proved so (out_of_reach): no goal configuration solved for it";
  EXPECT_FALSE(one.walk_out_of_reach);
  EXPECT_FALSE(one.search_out_of_reach);
  // Alone, the unreachable target is not reached, and nothing is run for it.
  const GoalEscapeResult alone = escape_goal(body, h.stuck, beyond, dofs, 0.01);
  EXPECT_FALSE(alone.success);
  EXPECT_EQ(alone.goal_configuration.size(), 0);
  EXPECT_TRUE(alone.walk_out_of_reach);
  EXPECT_TRUE(alone.search_out_of_reach);
  EXPECT_EQ(alone.walks, 0);
  EXPECT_EQ(alone.searches, 0);
  EXPECT_EQ(alone.checks, 0);
  ASSERT_EQ(alone.path.size(), 1u);
  EXPECT_EQ(alone.path.front(), h.stuck);
}

// The reach bound is sound and not idle: targets straight ahead of the right shoulder at 0.5 to
// 1.2 m; for each one the escape calls out of reach, no pose of the arm chain (5,000 seeded random
// joint vectors within the limits, the rest of the body where it is) brings the palm within the
// tolerance of it; and the bound proves some target nearer than 1 m out of reach.
TEST(GoalEscapeAims, OutOfReachTargetsAreOutOfTheArmsReach) {
  HandInBox h;
  BodyProximity body(h.f, nullptr);  // self-collision only: the bound is about reach, not obstacles
  KinematicsData d(h.f);
  forward_kinematics(h.f, d, h.stuck);
  const Eigen::Vector3d shoulder = d.world[std::size_t(h.f.segment_index("right_upper_arm"))].translation();
  const IkConstraint probe = h.palm_to(shoulder);
  const std::vector<bool> dofs = probe.joints.resolve(h.f, probe.point.segment);
  GoalEscapeOptions o;
  o.walk.max_walks = 1;
  o.search_budget.max_checks = 50;  // the escapes' own outcome is not asserted here, only the bound
  o.goal_configuration_checks = 20;
  std::mt19937_64 rng(11);
  std::vector<Eigen::VectorXd> arms;
  for (int i = 0; i < 5000; ++i) {
    Eigen::VectorXd q = h.stuck;
    for (int k = 0; k < h.f.dof_count(); ++k)
      if (dofs[std::size_t(k)]) q[k] = h.f.q_min()[k] + double(rng() >> 11) * 0x1.0p-53 * (h.f.q_max()[k] - h.f.q_min()[k]);
    arms.push_back(q);
  }
  const double tolerance = 0.01;
  double nearest_proved = std::numeric_limits<double>::infinity();
  int proved = 0;
  for (double ahead = 0.5; ahead <= 1.2 + 1e-9; ahead += 0.05) {
    const Eigen::Vector3d target = shoulder + Eigen::Vector3d(ahead, 0.0, 0.0);
    const GoalEscapeResult r = escape_goal(body, h.stuck, h.palm_to(target), dofs, tolerance, o);
    if (!r.walk_out_of_reach) continue;
    ++proved;
    nearest_proved = std::min(nearest_proved, ahead);
    EXPECT_FALSE(r.success);
    double closest = std::numeric_limits<double>::infinity();
    for (const Eigen::VectorXd& q : arms) {
      forward_kinematics(h.f, d, q);
      closest = std::min(closest, (site_position(h.f, d, h.f.site_index("right_palm")) - target).norm());
    }
    EXPECT_GT(closest, tolerance) << "a target " << ahead << " m ahead called out of reach";
  }
  EXPECT_GT(proved, 0);
  EXPECT_LT(nearest_proved, 1.0) << "the bound proves targets under 1 m ahead out of reach";
}

TEST(GoalEscapeAims, BadInputIsRefused) {
  HandInBox h;
  BodyProximity body(h.f, &h.s);
  const IkConstraint above = h.palm_to(kAboveLid);
  const std::vector<bool> dofs = above.joints.resolve(h.f, above.point.segment);
  EXPECT_THROW(escape_goal(body, h.stuck, std::vector<IkConstraint>{}, dofs, 0.01), std::invalid_argument);
  IkConstraint elbow = IkConstraint::point_to_point(h.f, "right_elbow_tip", kAboveLid, JointSet::chain("right_clavicle"));
  EXPECT_THROW(escape_goal(body, h.stuck, std::vector<IkConstraint>{above, elbow}, dofs, 0.01), std::invalid_argument)
      << "the targets must be of one effector point";
}

// The trap transit (test_avoid_trap_transit.cpp) through the library: the reach "right hand above
// the lid" is held under the lid while its target still moves through it (frame 68 of 241); the
// escape aims at the reach's end above the lid and its first escape reaches it (aimed at the moving
// target, as before session 12, that escape failed and a second one 10 frames later reached).
TEST(GoalEscapeAims, TrapTransitsFirstEscapeAimsAtTheReachsEndAndReachesIt) {
  const TrapTransit trap;
  const Figure& figure = trap.figure;
  AvoidanceOptions o;
  o.walk.seed = 3;
  CollisionFilter filter(figure, &trap.scene, o);
  const Trajectory t = trap.run(&filter);
  const AvoidanceStats& s = filter.stats();
  ASSERT_FALSE(s.goal_escape_log.empty()) << "the reach is held and escaped";
  const GoalEscapeRecord& first = s.goal_escape_log.front();
  EXPECT_EQ(first.goal, "right hand above the lid");
  EXPECT_TRUE(first.final_target) << "aimed at where the reach ends";
  EXPECT_TRUE(first.success) << "and reached it";
  EXPECT_EQ(s.goal_escapes, s.goal_escapes_succeeded) << "no escape failed";
  EXPECT_EQ(s.frames_colliding, 0);
  EXPECT_GT(s.frames_following, 10);
  // The hand ends at the reach's end (the pelvis where that reach starts + [0.50, -0.20, 0.72]).
  KinematicsData d(figure);
  forward_kinematics(figure, d, t.frames[std::size_t(std::lround(2.0 * t.fps)) - 1].q);
  const Eigen::Vector3d end = d.world[0].translation() + Eigen::Vector3d(0.50, -0.20, 0.72);
  forward_kinematics(figure, d, t.frames.back().q);
  EXPECT_LT((site_position(figure, d, figure.site_index("right_palm")) - end).norm(), 0.01);
}

// An exception thrown from inside an escape (here from its check callback, 500 checks into the trap
// transit's first goal escape, in its grid search) leaves the filter whole: it propagates out of
// run_arcs, the filter can be begun again and runs the same transit to the same frames as a fresh
// filter, and is destroyed cleanly (session 13 saw a segfault in ~CollisionFilter after such an
// exception, with a header mid-edit).
TEST(GoalEscapeAims, AnExceptionFromInsideAnEscapeLeavesTheFilterWhole) {
  const TrapTransit trap;
  AvoidanceOptions o;
  o.walk.seed = 3;
  const Trajectory fresh = [&] {
    CollisionFilter plain(trap.figure, &trap.scene, o);
    return trap.run(&plain);
  }();
  struct Thrown {};
  long calls = 0;
  bool armed = true;
  o.goal_escape.on_check = [&](const Eigen::VectorXd&, bool) {
    if (armed && ++calls == 500) throw Thrown{};
  };
  auto filter = std::make_unique<CollisionFilter>(trap.figure, &trap.scene, o);
  EXPECT_THROW(trap.run(filter.get()), Thrown);
  EXPECT_EQ(calls, 500);
  EXPECT_EQ(filter->stats().goal_escapes, 0) << "the escape never returned";
  armed = false;
  const Trajectory again = trap.run(filter.get());  // run_arcs begins the filter anew
  ASSERT_EQ(again.frames.size(), fresh.frames.size());
  for (std::size_t i = 0; i < again.frames.size(); ++i) EXPECT_EQ(again.frames[i].q, fresh.frames[i].q) << "frame " << i;
  EXPECT_EQ(filter->stats().goal_escapes_succeeded, 1);
  filter.reset();
}
