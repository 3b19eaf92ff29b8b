#include "posture/goal_escape.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "posture/grid_search.hpp"
#include "posture/kinematics.hpp"

namespace posture {

int motion_steps(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double max_step) {
  const double len = (b - a).lpNorm<Eigen::Infinity>();
  return max_step > 0 ? std::max(1, int(std::ceil(len / max_step - 1e-9))) : 1;
}

Eigen::VectorXd motion_sample(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int k, int steps) {
  if (k >= steps) return b;  // exactly b (a + 1.0·(b − a) can differ from b by rounding)
  return a + (double(k) / steps) * (b - a);
}

std::vector<Eigen::VectorXd> resample_path(const std::vector<Eigen::VectorXd>& path, double max_step) {
  std::vector<Eigen::VectorXd> out;
  if (path.empty()) return out;
  out.push_back(path.front());
  for (std::size_t i = 1; i < path.size(); ++i) {
    const int n = motion_steps(path[i - 1], path[i], max_step);
    for (int k = 1; k <= n; ++k) out.push_back(motion_sample(path[i - 1], path[i], k, n));
  }
  return out;
}

std::vector<Eigen::VectorXd> shortcut_path(const std::vector<Eigen::VectorXd>& path,
                                           const std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>& motion_free,
                                           const std::function<bool()>& more) {
  if (path.size() < 3) return path;
  std::vector<Eigen::VectorXd> out{path.front()};
  std::size_t i = 0;
  const std::size_t last = path.size() - 1;
  while (i < last) {
    std::size_t next = i + 1;
    for (std::size_t span = last - i; span >= 2 && (!more || more()); span /= 2)
      if (motion_free(path[i], path[i + span])) {
        next = i + span;
        break;
      }
    out.push_back(path[next]);
    i = next;
  }
  return out;
}

namespace {

// Max-norm length of a joint-space path from pose i to pose j.
double path_length(const std::vector<Eigen::VectorXd>& path, std::size_t i, std::size_t j) {
  double len = 0.0;
  for (std::size_t k = i + 1; k <= j; ++k) len += (path[k] - path[k - 1]).lpNorm<Eigen::Infinity>();
  return len;
}

// Seeded random shortcuts of a path already cut into poses `step` apart: two poses i < j are
// drawn, and if the straight motion between them is free and shorter than the path between them,
// that part of the path is replaced by the straight motion's poses. Unlike shortcut_path (from a
// corner to a later corner) this cuts corners in the middle of segments too, e.g. a grid path's
// overshoot past where it turns back.
std::vector<Eigen::VectorXd> random_shortcuts(std::vector<Eigen::VectorXd> path, double step, std::uint64_t seed,
                                              const std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>& motion_free,
                                              const std::function<bool()>& more) {
  std::mt19937_64 rng(seed ^ 0x2545f4914f6cdd1dULL);
  for (int failures = 0; path.size() > 2 && failures < 64 && more();) {
    const std::size_t n = path.size();
    std::size_t i = std::size_t(rng() % n), j = std::size_t(rng() % n);
    if (i > j) std::swap(i, j);
    if (j < i + 2) continue;
    const double direct = (path[j] - path[i]).lpNorm<Eigen::Infinity>();
    if (!(direct < path_length(path, i, j) - 0.5 * step) || !motion_free(path[i], path[j])) {
      ++failures;
      continue;
    }
    failures = 0;
    std::vector<Eigen::VectorXd> out(path.begin(), path.begin() + std::ptrdiff_t(i) + 1);
    const int k = motion_steps(path[i], path[j], step);
    for (int m = 1; m <= k; ++m) out.push_back(motion_sample(path[i], path[j], m, k));
    out.insert(out.end(), path.begin() + std::ptrdiff_t(j) + 1, path.end());
    path = std::move(out);
  }
  return path;
}

}  // namespace

CSpaceProblem box_around(const Figure& figure, const Eigen::VectorXd& q, const std::vector<int>& dofs, double span) {
  const int d = int(dofs.size());
  CSpaceProblem p;
  p.lower.resize(d);
  p.upper.resize(d);
  p.start.resize(d);
  for (int i = 0; i < d; ++i) {
    const int k = dofs[std::size_t(i)];
    p.start[i] = q[k];
    p.lower[i] = std::max(figure.q_min()[k], q[k] - span);
    p.upper[i] = std::min(figure.q_max()[k], q[k] + span);
    if (!(p.upper[i] > p.lower[i])) p.upper[i] = p.lower[i] + 1e-6;
  }
  return p;
}

Eigen::VectorXd with_state(Eigen::VectorXd q, const std::vector<int>& dofs, const Eigen::VectorXd& x) {
  for (std::size_t i = 0; i < dofs.size(); ++i) q[dofs[i]] = x[Eigen::Index(i)];
  return q;
}

GoalEscapeResult escape_goal(const BodyProximity& full_body, const Eigen::VectorXd& stuck, const IkConstraint& goal,
                             const std::vector<bool>& dofs, double tolerance, const GoalEscapeOptions& options) {
  if (goal.type != IkConstraint::Type::PointToPoint)
    throw std::invalid_argument("escape_goal: the goal must be a PointToPoint constraint");
  const Figure& fig = full_body.figure();
  const int n = fig.dof_count();
  if (int(dofs.size()) != n) throw std::invalid_argument("escape_goal: dofs must have one flag per DOF");
  std::vector<int> list;
  for (int i = 0; i < n; ++i)
    if (dofs[std::size_t(i)]) list.push_back(i);
  if (list.empty()) throw std::invalid_argument("escape_goal: no DOF to move");

  // Only the moving segments are measured; the rest of the body is frozen at the stuck pose.
  BodyProximityOptions bo = full_body.options();
  bo.moving_dofs = list;
  bo.near_within = 0.0;
  const std::vector<bool> moving = moving_segments(fig, list);
  BodyProximity body(fig, full_body.scene(), bo, &moving, &stuck);
  body.set_allowed_touches(full_body.allowed_touches());  // the frame's supports may sink in here too

  KinematicsData data(fig);
  auto error_at = [&](const Eigen::VectorXd& q) {
    forward_kinematics(fig, data, q);
    return (world_point(data, goal.point.segment, goal.point.local) - goal.target).norm();
  };
  auto free_at = [&](const Eigen::VectorXd& q) {
    const bool free = body.evaluate(q).free;
    if (options.on_check) options.on_check(q, free);
    return free;
  };
  const double step = options.motion_step > 0 ? options.motion_step : 0.05;
  // The samples resample_path returns for a -> b, so every pose of the returned path is one checked here.
  auto motion_free = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const int k = motion_steps(a, b, step);
    for (int i = 1; i <= k; ++i)
      if (!free_at(motion_sample(a, b, i, k))) return false;
    return true;
  };

  GoalEscapeResult out;
  out.start_error = error_at(stuck);
  out.goal_error = out.start_error;
  out.path = {stuck};

  // 1. Random walk on potential + goal_weight·|effector − target|².
  RandomWalkOptions wo = options.walk;
  wo.motion_valid = motion_free;
  wo.descent.trace = nullptr;
  const double kg = options.goal_weight;
  const DescentTerm pull = [&](const KinematicsData& d, Eigen::VectorXd& g) {
    const Eigen::Vector3d e = world_point(d, goal.point.segment, goal.point.local) - goal.target;
    const Eigen::Matrix3Xd J = point_jacobian(fig, d, goal.point.segment, goal.point.local);
    g = 2.0 * kg * (J.transpose() * e);
    return kg * e.squaredNorm();
  };
  auto escaped = [&](const DescentResult& r) { return r.free && error_at(r.q) <= tolerance; };
  auto score = [&](const DescentResult& r) { return (r.free ? 0.0 : 1.0) + error_at(r.q); };
  const RandomWalkResult w = random_walk(body, stuck, stuck, &dofs, wo, escaped, score, pull);
  out.which = "random_walk";
  out.checks = body.evaluations();
  out.walks = w.walks;
  out.iterations = w.iterations;
  if (!w.path.empty() && free_at(w.path.back())) {
    const double e = error_at(w.path.back());
    if (e < out.goal_error) {
      out.goal_error = e;
      out.path = w.path;
    }
  }
  if (w.success && out.goal_error <= tolerance) {
    out.success = true;
    out.path = resample_path(out.path, step);
    return out;
  }

  // 2. Lazy grid search over the DOFs that move the effector most, towards a goal configuration.
  forward_kinematics(fig, data, stuck);
  const Eigen::Matrix3Xd J = point_jacobian(fig, data, goal.point.segment, goal.point.local);
  std::vector<std::pair<double, int>> reach;
  for (int k : list) {
    const double room = std::min(fig.q_max()[k] - fig.q_min()[k], 2.0 * options.search_span);
    const double lever = J.col(k).norm() * room;
    if (lever > 1e-6) reach.emplace_back(lever, k);
  }
  std::stable_sort(reach.begin(), reach.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (reach.size() > std::size_t(std::max(1, options.search_dofs))) reach.resize(std::size_t(std::max(1, options.search_dofs)));
  if (reach.empty()) {
    out.path = resample_path(out.path, step);
    return out;
  }
  std::vector<int> searched;
  for (const auto& r : reach) searched.push_back(r.second);
  std::vector<bool> searched_mask(std::size_t(n), false);
  for (int k : searched) searched_mask[std::size_t(k)] = true;
  CSpaceProblem p = box_around(fig, stuck, searched, options.search_span);
  auto full = [&](const Eigen::VectorXd& x) { return with_state(stuck, searched, x); };
  auto state_of = [&](const Eigen::VectorXd& q) {
    Eigen::VectorXd x(Eigen::Index(searched.size()));
    for (std::size_t i = 0; i < searched.size(); ++i) x[Eigen::Index(i)] = q[searched[i]];
    return x;
  };
  // Past the budget every state and motion is refused without a check, so the search stops within it.
  long budget = 0;  // set when the search starts (the goal configuration's checks come on top)
  auto in_budget = [&] { return options.search_budget.max_checks <= 0 || body.evaluations() < budget; };
  p.valid = [&](const Eigen::VectorXd& x) { return in_budget() && free_at(full(x)); };
  p.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return in_budget() && motion_free(full(a), full(b));
  };
  p.goal_distance = [&](const Eigen::VectorXd& x) { return error_at(full(x)); };
  p.goal_tolerance = tolerance;
  // The goal configuration: the goal solved over the searched DOFs without regard to collision
  // (the behaviours' own solve) from several starts (the stuck pose, the searched DOFs' neutral
  // values, goal_seeds seeded random states of the box); a colliding solution is descended
  // (potential + the goal's pull) to a free pose near it. Of the free ones within `tolerance` of
  // the target, the nearest to the stuck pose (max-norm) roots the search's goal tree.
  if (options.goal_configuration) {
    IkConstraint c = goal;
    c.priority = 0;
    c.weight = 1.0;
    IkOptions io;
    io.max_iterations = 100;
    DescentOptions dopt;
    dopt.pose_weight = 1e-3;
    dopt.max_iterations = 60;
    std::vector<Eigen::VectorXd> seeds{stuck, with_state(stuck, searched, state_of(fig.neutral()))};
    std::mt19937_64 rng(options.walk.seed ^ 0x5bd1e995ULL);
    for (int i = 0; i < options.goal_seeds; ++i) {
      Eigen::VectorXd x = p.lower;
      for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += double(rng() >> 11) * 0x1.0p-53 * (p.upper[k] - p.lower[k]);
      seeds.push_back(full(x));
    }
    double nearest = std::numeric_limits<double>::infinity();
    const long before = body.evaluations();
    for (const Eigen::VectorXd& seed : seeds) {
      if (options.goal_configuration_checks > 0 && body.evaluations() - before >= options.goal_configuration_checks) break;
      Eigen::VectorXd qg = solve_ik(fig, data, seed, {c}, io, &searched_mask).q;
      // Measured once (through free_at, so on_check sees it); a descended pose is measured again.
      const bool descended = !free_at(qg);
      if (descended) qg = descend(body, qg, qg, &searched_mask, dopt, pull).q;
      const Eigen::VectorXd x = state_of(qg);
      // Solutions free as solved come first (a descended one lies against what it touched).
      const double d = (x - p.start).lpNorm<Eigen::Infinity>() + (descended ? 100.0 : 0.0);
      if (d >= nearest || error_at(qg) > tolerance || (descended && !free_at(qg))) continue;
      bool inside = true;
      for (Eigen::Index k = 0; k < x.size(); ++k) inside = inside && x[k] >= p.lower[k] && x[k] <= p.upper[k];
      if (!inside) continue;
      nearest = d;
      p.goal_state = x;
      out.goal_configuration = qg;
    }
    out.goal_configuration_checks = body.evaluations() - before;
  }
  // A coarse grid first, then a finer one if the coarse one proved it has no path, each anchored
  // at the stuck pose, bidirectional when a goal configuration is known, trying the straight way
  // to it from every cell that comes closer to it than any before (within 1.2 rad).
  const long search_start = body.evaluations();
  budget = search_start + std::max<long>(0, options.search_budget.max_checks);
  GridSearchResult s;
  for (const int cells : {std::max(2, options.search_cells), 2 * std::max(2, options.search_cells)}) {
    if (!in_budget()) break;
    GridSearchOptions go;
    go.cells = cells;
    go.weights = {0.0, 1.0, 0.0};
    go.termination = options.search_budget;
    go.termination.max_checks = options.search_budget.max_checks > 0 ? budget - body.evaluations() : 0;
    go.termination.exhausted = [&] { return !in_budget(); };  // checks spent in motion checks too
    go.anchor_at_start = true;
    go.lazy = true;
    go.bidirectional = p.goal_state.has_value();
    go.bidirectional_after = 20;
    go.connect_radius = p.goal_state ? 1.2 : 0.0;
    const GridSearchResult level = grid_search(p, go);
    out.cells_checked += level.cells_checked;
    out.cells_visited += level.cells_visited;
    s = level;
    if (level.status != GridSearchResult::Status::NoPath) break;
  }
  out.search_checks = body.evaluations() - search_start;
  out.which = "search";
  out.searches = 1;
  if (!s.path.empty()) {
    const double e = error_at(full(s.path.back()));
    if (s.status == GridSearchResult::Status::Solved || e < out.goal_error) {
      // The search starts from the stuck pose itself (the walk's partial path is dropped).
      out.path.clear();
      out.path.push_back(stuck);
      for (const Eigen::VectorXd& x : s.path) {
        const Eigen::VectorXd q = full(x);
        if ((q - out.path.back()).lpNorm<Eigen::Infinity>() > 1e-12) out.path.push_back(q);
      }
      out.goal_error = e;
    }
  }
  out.success = s.status == GridSearchResult::Status::Solved && out.goal_error <= tolerance;
  // A grid path zigzags through cell centres: shortcut it (every shortcut checked as a motion),
  // with at most shortcut_checks more checks.
  if (out.success && options.shortcut_checks > 0) {
    const long cap = body.evaluations() + options.shortcut_checks;
    auto more = [&] { return body.evaluations() < cap; };
    out.path = shortcut_path(out.path, motion_free, more);
    // Then seeded shortcuts between any two poses of it (each checked as a motion), within the same cap.
    out.path = random_shortcuts(resample_path(out.path, step), step, options.walk.seed, motion_free, more);
  }
  out.checks = body.evaluations();
  out.path = resample_path(out.path, step);
  return out;
}

}  // namespace posture
