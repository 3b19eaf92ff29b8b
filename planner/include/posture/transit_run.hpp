#pragma once
// A transit with collision avoidance as `posture transit` runs it, in one call: the arcs through
// the collision filter (run_arcs), then, when avoidance is on and the last arc misses its posture,
// the end stage toward that posture (goal_continuation.hpp: "a goal that cannot be met without
// collision is met as nearly as possible", paper Figs. 9-11), and the first frame's clearance
// from the filter's measurement of the start. Used by `posture transit` (so `posture demo` too),
// the Figs. 9-11 benchmark and the tests.
#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "posture/collision_filter.hpp"
#include "posture/goal_continuation.hpp"
#include "posture/motion_library.hpp"
#include "posture/timeline.hpp"
#include "posture/trajectory.hpp"

namespace posture {

/// The written frames' clearances (TrajectoryFrame::clearance: the checker's nearest non-floor pair,
/// exact for the figure's own pairs, the sensor reading for obstacles in sensor mode) against the
/// penetration tolerance the checker's "free" allows (BodyProximityOptions::penetration_tolerance,
/// 1 mm): a frame can measure below 0 and still be free, which the filter's "frames still
/// colliding" does not count. The summary prints both, so a negative minimum with 0 colliding
/// frames says why.
struct ClearanceSummary {
  double min_clearance = std::numeric_limits<double>::infinity();  // m, over every frame
  std::string pair;                 // "segment|obstacle-or-segment" of min_clearance ("" if none measured)
  int frame = -1;                   // the first frame at min_clearance
  int frames_below_zero = 0;        // frames measuring a penetration (clearance < 0)
  int frames_beyond_tolerance = 0;  // of those, deeper than the tolerance (clearance < -tolerance)
  double tolerance = 0.0;           // m
};

/// Summarises `trajectory`'s frame clearances against `tolerance` (m).
ClearanceSummary summarize_clearance(const Trajectory& trajectory, double tolerance);

struct TransitRun {
  Trajectory trajectory;
  std::vector<ArcReport> reports;                  // per arc; the last one updated by the end stage
  std::optional<GoalContinuationResult> end_stage;  // set when the end stage ran
  /// With a filter: summarize_clearance of the written frames (end stage and first frame included)
  /// against the filter's penetration tolerance.
  std::optional<ClearanceSummary> clearance;
};

/// Runs `arcs` (as run_arcs) through `filter` (nullptr: no filter, nothing measured). With the
/// filter's mode not Off and the last arc's posture check failing, continue_toward_goal then
/// continues toward the last arc's posture with `end` (its report, exit state and note updated).
/// With a filter, the first frame (the start pose, which the filter never sees proposed) records
/// the clearance, potential and closest pair the filter measured for it, and `clearance` is set.
TransitRun run_arcs_avoiding(const MotionLibrary& library, const std::vector<std::size_t>& arcs,
                             const Eigen::VectorXd& q_start, const TimelineOptions& options, CollisionFilter* filter,
                             const GoalContinuationOptions& end = {});

}  // namespace posture
