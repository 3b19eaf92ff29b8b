// Each arc's motion sequence run alone from its initial posture's reference pose: it must end
// within 1 cm of the target posture's constraints, keep the COM over the support polygon on every
// frame, and never leave the joint limits.
#include <gtest/gtest.h>

#include <algorithm>

#include "motion_fixture.hpp"
#include "posture/timeline.hpp"

using namespace posture;
using posture::testing_motion::shipped;

class ArcTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ArcTest, EndsAtTargetPostureBalancedWithinLimits) {
  auto& s = shipped();
  auto arc = s.graph.arc_by_letter(GetParam());
  ASSERT_TRUE(arc);
  const Eigen::VectorXd& q0 = s.library->reference_pose(s.graph.arcs()[*arc].from);
  std::vector<ArcReport> reports;
  const Trajectory t = run_arcs(*s.library, {*arc}, q0, {}, nullptr, &reports);
  ASSERT_EQ(reports.size(), 1u);
  const MotionSequence& seq = s.library->sequence(*arc);
  const double duration = seq.duration;
  const std::size_t timed_frames = std::size_t(std::lround(duration * 30)) + 1;
  // An arc lasts its data's duration, longer only where a measured release ("follow_com") waits
  // for the COM (at most LandingOptions::release_wait per wait); the frames stay 1/30 s apart.
  const bool measured = std::any_of(seq.motions.begin(), seq.motions.end(), [](const MotionSpec& m) { return m.follow_com; });
  if (measured)
    EXPECT_GE(t.frames.size(), timed_frames);
  else
    EXPECT_EQ(t.frames.size(), timed_frames);
  EXPECT_NEAR(t.frames.back().t, double(t.frames.size() - 1) * duration / double(timed_frames - 1), 1e-9);
  const PostureCheck& c = reports[0].check;
  EXPECT_LE(c.contact_error, 0.01) << c.worst;
  EXPECT_LE(c.pelvis_error, 0.01);
  EXPECT_LE(c.angle_error, 0.05);
  EXPECT_TRUE(t.goal_reached) << t.note;
  for (const TrajectoryFrame& f : t.frames) {
    EXPECT_TRUE(f.balanced) << "frame at t = " << f.t;
    EXPECT_TRUE(((f.q - s.figure.q_min()).array() >= -1e-9).all()) << "t = " << f.t;
    EXPECT_TRUE(((s.figure.q_max() - f.q).array() >= -1e-9).all()) << "t = " << f.t;
    EXPECT_EQ(f.arc, GetParam());
    EXPECT_FALSE(f.contacts.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(AllArcs, ArcTest,
                         ::testing::Values("a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l", "m", "n",
                                           "o", "p", "q", "r"),
                         [](const auto& info) { return info.param; });
