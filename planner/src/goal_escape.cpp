#include "posture/goal_escape.hpp"

#include <algorithm>
#include <cmath>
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

  // 2. Lazy grid search over the DOFs that move the effector most.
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
  CSpaceProblem p = box_around(fig, stuck, searched, options.search_span);
  auto full = [&](const Eigen::VectorXd& x) { return with_state(stuck, searched, x); };
  p.valid = [&](const Eigen::VectorXd& x) { return free_at(full(x)); };
  p.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return motion_free(full(a), full(b)); };
  p.goal_distance = [&](const Eigen::VectorXd& x) { return error_at(full(x)); };
  p.goal_tolerance = tolerance;
  GridSearchOptions go;
  go.cells = std::max(2, options.search_cells);
  go.weights = {0.0, 1.0, 0.0};
  go.termination = options.search_budget;
  go.anchor_at_start = true;
  const GridSearchResult s = grid_search(p, go);
  out.which = "search";
  out.searches = 1;
  out.cells_checked = s.cells_checked;
  out.cells_visited = s.cells_visited;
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
  out.path = resample_path(out.path, step);
  return out;
}

}  // namespace posture
