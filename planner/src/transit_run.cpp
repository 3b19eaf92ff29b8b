#include "posture/transit_run.hpp"

namespace posture {

ClearanceSummary summarize_clearance(const Trajectory& trajectory, double tolerance) {
  ClearanceSummary s;
  s.tolerance = tolerance;
  for (std::size_t i = 0; i < trajectory.frames.size(); ++i) {
    const TrajectoryFrame& f = trajectory.frames[i];
    if (f.clearance < s.min_clearance) {
      s.min_clearance = f.clearance;
      s.pair = f.closest_pair;
      s.frame = int(i);
    }
    if (f.clearance < 0.0) ++s.frames_below_zero;
    if (f.clearance < -tolerance) ++s.frames_beyond_tolerance;
  }
  return s;
}

TransitRun run_arcs_avoiding(const MotionLibrary& library, const std::vector<std::size_t>& arcs,
                             const Eigen::VectorXd& q_start, const TimelineOptions& options, CollisionFilter* filter,
                             const GoalContinuationOptions& end) {
  TransitRun r;
  r.trajectory = run_arcs(library, arcs, q_start, options, filter, &r.reports);
  if (filter && filter->options().mode != AvoidMode::Off && !arcs.empty() && !r.reports.empty() &&
      !r.reports.back().check.ok()) {
    const std::size_t target = library.graph().arcs()[arcs.back()].to;
    r.end_stage = continue_toward_goal(library.figure(), library.body(), library.seat(), library.goal(target),
                                       filter->body(), r.trajectory, &r.reports.back(), end);
  }
  if (filter && !r.trajectory.frames.empty() && filter->start_evaluation()) {
    // The first frame is the start pose, never proposed to the filter: the filter measured it on
    // the first frame it saw, with that frame's allowed touches.
    TrajectoryFrame& f0 = r.trajectory.frames.front();
    const BodyEvaluation& e = *filter->start_evaluation();
    f0.clearance = e.clearance;
    f0.potential = e.potential;
    f0.closest_pair = e.closest_pair;
  }
  if (filter) r.clearance = summarize_clearance(r.trajectory, filter->options().body.penetration_tolerance);
  return r;
}

}  // namespace posture
