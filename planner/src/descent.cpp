#include "posture/descent.hpp"

#include <algorithm>
#include <cmath>

namespace posture {
namespace {

struct Point {
  Eigen::VectorXd q;
  double f = 0.0;
  Eigen::VectorXd g;
  BodyEvaluation e;
};

}  // namespace

DescentResult descend(BodyProximity& body, const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_ref,
                      const std::vector<bool>* mask, const DescentOptions& options, const DescentTerm& extra,
                      const MeasuredPose& start) {
  const Figure& fig = body.figure();
  const int n = fig.dof_count();
  std::vector<bool> default_mask;
  if (!mask) {
    default_mask.assign(std::size_t(n), true);
    for (int i = 0; i < std::min(6, n); ++i) default_mask[std::size_t(i)] = false;
    mask = &default_mask;
  }
  const Eigen::VectorXd c = options.dof_weights.size() == n ? options.dof_weights : Eigen::VectorXd::Ones(n);
  Eigen::VectorXd extra_grad(n);

  // p.f and p.g from p.e and the potential's gradient in p.g: the pose term and the extra one added.
  auto objective = [&](Point& p) {
    const Eigen::VectorXd d = p.q - q_ref;
    p.f = p.e.potential;
    for (int i = 0; i < n; ++i)
      if ((*mask)[std::size_t(i)]) {
        p.f += options.pose_weight * c[i] * d[i] * d[i];
        p.g[i] += 2.0 * options.pose_weight * c[i] * d[i];
      }
    if (extra) {
      extra_grad.setZero();
      p.f += extra(body.kinematics(), extra_grad);
      for (int i = 0; i < n; ++i)
        if ((*mask)[std::size_t(i)]) p.g[i] += extra_grad[i];
    }
  };
  auto eval = [&](const Eigen::VectorXd& q, Point& p) {
    p.q = q;
    p.e = body.evaluate(q, p.g, mask, options.measure_within);
    objective(p);
  };
  auto done = [&](const Point& p) {
    return options.stop_when_free && !extra && p.e.free;
  };

  // The certificate of the pose the body evaluated last (its report's pairs, floor included).
  auto measured = [&](const BodyEvaluation& e) {
    double bound = e.clearance;
    for (const ProximityTerm& t : body.report().terms) bound = std::min(bound, t.distance);
    return TracedMeasure{e.free, e.clearance, bound};
  };
  DescentResult r;
  Point cur, trial;
  const Eigen::VectorXd q0 = fig.clamp(q_start);
  if (!extra && start.q && start.evaluation && start.gradient && start.q->size() == n && *start.q == q0 &&
      start.gradient->size() == n) {
    cur.q = q0;
    cur.e = *start.evaluation;
    cur.g = *start.gradient;
    objective(cur);
    r.start = {cur.e.free, cur.e.clearance};
  } else {
    eval(q0, cur);
    r.start = measured(cur.e);
  }
  double step = options.initial_step;
  int it = 0;
  if (options.visit && !options.visit(cur.q, r.start)) r.stopped = true;
  while (!r.stopped && !done(cur)) {
    if (it >= options.max_iterations) {
      r.budget_exhausted = true;
      break;
    }
    ++it;
    // Projected direction: components pushing against an active bound are dropped.
    Eigen::VectorXd dir = -cur.g;
    for (int i = 0; i < n; ++i) {
      if (!(*mask)[std::size_t(i)]) dir[i] = 0.0;
      else if ((cur.q[i] <= fig.q_min()[i] && dir[i] < 0) || (cur.q[i] >= fig.q_max()[i] && dir[i] > 0)) dir[i] = 0.0;
    }
    const double dmax = dir.cwiseAbs().maxCoeff();
    if (dmax <= 0.0) {
      r.stalled = true;
      break;
    }
    dir /= dmax;
    bool accepted = false;
    while (step >= options.min_step) {
      const Eigen::VectorXd qt = fig.clamp(cur.q + step * dir);
      eval(qt, trial);
      const double decrease = cur.g.dot(cur.q - qt);  // first-order predicted decrease (>= 0)
      if (trial.f < cur.f - 1e-4 * decrease && trial.f < cur.f) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) {
      r.stalled = true;
      break;
    }
    std::swap(cur, trial);
    if (options.trace || options.visit) {
      const TracedMeasure m = measured(cur.e);  // the body's last evaluation
      if (options.trace) {
        options.trace->push_back(cur.q);
        if (options.trace_measures) options.trace_measures->push_back(m);
      }
      if (options.visit && !options.visit(cur.q, m)) {
        r.stopped = true;
        break;
      }
    }
    step = std::min(step * 1.6, options.max_step);
  }
  r.q = cur.q;
  r.objective = cur.f;
  r.potential = cur.e.potential;
  r.clearance = cur.e.clearance;
  r.free = cur.e.free;
  r.iterations = it;
  r.closest_pair = cur.e.closest_pair;
  r.evaluation = std::move(cur.e);
  return r;
}

}  // namespace posture
