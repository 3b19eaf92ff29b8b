#include "posture/transit_run.hpp"

namespace posture {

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
  return r;
}

}  // namespace posture
