#pragma once
// A transit with collision avoidance as `posture transit` runs it, in one call: the arcs through
// the collision filter (run_arcs), then, when avoidance is on and the last arc misses its posture,
// the end stage toward that posture (goal_continuation.hpp: "a goal that cannot be met without
// collision is met as nearly as possible", paper Figs. 9-11), and the first frame's clearance
// from the filter's measurement of the start. Used by `posture transit` (so `posture demo` too),
// the Figs. 9-11 benchmark and the tests.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "posture/collision_filter.hpp"
#include "posture/goal_continuation.hpp"
#include "posture/motion_library.hpp"
#include "posture/timeline.hpp"
#include "posture/trajectory.hpp"

namespace posture {

struct TransitRun {
  Trajectory trajectory;
  std::vector<ArcReport> reports;                  // per arc; the last one updated by the end stage
  std::optional<GoalContinuationResult> end_stage;  // set when the end stage ran
};

/// Runs `arcs` (as run_arcs) through `filter` (nullptr: no filter, nothing measured). With the
/// filter's mode not Off and the last arc's posture check failing, continue_toward_goal then
/// continues toward the last arc's posture with `end` (its report, exit state and note updated).
/// With a filter, the first frame (the start pose, which the filter never sees proposed) records
/// the clearance, potential and closest pair the filter measured for it.
TransitRun run_arcs_avoiding(const MotionLibrary& library, const std::vector<std::size_t>& arcs,
                             const Eigen::VectorXd& q_start, const TimelineOptions& options, CollisionFilter* filter,
                             const GoalContinuationOptions& end = {});

}  // namespace posture
