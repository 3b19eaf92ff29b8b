#include "posture/random_walk.hpp"

#include <random>

namespace posture {
namespace {

/// The descent's result re-evaluated at pose q (where a truncated walk ends).
DescentResult result_at(BodyProximity& body, const Eigen::VectorXd& q, const Eigen::VectorXd& q_ref,
                        const std::vector<bool>* mask, const DescentOptions& o, const DescentTerm& extra,
                        const DescentResult& walked) {
  const int n = body.figure().dof_count();
  DescentResult r = walked;
  const BodyEvaluation e = body.evaluate(q);
  r.q = q;
  r.potential = e.potential;
  r.clearance = e.clearance;
  r.free = e.free;
  r.closest_pair = e.closest_pair;
  r.objective = e.potential;
  const Eigen::VectorXd c = o.dof_weights.size() == n ? o.dof_weights : Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) {
    const bool involved = mask ? bool((*mask)[std::size_t(i)]) : i >= 6;
    if (involved) r.objective += o.pose_weight * c[i] * (q[i] - q_ref[i]) * (q[i] - q_ref[i]);
  }
  if (extra) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    r.objective += extra(body.kinematics(), g);
  }
  return r;
}

}  // namespace

RandomWalkResult random_walk(BodyProximity& body, const Eigen::VectorXd& q_stuck, const Eigen::VectorXd& q_ref,
                             const std::vector<bool>* mask, const RandomWalkOptions& options,
                             const std::function<bool(const DescentResult&)>& success,
                             const std::function<double(const DescentResult&)>& score, const DescentTerm& extra) {
  const Figure& fig = body.figure();
  const int n = fig.dof_count();
  std::mt19937_64 rng(options.seed);
  auto uniform = [&rng]() {  // [-1, 1], platform independent
    return double(rng() >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  };
  auto ok = [&](const DescentResult& r) { return success ? success(r) : r.free; };
  auto rank = [&](const DescentResult& r) { return score ? score(r) : r.objective; };

  RandomWalkResult out;
  bool have_best = false;
  Eigen::VectorXd from = q_stuck;
  std::vector<Eigen::VectorXd> from_path{q_stuck};  // path from q_stuck to `from`
  std::vector<Eigen::VectorXd> trace;
  DescentOptions dopt = options.descent;
  dopt.trace = options.motion_valid_measured ? nullptr : &trace;
  dopt.trace_measures = nullptr;
  for (int w = 0; w < options.max_walks; ++w) {
    if (options.exhausted && options.exhausted()) {
      out.budget_spent = true;
      break;
    }
    Eigen::VectorXd q = from;
    for (int i = 0; i < n; ++i) {
      const bool involved = mask ? bool((*mask)[std::size_t(i)]) : i >= 6;
      if (involved) q[i] += options.amplitude * uniform();
    }
    q = fig.clamp(q);
    trace.clear();
    // The walk's path: the perturbation, then the descent's iterates; with a motion validator it
    // ends at the last pose reached by free segments.
    std::vector<Eigen::VectorXd> walked = from_path;
    bool cut = false;
    auto step_to = [&](const Eigen::VectorXd& y, const TracedMeasure& m) {
      if (cut) return;
      const bool free = options.motion_valid_measured ? options.motion_valid_measured(walked.back(), y, m)
                        : options.motion_valid        ? options.motion_valid(walked.back(), y)
                                                      : true;
      if (!free) {
        cut = true;
        return;
      }
      walked.push_back(y);
    };
    if (options.motion_valid_measured) {
      // Each segment checked as the descent makes it: the descent stops at the first blocked
      // one (the iterates after it would be thrown away).
      dopt.visit = [&](const Eigen::VectorXd& y, const TracedMeasure& m) {
        step_to(y, m);
        return !cut;
      };
    }
    DescentResult r = descend(body, q, q_ref, mask, dopt, extra);
    ++out.walks;
    out.iterations += r.iterations;
    if (!options.motion_valid_measured) {
      step_to(q, r.start);
      for (const Eigen::VectorXd& y : trace) step_to(y, TracedMeasure{});  // motion_valid takes no measure
    }
    if (cut) {
      ++out.truncated_walks;
      if (walked.size() == from_path.size()) continue;  // the perturbation itself collides
      r = result_at(body, walked.back(), q_ref, mask, options.descent, extra, r);
    }
    if (ok(r)) {
      out.success = true;
      out.best = std::move(r);
      out.path = std::move(walked);
      return out;
    }
    if (!have_best || rank(r) < rank(out.best)) {
      out.best = r;
      out.path = walked;
      have_best = true;
      if (options.restart_from_best) {
        from = r.q;
        from_path = std::move(walked);
      }
    }
  }
  if (!have_best) {
    out.best.q = q_stuck;
    out.path = {q_stuck};
  }
  return out;
}

}  // namespace posture
