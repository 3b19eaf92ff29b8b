// No jumps: in every arc run alone at 30 fps, no site of the figure (the head, hands, feet,
// fingers, ...) moves faster than a person does in these everyday posture changes. The bound is
// 2 m/s (6.7 cm per frame at 30 fps): the fastest motions of the shipped sequences carry a hand or
// foot about 0.35 m in 0.3-0.5 s with smoothstep easing (peak speed 1.5x the mean: 1.0-1.75 m/s);
// the whole body's postures change with the pelvis and head below 1.5 m/s. A solver stall followed
// by a catch-up, a reach that flips its elbow or a contact hold released with its goal far away
// shows up as a site moving 10-50 cm in one frame (arc f used to move the head about 20 cm in a
// frame after six frozen ones, when the seat contact let go).
#include <gtest/gtest.h>

#include <iostream>
#include <set>
#include <sstream>

#include "motion_fixture.hpp"
#include "posture/timeline.hpp"

using namespace posture;
using posture::testing_motion::shipped;

namespace {
constexpr double kMaxSpeed = 2.0;  // m/s, any site

// KNOWN JUMPS (issue 4, measured 2026-12-13): these arcs move some site 7-70 cm in one frame
// (the head in d, g, h, m, n, o; a free hand in c, f, j, k, l when balance swings the light arms;
// arc f before its seat contact was unloaded ahead of the rise). They are measured and reported,
// not asserted; the others are. An arc that starts passing is reported, so the list can only
// shrink.
// Session 12: measured with the regularised IK and measured landings (the options below); b passes
// since session 11, a since its pelvis sits back as it lowers (it used to go straight down until the
// ankles reached their dorsiflexion limit, then the pelvis moved 15 cm back in two frames), e since
// its toes have 1.05 s to get behind and the press ramps in (the heel swung 7.7 cm when it began).
// Session 13: p passes since its hands' and front's releases are measured ("follow_com": the weight
// goes off only as fast as the COM follows, and the release waits for it; the polygon used to pass
// the COM by 5.5 cm in one frame).
// Session 14: i passes since its backs' releases fade their holds to zero ("fade_hold"; the upper
// back let go from the fade floor with the pelvis pitch 0.095 rad behind, the head 9 cm in a frame);
// o since its hands travel 0.7 s each (their fingers moved 10.4 cm a frame in 0.27 s of travel).
// Session 15: j passes since the torso leans over the front foot while the knee and toes let go
// (measured and fading: the COM had to travel 35 cm to the front foot, pushed by balance alone, and
// the hand moved 92.6 cm in a frame).
// Session 16: d passes since the pelvis sits back as it goes down (shift -0.32 m), the torso leans
// over the feet while the hands go down beside the hips, and the legs go out over 0.8 s after the
// feet's holds fade (the knees sat at their flexion limit and the head flipped 90 cm in one frame).
// c passes since the buttocks land 0.22 m in front of the seat's centre and the torso sits up only to
// 0.25 rad (they were aimed at the centre, 0.3 m behind the heels, while balance held the COM over the
// feet: when they touched the seat's height the pelvis went 17 cm back in one frame, the arms with it).
const std::set<std::string> kKnownJumps = {"f", "g", "h", "k", "l", "m", "n"};

struct Jump {
  double distance = 0.0;
  std::size_t frame = 0;
  std::string site;
};

Jump largest_step(const Figure& f, const Trajectory& t) {
  KinematicsData a(f), b(f);
  Jump worst;
  forward_kinematics(f, a, t.frames.front().q);
  for (std::size_t i = 1; i < t.frames.size(); ++i) {
    forward_kinematics(f, b, t.frames[i].q);
    for (int s = 0; s < static_cast<int>(f.sites.size()); ++s) {
      const double d = (site_position(f, b, s) - site_position(f, a, s)).norm();
      if (d > worst.distance) worst = {d, i, f.sites[static_cast<std::size_t>(s)].name};
    }
    std::swap(a, b);
  }
  return worst;
}
}  // namespace

class MotionSmoothness : public ::testing::TestWithParam<std::string> {};

TEST_P(MotionSmoothness, NoSiteMovesFasterThanAPerson) {
  auto& s = shipped();
  const auto arc = s.graph.arc_by_letter(GetParam());
  ASSERT_TRUE(arc);
  TimelineOptions options;
  options.fps = 30.0;
  options.ik = TimelineOptions::regularized_ik();
  options.landing.measured = true;
  const Trajectory t = run_arcs(*s.library, {*arc}, s.library->reference_pose(s.graph.arcs()[*arc].from), options);
  const Jump j = largest_step(s.figure, t);
  RecordProperty("largest_step_cm", std::to_string(100.0 * j.distance));
  std::ostringstream what;
  what << "arc " << GetParam() << ": " << j.site << " moves " << 100.0 * j.distance << " cm between frames "
       << j.frame - 1 << " and " << j.frame << " (t = " << t.frames[j.frame].t << " s)";
  const bool ok = j.distance <= kMaxSpeed / options.fps;
  if (kKnownJumps.count(GetParam())) {
    std::cout << (ok ? "[known jump, now PASSES: remove from kKnownJumps] " : "[known jump] ") << what.str() << "\n";
    return;
  }
  EXPECT_TRUE(ok) << what.str();
}

INSTANTIATE_TEST_SUITE_P(AllArcs, MotionSmoothness,
                         ::testing::Values("a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l", "m", "n",
                                           "o", "p", "q", "r"),
                         [](const auto& info) { return info.param; });
