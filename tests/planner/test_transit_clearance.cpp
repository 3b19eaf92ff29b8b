// summarize_clearance (transit_run.hpp): the written frames' minimum clearance, the first frame at
// it, and the frames below 0 counted apart from those deeper than the penetration tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "posture/transit_run.hpp"

namespace {
posture::Trajectory frames_with(const std::vector<std::pair<double, const char*>>& clearances) {
  posture::Trajectory t;
  for (const auto& [c, pair] : clearances) {
    posture::TrajectoryFrame f;
    f.clearance = c;
    f.closest_pair = pair;
    t.frames.push_back(f);
  }
  return t;
}
}  // namespace

TEST(TransitClearance, CountsFramesBelowZeroApartFromThoseDeeperThanTheTolerance) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const posture::Trajectory t = frames_with({{0.02, "head|beam"},
                                             {-0.0009965, "right_middle_3|right_thigh"},
                                             {nan, ""},
                                             {-0.0015, "head|beam"},
                                             {-0.0015, "left_hand|chair"},
                                             {-0.001, "head|beam"},
                                             {0.0, "head|beam"},
                                             {0.05, ""}});
  const posture::ClearanceSummary s = posture::summarize_clearance(t, 1e-3);
  EXPECT_DOUBLE_EQ(s.min_clearance, -0.0015);
  EXPECT_EQ(s.frame, 3) << "the first frame at the minimum";
  EXPECT_EQ(s.pair, "head|beam");
  EXPECT_EQ(s.frames_below_zero, 4) << "-0.9965 mm, -1.5 mm twice, -1 mm; not 0, not the unmeasured frame";
  EXPECT_EQ(s.frames_beyond_tolerance, 2) << "-1 mm is free (clearance >= -tolerance), -1.5 mm is not";
  EXPECT_DOUBLE_EQ(s.tolerance, 1e-3);

  const posture::ClearanceSummary within = posture::summarize_clearance(frames_with({{0.01, "a|b"}, {-0.0005, "c|d"}}), 1e-3);
  EXPECT_EQ(within.frames_below_zero, 1);
  EXPECT_EQ(within.frames_beyond_tolerance, 0);
  EXPECT_EQ(within.frame, 1);

  const posture::ClearanceSummary none = posture::summarize_clearance(posture::Trajectory{}, 1e-3);
  EXPECT_EQ(none.frame, -1);
  EXPECT_TRUE(std::isinf(none.min_clearance));
  EXPECT_EQ(none.frames_below_zero + none.frames_beyond_tolerance, 0);
}
