// The timeline end to end (Stand -> Prone, the 10-posture graph), the PoseFilter hook that
// collision avoidance plugs into, and the motion semantics (implicit start, blending by the solver).
#include <gtest/gtest.h>

#include "motion_fixture.hpp"
#include "posture/timeline.hpp"
#include "posture/transition_matrix.hpp"

using namespace posture;
using posture::testing_motion::data;
using posture::testing_motion::shipped;

namespace {
std::vector<std::size_t> path(const PostureGraph& g, const char* from, const char* to) {
  return transit(TransitionMatrix(g), g.resolve(from, "from"), g.resolve(to, "to"));
}
}  // namespace

TEST(Timeline, StandToProneEndToEnd) {
  auto& s = shipped();
  const auto arcs = path(s.graph, "Stand", "Prone");
  ASSERT_EQ(arcs.size(), 5u);  // a e k m o
  const Trajectory t = run_arcs(*s.library, arcs, s.library->reference_pose(0));
  double total = 0;
  for (std::size_t a : arcs) total += s.library->sequence(a).duration;
  // The data's durations, and the frames arc o's measured releases wait for the COM (1/30 s each).
  EXPECT_GE(t.frames.back().t, total - 1e-9);
  EXPECT_LE(t.frames.back().t, total + 1.0);
  EXPECT_NEAR(t.frames.back().t, double(t.frames.size() - 1) / 30.0, 1e-9);
  EXPECT_EQ(t.dof_names, s.figure.dof_names());
  for (std::size_t i = 1; i < t.frames.size(); ++i) EXPECT_GT(t.frames[i].t, t.frames[i - 1].t);
  std::string arcs_seen;
  for (const auto& f : t.frames)
    if (arcs_seen.empty() || arcs_seen.back() != f.arc[0]) arcs_seen += f.arc;
  EXPECT_EQ(arcs_seen, "aekmo");
}

// Chained arcs used to drift here (each arc's landing contacts went wherever the solver put them,
// and arc o ended 1.7 cm / 0.18 rad off Prone); landing contacts now go to the target posture's
// reference layout (contact_layout.hpp).
TEST(Timeline, StandToProneEndsInProne) {
  auto& s = shipped();
  const auto arcs = path(s.graph, "Stand", "Prone");
  const Trajectory t = run_arcs(*s.library, arcs, s.library->reference_pose(0));
  // It ends prone: the front on the floor, pelvis pitched forward by 90 degrees, relative to the
  // heading it ends with (a posture is a goal relative to the heading; the layout fits of the five
  // arcs turn the body about 5 degrees on the way, not more than 10).
  KinematicsData d(s.figure);
  forward_kinematics(s.figure, d, t.frames.back().q);
  EXPECT_LT(std::abs(d.q[3]), 0.17);
  const PostureCheck c = check_posture(s.figure, d, s.body, s.library->goal(8), s.library->seat(), d.q[3]);
  EXPECT_TRUE(c.ok()) << c.worst << " " << c.contact_error << " " << c.pelvis_error << " " << c.angle_error;
  EXPECT_TRUE(t.goal_reached) << t.note;
}

TEST(Timeline, TenthPostureEndToEnd) {
  auto& s = shipped();
  const auto arcs = path(s.graph, "Stand", "Sit on Heels");
  std::string letters;
  for (std::size_t a : arcs) letters += s.graph.arcs()[a].letter;
  EXPECT_EQ(letters, "aekq");
  const Trajectory t = run_arcs(*s.library, arcs, s.library->reference_pose(0));
  std::string arcs_seen;
  for (const auto& f : t.frames)
    if (arcs_seen.empty() || arcs_seen.back() != f.arc[0]) arcs_seen += f.arc;
  EXPECT_EQ(arcs_seen, "aekq");
  for (const auto& f : t.frames)
    for (int i = 0; i < s.figure.dof_count(); ++i) {
      ASSERT_GE(f.q[i], s.figure.q_min()[i] - 1e-9) << s.figure.dof_names()[std::size_t(i)];
      ASSERT_LE(f.q[i], s.figure.q_max()[i] + 1e-9) << s.figure.dof_names()[std::size_t(i)];
    }
}

// Stand -> Sit on Heels (a e k q) used to end with the pelvis 1.6 cm above its height: after e k
// the right foot rests on its toes with the ankle dorsiflexed and at its inversion and adduction
// limits (not as in Kneel on Both Knees' reference pose), the knee then meets its flexion limit
// before the pelvis is down. Arc q now re-plants each foot on its toes, stretched, before sitting
// back (data/motions/q_kneel_on_both_knees_to_sit_on_heels.json).
TEST(Timeline, TenthPostureEndsInSitOnHeels) {
  auto& s = shipped();
  const auto arcs = path(s.graph, "Stand", "Sit on Heels");
  const Trajectory t = run_arcs(*s.library, arcs, s.library->reference_pose(0));
  KinematicsData d(s.figure);
  forward_kinematics(s.figure, d, t.frames.back().q);
  const std::size_t heels = *s.graph.find("Sit on Heels");
  // Relative to the heading it ends with, as Stand -> Prone (the layout fits turn it a little).
  EXPECT_LT(std::abs(d.q[3]), 0.17);
  const PostureCheck c = check_posture(s.figure, d, s.body, s.library->goal(heels), s.library->seat(), d.q[3]);
  EXPECT_TRUE(c.ok()) << c.worst << " " << c.contact_error << " " << c.pelvis_error << " " << c.angle_error;
  EXPECT_TRUE(t.goal_reached) << t.note;
  for (const TrajectoryFrame& f : t.frames) EXPECT_TRUE(f.balanced) << "t = " << f.t;
}

namespace {
// Pushes every first proposal 2 cm up (as an avoidance step might) and counts the calls.
class LiftingFilter final : public PoseFilter {
 public:
  int begins = 0, calls = 0, second_rounds = 0;
  void begin(const Figure&, const Eigen::VectorXd&) override { ++begins; }
  FrameVerdict accept(const ProposedFrame& f) override {
    ++calls;
    EXPECT_NE(f.constraints, nullptr);
    EXPECT_FALSE(f.constraints->empty());
    FrameVerdict v;
    v.q = *f.proposed;
    if (f.round == 0) {
      v.q[2] += 0.02;
      v.changed = true;
    } else {
      ++second_rounds;
      last_round_proposal = *f.proposed;
    }
    v.clearance = 0.5;
    return v;
  }
  Eigen::VectorXd last_round_proposal;
};
}  // namespace

TEST(Timeline, FilterHookIsCalledAndBehavioursAreResolvedAfterIt) {
  auto& s = shipped();
  LiftingFilter filter;
  const std::size_t a = *s.graph.arc_by_letter("b");  // squat -> stand
  const Trajectory t = run_arcs(*s.library, {a}, s.library->reference_pose(1), {}, &filter);
  EXPECT_EQ(filter.begins, 1);
  EXPECT_EQ(filter.calls, 2 * int(t.frames.size() - 1));
  EXPECT_EQ(filter.second_rounds, int(t.frames.size() - 1));
  EXPECT_DOUBLE_EQ(t.frames.back().clearance, 0.5);
  // The lifted pose went back through the behaviours: the feet are planted again on the floor.
  KinematicsData d(s.figure);
  forward_kinematics(s.figure, d, filter.last_round_proposal);
  EXPECT_NEAR(site_position(s.figure, d, s.figure.site_index("left_heel")).z(), 0.0, 0.005);
}

TEST(Timeline, MotionStartIsImplicit) {
  // Start Squat -> Stand from a perturbed squat (pelvis 3 cm to the side): the motion picks up
  // where the body is and still reaches the standing goal.
  auto& s = shipped();
  Eigen::VectorXd q = s.library->reference_pose(1);
  q[1] += 0.03;
  KinematicsData d(s.figure);
  const std::size_t b = *s.graph.arc_by_letter("b");
  std::vector<ArcReport> rep;
  const Trajectory t = run_arcs(*s.library, {b}, q, {}, nullptr, &rep);
  EXPECT_NEAR(t.frames.front().q[1], q[1], 1e-12);  // first frame = where it was
  EXPECT_TRUE(rep[0].check.ok()) << rep[0].check.worst << " " << rep[0].check.pelvis_error;
}

TEST(Timeline, SameInputSameFrames) {
  auto& s = shipped();
  const std::size_t a = *s.graph.arc_by_letter("a");
  const Trajectory t1 = run_arcs(*s.library, {a}, s.library->reference_pose(0));
  const Trajectory t2 = run_arcs(*s.library, {a}, s.library->reference_pose(0));
  ASSERT_EQ(t1.frames.size(), t2.frames.size());
  for (std::size_t i = 0; i < t1.frames.size(); ++i) EXPECT_EQ(t1.frames[i].q, t2.frames[i].q);
}

TEST(Timeline, StartsWhereTheSceneRootPlacesTheFigure) {
  // A scene that puts the figure 1.5 m forward, 0.5 m to the right, turned 90 degrees left: the
  // run starts there and is the run from the origin moved rigidly (the floor is the same
  // everywhere), ending in its posture at the new heading.
  auto& s = shipped();
  const double yaw = M_PI / 2;
  Pose root = Pose::Identity();
  root.translation() = Eigen::Vector3d(1.5, -0.5, 0.0);
  root.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::VectorXd q0 = s.library->start_pose(0, root);
  const std::size_t a = *s.graph.arc_by_letter("a");
  const Trajectory moved = run_arcs(*s.library, {a}, q0);
  const Trajectory here = run_arcs(*s.library, {a}, s.library->reference_pose(0));
  ASSERT_EQ(moved.frames.size(), here.frames.size());
  KinematicsData dm(s.figure), dh(s.figure);
  forward_kinematics(s.figure, dm, moved.frames.front().q);
  EXPECT_NEAR(dm.world[0].translation().x(), 1.5, 1e-9);
  EXPECT_NEAR(dm.world[0].translation().y(), -0.5, 1e-9);
  // The rigid move: turn about the vertical through the start pelvis, then slide it to the root.
  forward_kinematics(s.figure, dh, here.frames.front().q);
  Eigen::Vector3d pelvis0 = dh.world[0].translation();
  pelvis0.z() = 0.0;
  const Pose move = root * Eigen::Translation3d(-pelvis0);
  double worst = 0.0;
  for (std::size_t i = 0; i < moved.frames.size(); i += 5) {
    forward_kinematics(s.figure, dm, moved.frames[i].q);
    forward_kinematics(s.figure, dh, here.frames[i].q);
    for (const char* site : {"left_heel", "right_heel", "right_palm", "head_top"}) {
      const int k = s.figure.site_index(site);
      worst = std::max(worst, (site_position(s.figure, dm, k) - move * site_position(s.figure, dh, k)).norm());
    }
  }
  // Not bit-identical (the iterative solves round differently once turned), but within millimetres.
  EXPECT_LT(worst, 0.01);
  forward_kinematics(s.figure, dm, moved.frames.back().q);
  const PostureCheck c = check_posture(s.figure, dm, s.body, s.library->goal(1), s.library->seat(), yaw);
  EXPECT_TRUE(c.ok()) << c.worst;
  // A posture on the seat is placed by the seat, not by the scene's root.
  EXPECT_EQ(s.library->start_pose(2, root), s.library->reference_pose(2));
}

namespace {
// Records, per frame, how far the COM of the pose the frame starts from is inside the balance
// polygon the behaviours ask for, less its margin (negative: the polygon's edge has passed it).
class BalanceLeadSpy final : public PoseFilter {
 public:
  double worst = 1.0;
  double worst_t = 0.0;
  const Figure* figure = nullptr;
  FrameVerdict accept(const ProposedFrame& f) override {
    FrameVerdict v;
    v.q = *f.proposed;
    if (f.round > 0) return v;
    KinematicsData d(*figure);
    forward_kinematics(*figure, d, *f.previous);
    for (const IkConstraint& c : *f.constraints)
      if (c.type == IkConstraint::Type::Balance) {
        const double in = polygon_inside_distance(c.support, d.com.head<2>()) - c.margin;
        if (in < worst) {
          worst = in;
          worst_t = f.t;
        }
      }
    return v;
  }
};
}  // namespace

// Measured releases (LandingOptions::release_lead, "follow_com" in the data of arcs n, o, p):
// a hand's or the front's weight goes off only as fast as the COM follows, and the motion (with
// the arc's motions not yet started) waits until the COM is inside what remains. In arc p (Prone
// -> Crawl) the polygon used to pass the COM by 5.5 cm in one frame as the right hand unloaded.
TEST(Timeline, MeasuredReleaseKeepsTheBalancePolygonWithinItsLeadOfTheCom) {
  auto& s = shipped();
  const std::size_t p = *s.graph.arc_by_letter("p");
  for (const double lead : {TimelineOptions{}.landing.release_lead, 0.0}) {
    TimelineOptions o;
    o.landing.release_lead = lead;
    BalanceLeadSpy spy;
    spy.figure = &s.figure;
    const Trajectory t = run_arcs(*s.library, {p}, s.library->reference_pose(8), o, &spy);
    EXPECT_TRUE(t.goal_reached) << t.note;
    for (const TrajectoryFrame& f : t.frames) EXPECT_TRUE(f.balanced) << "lead " << lead << ", t = " << f.t;
    const int timed_frames = static_cast<int>(std::lround(s.library->sequence(p).duration * o.fps));
    if (lead > 0) {
      EXPECT_GE(spy.worst, -lead - 1e-3) << "t = " << spy.worst_t;
      EXPECT_GT(static_cast<int>(t.frames.size()) - 1, timed_frames);  // it waited for the COM
    } else {
      EXPECT_LT(spy.worst, -0.03) << "by time the polygon passes the COM by more (t = " << spy.worst_t << ")";
      EXPECT_EQ(static_cast<int>(t.frames.size()) - 1, timed_frames);
    }
  }
}

TEST(Timeline, SpeedLimitedArcWaitsForTheFigureAndEndsInItsPosture) {
  // With max_site_speed the per-frame IK's trust region is speed / fps; a frame it holds back
  // stops the sequence's clock (its motions with it) so the figure catches up at that speed, and
  // an arc still off its posture at its data's end goes on settling (hold_wait, settle_wait).
  // Arc h (Sit on Ground -> Supine) asks more than 1.8 m/s for many frames: bounded without the
  // waits, it ended 0.4 rad off Supine (session 13); with them it ends in it.
  auto& s = shipped();
  const std::size_t h = *s.graph.arc_by_letter("h");
  const Eigen::VectorXd& q0 = s.library->reference_pose(s.graph.arcs()[h].from);
  const int timed_frames = static_cast<int>(std::lround(s.library->sequence(h).duration * 30.0));
  TimelineOptions o;
  o.max_site_speed = 1.8;
  std::vector<ArcReport> reports;
  const Trajectory t = run_arcs(*s.library, {h}, q0, o, nullptr, &reports);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_TRUE(t.goal_reached) << t.note;
  EXPECT_GT(reports[0].hold_frames, 0);
  EXPECT_LE(reports[0].hold_frames, static_cast<int>(std::lround(o.hold_wait * 30.0)));
  EXPECT_LE(reports[0].settle_frames - reports[0].hold_frames, static_cast<int>(std::lround(o.settle_wait * 30.0)));
  EXPECT_EQ(static_cast<int>(t.frames.size()) - 1, timed_frames + reports[0].settle_frames);
  EXPECT_NEAR(t.frames.back().t, double(t.frames.size() - 1) / 30.0, 1e-9);
  for (const TrajectoryFrame& f : t.frames) EXPECT_TRUE(f.balanced) << "t = " << f.t;
  // Off (the default): the data's frames, no settling frames.
  reports.clear();
  const Trajectory off = run_arcs(*s.library, {h}, q0, {}, nullptr, &reports);
  EXPECT_EQ(static_cast<int>(off.frames.size()) - 1, timed_frames);
  EXPECT_EQ(reports[0].settle_frames, 0);
  o.max_site_speed = -1.0;
  EXPECT_THROW(run_arcs(*s.library, {h}, q0, o), std::invalid_argument);
  o.max_site_speed = 1.8;
  o.hold_wait = -1.0;
  EXPECT_THROW(run_arcs(*s.library, {h}, q0, o), std::invalid_argument);
}

TEST(Timeline, SpeedLimitHoldsTheClockOnlyWhileTheFigureMovesAtTheBound) {
  // A frame the trust region decided stops the clock only when its answer moves some site at
  // least half the travel: arc f (Sit on Chair -> Squat) at 1.8 m/s reaches a frame (1.13 s of
  // its data) where the bounded answer moves the fingers 1-2 cm to and fro while the unbounded
  // solve would jump 13 cm; holding the clock there never ended: it held until its budget ran out
  // (30 of 30 frames at 1 s, 90 of 90 at 3 s; session 15), the arc then lasting data + budget.
  // Now it holds only the frames that catch up: 14 measured in session 15; since the region's
  // frames pursue the unbounded answer (IkOptions::trust_pursuit, session 16) the catch-ups are
  // longer (a held frame moving 3-6 cm toward where the unbounded solve goes): 31 at a 3 s budget,
  // ending by themselves, and 30 at 1 s (the budget).
  auto& s = shipped();
  const std::size_t f = *s.graph.arc_by_letter("f");
  const Eigen::VectorXd& q0 = s.library->reference_pose(s.graph.arcs()[f].from);
  TimelineOptions o;
  o.max_site_speed = 1.8;
  for (double budget : {1.0, 3.0}) {
    o.hold_wait = budget;
    std::vector<ArcReport> reports;
    const Trajectory t = run_arcs(*s.library, {f}, q0, o, nullptr, &reports);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_TRUE(t.goal_reached) << "budget " << budget << " s: " << t.note;
    EXPECT_GT(reports[0].hold_frames, 0) << "budget " << budget << " s";
    if (budget > 2.0) {
      EXPECT_LE(reports[0].hold_frames, 45) << "budget " << budget << " s: the holds should end by themselves";
    }
    for (const TrajectoryFrame& fr : t.frames) EXPECT_TRUE(fr.balanced) << "budget " << budget << " s, t = " << fr.t;
  }
}
