// escape_goal with a choice of targets (goal_escape.hpp): the escape of a held motion goal aims at
// where the goal's motion ends when the limb can get there free, else at the frame's own target
// (collision_filter.cpp, watch_goals; ProposedFrame::final_constraints).
#include <gtest/gtest.h>

#include <cmath>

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
  EXPECT_GT(two.goal_configuration_checks, one.goal_configuration_checks)
      << "the unreachable target's goal configuration was tried first";
  // Alone, the unreachable target is not reached.
  const GoalEscapeResult alone = escape_goal(body, h.stuck, beyond, dofs, 0.01);
  EXPECT_FALSE(alone.success);
  EXPECT_EQ(alone.goal_configuration.size(), 0);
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
  const std::string data = POSTURE_DATA_DIR;
  const Figure figure = load_figure(data + "/figures/human.json");
  const PostureGraph graph = load_posture_graph(data + "/graphs/hand_in_box.json");
  MotionLibrary lib(figure, load_body_map(figure, data + "/postures/body.json"), graph,
                    seat_from_scene(data + "/scenes/hand_in_box.json"), data);
  const Scene scene = load_scene(data + "/scenes/hand_in_box.json");
  const std::size_t u = *graph.arc_by_letter("u");
  AvoidanceOptions o;
  o.walk.seed = 3;
  CollisionFilter filter(figure, &scene, o);
  const Trajectory t = run_arcs(lib, {u}, lib.start_pose(graph.resolve("Stand", "from"), scene.figure_root), {}, &filter);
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
