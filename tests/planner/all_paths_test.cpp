// Every path of the shipped graph (the paper's nine postures plus Sit on Heels: all 90 ordered
// pairs of different postures), executed from the initial posture's reference pose: it must end
// within 1 cm / 0.05 rad of the goal posture's constraints with the COM over the goal's support,
// keep the COM over the support on every frame and never leave the joint limits. All 90 are
// asserted, with automatic stepping off (the default) and on, and with landings taken by
// measurement (LandingOptions::measured) with either IK. Chained arcs start from where the
// previous arc left the body, not from the reference pose they were written for; what makes them
// end in their postures anyway: landing contacts go to the target posture's reference layout,
// fitted to the contacts that stay planted (with a single anchor group, turned as the arc's
// contacts were at its start: contact_layout.hpp); arc p walks the hands back under the shoulders,
// so Crawl is laid out as n expects (it used to keep Prone's far-forward hands, and n then lost
// balance sitting back); arc d brings the hands down by the knees first and lowers the body before
// they land behind it (after f they started 1.25 m up in front, lagged their landing goal and
// caught up 60 cm in one frame, off balance).
//
// Paths that share a prefix of arcs share its frames: run_arcs over a path is the same as running
// its arcs one after another, each from where the previous one ended (checked below for
// Stand -> Prone), so each distinct prefix is run once. One test per initial posture.
#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "motion_fixture.hpp"
#include "posture/timeline.hpp"
#include "posture/transition_matrix.hpp"

using namespace posture;
using posture::testing_motion::shipped;

namespace {

std::string letters(const PostureGraph& g, const std::vector<std::size_t>& arcs) {
  std::string s;
  for (std::size_t a : arcs) s += g.arcs()[a].letter;
  return s;
}

// KNOWN DRIFT: paths that are run and reported but not asserted (empty since 2026-12-14: f d and
// f d h passed once arc d lowered the body before its hands land). A listed path that starts
// passing is reported, so the list can only shrink.
const std::set<std::string> kKnownDrift = {};

struct PrefixEnd {
  Eigen::VectorXd q;
  std::string frame_problems;  // over every arc of the prefix; empty: balanced and within limits
  int steps = 0;               // automatic steps taken over the prefix
};

// Runs one arc from the end of a prefix and checks its frames (balance, limits).
PrefixEnd run_arc(const MotionLibrary& lib, std::size_t arc, const PrefixEnd& from, const TimelineOptions& options) {
  const Figure& f = lib.figure();
  std::vector<ArcReport> reports;
  const Trajectory t = run_arcs(lib, {arc}, from.q, options, nullptr, &reports);
  int unbalanced = 0, outside = 0;
  for (const TrajectoryFrame& fr : t.frames) {
    if (!fr.balanced) ++unbalanced;
    if (!(((fr.q - f.q_min()).array() >= -1e-9).all() && ((f.q_max() - fr.q).array() >= -1e-9).all())) ++outside;
  }
  PrefixEnd end{t.frames.back().q, from.frame_problems, from.steps};
  for (const ArcReport& r : reports) end.steps += r.steps;
  const std::string& letter = lib.graph().arcs()[arc].letter;
  if (unbalanced) end.frame_problems += "arc " + letter + ": " + std::to_string(unbalanced) + " frames off balance; ";
  if (outside) end.frame_problems += "arc " + letter + ": " + std::to_string(outside) + " frames outside the limits; ";
  return end;
}

// Runs every path from posture x and checks where it ends and its frames; returns the paths
// asserted and adds the automatic steps taken over them (each arc prefix counted once) to `steps`.
int check_paths_from(std::size_t x, const TimelineOptions& options, int* steps = nullptr) {
  auto& s = shipped();
  const TransitionMatrix m(s.graph);
  EXPECT_LT(x, s.graph.size());
  if (x >= s.graph.size()) return 0;
  std::map<std::vector<std::size_t>, PrefixEnd> end_of;  // arc prefix -> where it ends
  end_of[{}] = PrefixEnd{s.library->reference_pose(x), ""};
  KinematicsData d(s.figure);
  int checked = 0;
  for (std::size_t y = 0; y < s.graph.size(); ++y) {
    if (y == x) continue;
    const std::vector<std::size_t> path = transit(m, x, y);
    EXPECT_FALSE(path.empty());
    if (path.empty()) continue;
    const std::string key = s.graph.postures()[x].name + ">" + s.graph.postures()[y].name;
    const std::string where = key + " (" + letters(s.graph, path) + ")";
    std::vector<std::size_t> prefix;
    for (std::size_t a : path) {
      const PrefixEnd from = end_of.at(prefix);
      prefix.push_back(a);
      if (!end_of.count(prefix)) {
        end_of[prefix] = run_arc(*s.library, a, from, options);
        if (steps) *steps += end_of[prefix].steps - from.steps;
      }
    }
    const PrefixEnd& end = end_of.at(path);
    forward_kinematics(s.figure, d, end.q);
    const PostureCheck c = check_posture(s.figure, d, s.body, s.library->goal(y), s.library->seat(), d.q[3]);
    std::ostringstream what;
    what << where << ": ends " << c.contact_error << " m from the contacts (" << c.worst << "), " << c.pelvis_error
         << " m from the pelvis height, " << c.angle_error << " rad from the orientation, COM margin "
         << c.com_margin << " m; " << end.frame_problems;
    const bool ok = c.ok() && end.frame_problems.empty();
    if (kKnownDrift.count(key)) {
      std::cout << (ok ? "[known drift, now PASSES: remove from kKnownDrift] " : "[known drift] ") << what.str() << "\n";
      continue;
    }
    ++checked;
    EXPECT_TRUE(ok) << what.str();
  }
  return checked;
}

}  // namespace

class AllPaths : public ::testing::TestWithParam<int> {};

TEST_P(AllPaths, EveryPathEndsInItsGoalPostureBalancedWithinLimits) {
  RecordProperty("paths_checked", check_paths_from(static_cast<std::size_t>(GetParam()), TimelineOptions{}));
}

// The same with the speed limit (TimelineOptions::max_site_speed = 1.8 m/s, posture transit
// --ik-speed-limit 1.8) and the shipped (regularised) IK, with automatic stepping off and on: the
// trust region holds the clock while the figure moves at the bound (up to hold_wait per arc) and
// settles after the data until the posture is met or the figure is at rest. Before 36b5bc3 (holds
// on any bounded frame, one budget with the settling) f e k q (Sit on Chair -> Sit on Heels) ended
// with the pelvis 6 cm off (docs/kinematics.md, session 15); with hold_wait = 0.2 s k m o ends
// 0.2 rad off Prone and arc j after n l loses balance.
TEST_P(AllPaths, EveryPathEndsInItsGoalPostureWithTheSpeedLimit) {
  for (const bool stepping : {false, true}) {
    TimelineOptions options;
    options.max_site_speed = 1.8;
    options.stepping.enabled = stepping;
    SCOPED_TRACE(stepping ? "stepping on" : "stepping off");
    RecordProperty(stepping ? "paths_checked_stepping" : "paths_checked",
                   check_paths_from(static_cast<std::size_t>(GetParam()), options));
  }
}

// The same with automatic stepping on (stepping.hpp): the steps it takes (measured 2026-12-14:
// one in arc f, shared by the 9 paths from Sit on Chair) must not cost any path its posture.
TEST_P(AllPaths, EveryPathEndsInItsGoalPostureWithAutomaticStepping) {
  TimelineOptions options;
  options.stepping.enabled = true;
  int steps = 0;
  RecordProperty("paths_checked", check_paths_from(static_cast<std::size_t>(GetParam()), options, &steps));
  RecordProperty("steps", steps);
  // Stepping must really act where balance needs it: arc f (Sit on Chair -> Squat) steps.
  if (shipped().graph.postures()[static_cast<std::size_t>(GetParam())].name == "Sit on Chair") {
    EXPECT_GT(steps, 0);
  }
}

// The same with landings taken by measurement (LandingOptions::measured, behaviour_state.hpp: a
// contact takes weight once it is measured down, the old support keeps it until then), with
// either per-frame IK: the regularised one (TimelineOptions::regularized_ik; 83 of the 90 passed
// with it and the default landings, session 10) and the default one.
TEST_P(AllPaths, EveryPathEndsInItsGoalPostureWithMeasuredLandingsAndEitherIk) {
  for (const IkOptions& ik : {TimelineOptions::regularized_ik(), TimelineOptions::default_ik()}) {
    TimelineOptions options;
    options.ik = ik;
    options.landing.measured = true;
    SCOPED_TRACE(ik.regularization > 0 ? "regularised IK" : "default IK");
    RecordProperty(ik.regularization > 0 ? "paths_checked_regularised" : "paths_checked_default",
                   check_paths_from(static_cast<std::size_t>(GetParam()), options));
  }
}

INSTANTIATE_TEST_SUITE_P(FromEveryPosture, AllPaths, ::testing::Range(0, 10), [](const auto& info) {
  std::string name = shipped().graph.postures()[static_cast<std::size_t>(info.param)].name;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
});

TEST(AllPaths, ArcByArcIsTheSameAsTheWholePath) {
  auto& s = shipped();
  const TransitionMatrix m(s.graph);
  const auto path = transit(m, 0, 8);  // Stand -> Prone
  const Trajectory whole = run_arcs(*s.library, path, s.library->reference_pose(0));
  Eigen::VectorXd q = s.library->reference_pose(0);
  std::size_t frames = 1;
  for (std::size_t a : path) {
    const Trajectory one = run_arcs(*s.library, {a}, q);
    q = one.frames.back().q;
    frames += one.frames.size() - 1;
  }
  EXPECT_EQ(whole.frames.size(), frames);
  EXPECT_EQ(whole.frames.back().q, q);
}

TEST(AllPaths, RestPullBringsKneelOnBothKneesToSitOnGround) {
  // The rest-pose pull (off by default) changes every arc's settling: each arc settles nearer its
  // posture's reference pose. Kneel on Both Knees -> Sit on Ground (l j d) still ends in Sit on
  // Ground with it, balanced on every frame.
  auto& s = shipped();
  const TransitionMatrix m(s.graph);
  const std::size_t x = *s.graph.find("Kneel on Both Knees"), y = *s.graph.find("Sit on Ground");
  const auto path = transit(m, x, y);
  ASSERT_EQ(letters(s.graph, path), "ljd");
  TimelineOptions options;
  options.rest_pull = true;
  std::vector<ArcReport> reports;
  const Trajectory t = run_arcs(*s.library, path, s.library->reference_pose(x), options, nullptr, &reports);
  EXPECT_TRUE(t.goal_reached) << t.note;
  for (const TrajectoryFrame& f : t.frames) EXPECT_TRUE(f.balanced) << "t = " << f.t;
  KinematicsData d(s.figure);
  forward_kinematics(s.figure, d, t.frames.back().q);
  const PostureCheck c = check_posture(s.figure, d, s.body, s.library->goal(y), s.library->seat(), d.q[3]);
  EXPECT_TRUE(c.ok()) << c.worst << " " << c.contact_error << " " << c.pelvis_error;
}
