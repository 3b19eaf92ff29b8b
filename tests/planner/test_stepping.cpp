// Automatic stepping (stepping.hpp): balance moves the feet when it must.
//  - The shortest step that makes the feet's polygon hold a point ahead, against a closed form.
//  - A scripted reach-and-lean too far for planted feet (data/graphs/reach_and_step.json, arc s):
//    with stepping the figure steps (the frames record it: the foot leaves the support and lands
//    ahead), is balanced on every frame and its hand gets much nearer its goal; without stepping the
//    balance behaviour holds the lean back and the hand stays short.
//  - A forward lean no balance can hold (a forward joint motion carrying the pelvis forward):
//    without stepping frames are off balance; with it a step catches the body.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "motion_fixture.hpp"
#include "posture/stepping.hpp"
#include "posture/timeline.hpp"

using namespace posture;
using posture::testing_motion::data;
using posture::testing_motion::Shipped;

namespace {

Shipped& reach_graph() {
  static Shipped s("graphs/reach_and_step.json");
  return s;
}

struct ReachRun {
  Trajectory t;
  ArcReport report;
};

ReachRun run_reach(bool stepping) {
  Shipped& s = reach_graph();
  TimelineOptions o;
  o.stepping.enabled = stepping;
  std::vector<ArcReport> reports;
  ReachRun r;
  r.t = run_arcs(*s.library, {*s.graph.arc_by_letter("s")}, s.library->reference_pose(0), o, nullptr, &reports);
  r.report = reports.at(0);
  return r;
}

// The hand's goal of arc s: its reach starts at t = 0, so the goal is 1.2 m forward, 0.2 m right
// and 0.35 m up from the pelvis of the start pose (the heading is +X).
Eigen::Vector3d reach_goal(const Shipped& s) {
  KinematicsData d(s.figure);
  forward_kinematics(s.figure, d, s.library->reference_pose(0));
  const double h = d.q[3];
  const Eigen::Vector3d p = d.world[0].translation();
  return p + Eigen::Vector3d(std::cos(h) * 1.2 + std::sin(h) * 0.2, std::sin(h) * 1.2 - std::cos(h) * 0.2, 0.35);
}

double palm_error(const Shipped& s, const Eigen::VectorXd& q) {
  KinematicsData d(s.figure);
  forward_kinematics(s.figure, d, q);
  const BodyPoint palm = BodyPoint::of_site(s.figure, s.body.arms[1].palm);
  return (world_point(d, palm.segment, palm.local) - reach_goal(s)).norm();
}

Eigen::Vector2d foot_centre(const Shipped& s, const Eigen::VectorXd& q, const std::string& foot) {
  KinematicsData d(s.figure);
  forward_kinematics(s.figure, d, q);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const auto& g = s.body.contacts[static_cast<std::size_t>(s.body.contact_index(foot))];
  for (const BodyPoint& p : g.points) c += world_point(d, p.segment, p.local).head<2>();
  return c / double(g.points.size());
}

bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

TEST(Stepping, ShortestStepAheadMatchesTheClosedForm) {
  // Two 25 x 10 cm feet side by side (x in [-0.05, 0.2], left y in [0.05, 0.15], right mirrored),
  // the point to hold 0.4 m ahead between them. Moving the left foot forward by s puts the
  // polygon's front edge through (0.2, -0.15) and (0.2 + s, 0.05); the point is `clearance`
  // inside that edge when (0.15 s - 0.2 (a - 0.2)) / sqrt(s^2 + 0.04) >= clearance.
  Shipped& s = reach_graph();
  SteppingOptions o;
  o.clearance = 0.04;
  Stepper stepper(s.figure, s.body, o);
  BehaviourState state;
  state.contacts.assign(s.body.contacts.size(), ContactState{});
  const int left = s.body.contact_index("left_foot"), right = s.body.contact_index("right_foot");
  auto corners = [](double y0, double y1) {
    return std::vector<Eigen::Vector3d>{{-0.05, y0, 0}, {0.2, y0, 0}, {0.2, y1, 0}, {-0.05, y1, 0}};
  };
  for (auto [g, y0, y1] : {std::tuple{left, 0.05, 0.15}, std::tuple{right, -0.15, -0.05}}) {
    ContactState& c = state.contacts[static_cast<std::size_t>(g)];
    c.phase = ContactState::Phase::Planted;
    c.planted = corners(y0, y1);
    ASSERT_EQ(s.body.contacts[static_cast<std::size_t>(g)].points.size(), 4u);  // the sole's corners
  }
  const double a = 0.4;
  double lo = 0.0, hi = 1.0;  // bisection on the closed form
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (lo + hi);
    ((0.15 * m - 0.2 * (a - 0.2)) / std::sqrt(m * m + 0.04) >= o.clearance ? hi : lo) = m;
  }
  const auto plan = stepper.plan_step(state, Eigen::Vector2d(a, 0.0));
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->group, left);  // a tie (both feet level): the first foot listed steps
  ASSERT_EQ(plan->targets.size(), 4u);
  const auto& before = state.contacts[static_cast<std::size_t>(left)].planted;
  const double length = plan->targets[0].x() - before[0].x();
  EXPECT_GE(length, hi - 1e-9);          // it holds the point...
  EXPECT_LT(length, hi + 0.01 + 1e-9);   // ...and is the shortest such step at 1 cm resolution
  for (std::size_t i = 0; i < 4; ++i) {  // the foot translates straight ahead
    EXPECT_NEAR(plan->targets[i].x() - before[i].x(), length, 1e-12);
    EXPECT_NEAR(plan->targets[i].y(), before[i].y(), 1e-12);
  }
  // A point behind: the step goes backward; one straight to the left: the left foot steps out
  // (the right foot may not cross over it).
  const auto back = stepper.plan_step(state, Eigen::Vector2d(-0.3, 0.0));
  ASSERT_TRUE(back);
  EXPECT_LT(back->targets[0].x(), before[0].x() - 0.1);
  const auto side = stepper.plan_step(state, Eigen::Vector2d(0.07, 0.35));
  ASSERT_TRUE(side);
  EXPECT_EQ(side->group, left);
  EXPECT_GT(side->targets[0].y(), before[0].y() + 0.1);
}

TEST(Stepping, FarReachStepsAndEndsBalancedOnEveryFrame) {
  Shipped& s = reach_graph();
  const ReachRun on = run_reach(true);
  EXPECT_GE(on.report.steps, 1);
  int off_balance = 0, step_frames = 0, one_foot = 0;
  for (const TrajectoryFrame& f : on.t.frames) {
    off_balance += f.balanced ? 0 : 1;
    bool stepping = false;
    for (const std::string& m : f.motions) stepping = stepping || m.rfind("step: ", 0) == 0;
    step_frames += stepping ? 1 : 0;
    if (stepping && (!has(f.contacts, "left_foot") || !has(f.contacts, "right_foot"))) ++one_foot;
  }
  EXPECT_EQ(off_balance, 0);
  EXPECT_GT(step_frames, 10);  // the step is in the frames: its motion is active...
  EXPECT_GT(one_foot, 5);      // ...and the stepping foot leaves the support contacts
  EXPECT_TRUE(has(on.t.frames.back().contacts, "left_foot") && has(on.t.frames.back().contacts, "right_foot"));
  // One foot ends well ahead of where it stood, and the hand reaches its goal.
  const Eigen::VectorXd& q0 = s.library->reference_pose(0);
  const double moved = std::max((foot_centre(s, on.t.frames.back().q, "left_foot") - foot_centre(s, q0, "left_foot")).norm(),
                                (foot_centre(s, on.t.frames.back().q, "right_foot") - foot_centre(s, q0, "right_foot")).norm());
  std::cout << "stepping on: " << on.report.steps << " steps, a foot moved " << moved << " m, hand "
            << palm_error(s, on.t.frames.back().q) << " m from its goal, " << step_frames << " frames stepping\n";
  EXPECT_GT(moved, 0.15);
  // The steps let the hand get well nearer its goal than planted feet allow (measured 2026-12-14:
  // 6e-11 m with the committed IK at 02:25 UTC, 0.17 m with the IK regularisation in progress,
  // against 0.27-0.28 m without stepping; docs/motion.md).
  const ReachRun planted = run_reach(false);
  EXPECT_LT(palm_error(s, on.t.frames.back().q), palm_error(s, planted.t.frames.back().q) - 0.05);
  EXPECT_TRUE(on.t.goal_reached) << on.t.note;
  // Same seed-free run, same result (no random choice).
  const ReachRun again = run_reach(true);
  EXPECT_EQ(again.t.frames.back().q, on.t.frames.back().q);
}

TEST(Stepping, WithoutSteppingTheSameReachIsHeldBackByBalance) {
  Shipped& s = reach_graph();
  const ReachRun off = run_reach(false);
  EXPECT_EQ(off.report.steps, 0);
  for (const TrajectoryFrame& f : off.t.frames) {
    EXPECT_TRUE(has(f.contacts, "left_foot") && has(f.contacts, "right_foot")) << "t = " << f.t;
    for (const std::string& m : f.motions) EXPECT_NE(m.rfind("step: ", 0), 0u);
  }
  std::cout << "stepping off: hand " << palm_error(s, off.t.frames.back().q) << " m from its goal\n";
  EXPECT_GT(palm_error(s, off.t.frames.back().q), 0.1);
}

TEST(Stepping, LeanCarriedOutIsOffBalanceWithoutSteppingAndCaughtByAStep) {
  // Arc t: a forward joint motion carries the pelvis 0.3 m forward (the IK may not move it back).
  Shipped& s = reach_graph();
  const std::size_t arc = *s.graph.arc_by_letter("t");
  int off_balance[2] = {0, 0};
  ArcReport reports[2];
  for (int stepping = 0; stepping < 2; ++stepping) {
    TimelineOptions o;
    o.stepping.enabled = stepping == 1;
    std::vector<ArcReport> r;
    const Trajectory t = run_arcs(*s.library, {arc}, s.library->reference_pose(0), o, nullptr, &r);
    for (const TrajectoryFrame& f : t.frames) off_balance[stepping] += f.balanced ? 0 : 1;
    reports[stepping] = r.at(0);
  }
  std::cout << "lean: " << off_balance[0] << " frames off balance without stepping, " << off_balance[1] << " with ("
            << reports[1].steps << " steps)\n";
  EXPECT_EQ(reports[0].steps, 0);
  EXPECT_GT(off_balance[0], 5);
  EXPECT_GE(reports[1].steps, 1);
  EXPECT_EQ(off_balance[1], 0);
}
