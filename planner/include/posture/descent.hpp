#pragma once
// Potential descent (paper section 4.2): the pose of minimal potential near a proposed one,
//
//   minimise  f(q) = P(q) + w · sum_i c_i (q_i - q_ref,i)² [+ extra(q)]   over the DOFs in `mask`,
//   subject to q_min <= q <= q_max,
//
// by projected gradient descent with a backtracking (Armijo) line search; the step is measured
// in the max-norm over the DOFs (rad, or m for the root's translation). dP/dq comes from
// BodyProximity (forces through point Jacobians). `extra` lets callers add a smooth goal term
// (e.g. a hand's squared distance to its target, for reactive reaching).
//
// Stops when the pose is free (stop_when_free, no extra term), when the
// iteration budget runs out, or when no step decreases f any more (stalled: a local minimum if
// the pose is still colliding, see local_minimum.hpp).
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <vector>

#include "posture/avoidance_model.hpp"

namespace posture {

/// How the descent's own evaluation measured a pose it accepted (DescentOptions::trace_measures).
struct TracedMeasure {
  bool free = false;       // BodyEvaluation::free
  double clearance = 0.0;  // BodyEvaluation::clearance (m)
  /// The smallest distance of every pair the evaluation measured, floor included (capped at the
  /// horizon, m): a certificate for motions from this pose (bench_sweep.hpp). NaN: not known
  /// (a start pose handed over as MeasuredPose).
  double bound = std::numeric_limits<double>::quiet_NaN();
};

struct DescentOptions {
  int max_iterations = 60;
  double pose_weight = 1e-3;        // w, m² per rad²: how strongly q stays near q_ref
  Eigen::VectorXd dof_weights;      // c_i (empty: all 1)
  double initial_step = 0.05;       // rad
  double max_step = 0.25;           // rad
  double min_step = 1e-5;           // rad: below this the descent has stalled
  double potential_tolerance = 1e-9;  // m²: "no potential left"
  bool stop_when_free = true;       // stop as soon as the pose is free (no penetration)
  /// The descent's evaluations measure only the pairs within this distance of each other (m;
  /// BodyProximity::evaluate with `within`): the same potential, gradient and free flag, so the
  /// same iterates, at less cost; the clearances and TracedMeasure bounds are capped at it.
  /// Infinity: every pair within the body's horizon.
  double measure_within = std::numeric_limits<double>::infinity();
  /// If set, every accepted iterate (after the start) is appended: the path the descent took.
  std::vector<Eigen::VectorXd>* trace = nullptr;
  /// If set (with `trace`), one entry per traced iterate, in the same order: whether the body's
  /// evaluation found it free, and its clearance. A caller that checks the path the descent took
  /// (e.g. as motions sampled every 0.05 rad) already knows these poses and need not measure them
  /// again: the same pose gives the same answer.
  std::vector<TracedMeasure>* trace_measures = nullptr;
  /// If set, called with the start pose (q_start clamped) and how it measured, then with every
  /// accepted iterate (after it is traced) and how the descent's own evaluation measured it:
  /// false ends the descent there (DescentResult::stopped), e.g. for a caller that follows the
  /// descent's path as checked motions and has just found a step blocked, after which the
  /// iterates would be thrown away. The iterates up to there are those of a descent without it.
  std::function<bool(const Eigen::VectorXd& q, const TracedMeasure& measure)> visit;
};

/// Optional extra objective term: value and gradient (size dof_count) at the kinematic state of
/// the body's last evaluation.
using DescentTerm = std::function<double(const KinematicsData& data, Eigen::VectorXd& gradient)>;

struct DescentResult {
  Eigen::VectorXd q;
  double objective = 0.0;
  double potential = 0.0;
  double clearance = 0.0;
  bool free = false;
  bool stalled = false;             // no decrease possible before the goal (local minimum or done)
  bool budget_exhausted = false;    // max_iterations reached
  bool stopped = false;             // DescentOptions::visit said to stop
  int iterations = 0;
  TracedMeasure start;              // how the start pose (q_start clamped) measured
  std::string closest_pair;
  BodyEvaluation evaluation;        // of q (with its near pairs, if the body records them)
};

/// The body's evaluation of a pose and its potential gradient, as body.evaluate(q, gradient, mask)
/// returned them (same mask as the descent's): a caller that has measured q_start hands them over
/// and the descent does not measure q_start again (same pose, same answer).
struct MeasuredPose {
  const Eigen::VectorXd* q = nullptr;
  const BodyEvaluation* evaluation = nullptr;
  const Eigen::VectorXd* gradient = nullptr;
};

/// Descends from q_start towards low potential, staying near q_ref. mask: DOFs that may move
/// (size dof_count; null: all but the root). The body's last evaluation is not necessarily at the
/// returned pose (a rejected trial step may come last): use DescentResult::evaluation.
/// `start`: used instead of measuring q_start when it is that pose (bit for bit, within the
/// limits) and there is no extra term (which reads the body's kinematic state).
DescentResult descend(BodyProximity& body, const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_ref,
                      const std::vector<bool>* mask, const DescentOptions& options = {},
                      const DescentTerm& extra = {}, const MeasuredPose& start = {});

}  // namespace posture
