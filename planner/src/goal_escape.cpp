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

namespace {

// One escape from a stuck pose over `dofs`, for any of several targets of the same effector.
class Escape {
 public:
  Escape(const BodyProximity& full_body, const Eigen::VectorXd& stuck, const IkConstraint& goal,
         const std::vector<bool>& dofs, double tolerance, const GoalEscapeOptions& options)
      : fig_(full_body.figure()),
        stuck_(stuck),
        point_(goal),
        tolerance_(tolerance),
        options_(options),
        list_(dof_list(fig_, dofs)),
        dofs_(dofs),
        moving_(moving_segments(fig_, list_)),
        // Only the moving segments are measured; the rest of the body is frozen at the stuck pose.
        body_(fig_, full_body.scene(), moving_options(full_body, list_), &moving_, &stuck),
        data_(fig_),
        step_(options.motion_step > 0 ? options.motion_step : 0.05) {
    body_.set_allowed_touches(full_body.allowed_touches());  // the frame's supports may sink in here too
    select_searched();
  }

  /// The goal configuration for `goal`: the goal solved over the searched DOFs without regard to
  /// collision (the behaviours' own solve) from several starts (the stuck pose, the searched DOFs'
  /// neutral values, goal_seeds seeded random states of the box); a colliding solution is descended
  /// (potential + the goal's pull) to a free pose near it. Of the free ones within `tolerance` of
  /// the target, the nearest to the stuck pose (max-norm); none: empty.
  Eigen::VectorXd goal_configuration(const IkConstraint& goal, long& checks) {
    Eigen::VectorXd found;
    const long before = body_.evaluations();
    if (searched_.empty()) return found;
    IkConstraint c = goal;
    c.priority = 0;
    c.weight = 1.0;
    IkOptions io;
    io.max_iterations = 100;
    DescentOptions dopt;
    dopt.pose_weight = 1e-3;
    dopt.max_iterations = 60;
    const DescentTerm pull = pull_of(goal);
    std::vector<Eigen::VectorXd> seeds{stuck_, full(state_of(fig_.neutral()))};
    std::mt19937_64 rng(options_.walk.seed ^ 0x5bd1e995ULL);
    for (int i = 0; i < options_.goal_seeds; ++i) {
      Eigen::VectorXd x = box_.lower;
      for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += double(rng() >> 11) * 0x1.0p-53 * (box_.upper[k] - box_.lower[k]);
      seeds.push_back(full(x));
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::VectorXd& seed : seeds) {
      if (options_.goal_configuration_checks > 0 && body_.evaluations() - before >= options_.goal_configuration_checks) break;
      Eigen::VectorXd qg = solve_ik(fig_, data_, seed, {c}, io, &searched_mask_).q;
      // Measured once (through free_at, so on_check sees it); a descended pose is measured again.
      const bool descended = !free_at(qg);
      if (descended) qg = descend(body_, qg, qg, &searched_mask_, dopt, pull).q;
      const Eigen::VectorXd x = state_of(qg);
      // Solutions free as solved come first (a descended one lies against what it touched).
      const double d = (x - box_.start).lpNorm<Eigen::Infinity>() + (descended ? 100.0 : 0.0);
      if (d >= nearest || error_at(goal, qg) > tolerance_ || (descended && !free_at(qg))) continue;
      bool inside = true;
      for (Eigen::Index k = 0; k < x.size(); ++k) inside = inside && x[k] >= box_.lower[k] && x[k] <= box_.upper[k];
      if (!inside) continue;
      nearest = d;
      found = qg;
    }
    checks += body_.evaluations() - before;
    return found;
  }

  /// Whether moving only `dofs` (figure indices) within `lower`..`upper` (figure-sized bounds on
  /// their values) from the stuck pose provably cannot bring the effector within `tolerance` of
  /// the goal's target. With the rest of the body frozen, for the chain's DOFs in order (anchors
  /// a_0 .. a_m, revolute): |a_j - a_i| for i < j and |p - a_i| stay what they are at the stuck
  /// pose (turning DOF i keeps every later point at its distance from a_i, which lies on its axis;
  /// later points move rigidly together), so the effector stays within R_j = |a_{j+1} - a_j| + ...
  /// + |p - a_m| of a_j, and a_j within sum_{i<j} |a_j - a_i| * (the most DOF i can turn) of where
  /// it is. The target is out of reach if for some j it is farther from a_j than both together
  /// plus the tolerance. No proof (false) with a prismatic DOF on the chain or none on it.
  bool out_of_reach(const IkConstraint& goal, const std::vector<int>& dofs, const Eigen::VectorXd& lower,
                    const Eigen::VectorXd& upper) {
    forward_kinematics(fig_, data_, stuck_);
    const Eigen::Vector3d p = world_point(data_, point_.point.segment, point_.point.local);
    std::vector<int> chain;
    for (int k : dofs) {
      if (!fig_.is_ancestor(fig_.dof_segment(k), point_.point.segment)) continue;  // moves no effector
      const Segment& s = fig_.segments[std::size_t(fig_.dof_segment(k))];
      if (s.joint.dofs[std::size_t(k - s.first_dof)].type == Dof::Type::Prismatic) return false;
      chain.push_back(k);
    }
    if (chain.empty()) return false;
    std::sort(chain.begin(), chain.end());  // a parent's DOFs come before its children's
    const std::size_t m = chain.size();
    auto anchor = [&](std::size_t i) -> const Eigen::Vector3d& { return data_.anchor[std::size_t(chain[i])]; };
    std::vector<double> turn(m);  // the most DOF i can turn from the stuck pose (rad, at most pi)
    for (std::size_t i = 0; i < m; ++i) {
      const int k = chain[i];
      turn[i] = std::min(M_PI, std::max(std::abs(upper[k] - stuck_[k]), std::abs(stuck_[k] - lower[k])));
    }
    double reach = (p - anchor(m - 1)).norm();  // R_j, from the tip down
    for (std::size_t j = m; j-- > 0;) {
      if (j + 1 < m) reach += (anchor(j + 1) - anchor(j)).norm();
      double drift = 0.0;
      for (std::size_t i = 0; i < j; ++i) drift += (anchor(j) - anchor(i)).norm() * turn[i];
      if ((goal.target - anchor(j)).norm() > reach + drift + tolerance_) return true;
    }
    return false;
  }
  /// Whether the search's DOFs within its box cannot bring the effector within the tolerance of `goal`.
  bool searched_out_of_reach(const IkConstraint& goal) {
    return searched_.empty() || out_of_reach(goal, searched_, box_lower_, box_upper_);
  }

  /// The walk, then the search, towards `goal`. `known`: its goal configuration, already solved
  /// (null: solved here if the walk fails, as options.goal_configuration says).
  GoalEscapeResult run(const IkConstraint& goal, const Eigen::VectorXd* known, long known_checks) {
    GoalEscapeResult out;
    out.goal_configuration_checks = known_checks;
    out.start_error = error_at(goal, stuck_);
    out.goal_error = out.start_error;
    out.path = {stuck_};

    // 1. Random walk on potential + goal_weight·|effector − target|².
    RandomWalkOptions wo = options_.walk;
    wo.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return motion_free(a, b); };
    wo.descent.trace = nullptr;
    const DescentTerm pull = pull_of(goal);
    auto escaped = [&](const DescentResult& r) { return r.free && error_at(goal, r.q) <= tolerance_; };
    auto score = [&](const DescentResult& r) { return (r.free ? 0.0 : 1.0) + error_at(goal, r.q); };
    // Neither escape can succeed where its DOFs cannot bring the effector within the tolerance
    // (out_of_reach): it is not run (the filter follows only a path that reached).
    // (The walk moves its DOFs within their joint limits, the search within its box.)
    out.walk_out_of_reach = out_of_reach(goal, list_, fig_.q_min(), fig_.q_max());
    out.search_out_of_reach = out.walk_out_of_reach || out_of_reach(goal, searched_, box_lower_, box_upper_);
    const RandomWalkResult w =
        out.walk_out_of_reach ? RandomWalkResult{} : random_walk(body_, stuck_, stuck_, &dofs_, wo, escaped, score, pull);
    out.which = "random_walk";
    out.checks = body_.evaluations();
    out.walks = w.walks;
    out.iterations = w.iterations;
    if (!w.path.empty() && free_at(w.path.back())) {
      const double e = error_at(goal, w.path.back());
      if (e < out.goal_error) {
        out.goal_error = e;
        out.path = w.path;
      }
    }
    if (w.success && out.goal_error <= tolerance_) {
      out.success = true;
      out.path = resample_path(out.path, step_);
      return out;
    }

    // 2. Lazy grid search over the DOFs that move the effector most, towards a goal configuration.
    if (searched_.empty() || out.search_out_of_reach) {
      out.checks = body_.evaluations();
      out.path = resample_path(out.path, step_);
      return out;
    }
    CSpaceProblem p = box_;
    // Past the budget every state and motion is refused without a check, so the search stops within it.
    long budget = 0;  // set when the search starts (the goal configuration's checks come on top)
    auto in_budget = [&] { return options_.search_budget.max_checks <= 0 || body_.evaluations() < budget; };
    p.valid = [&](const Eigen::VectorXd& x) { return in_budget() && free_at(full(x)); };
    p.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      return in_budget() && motion_free(full(a), full(b));
    };
    p.goal_distance = [&](const Eigen::VectorXd& x) { return error_at(goal, full(x)); };
    p.goal_tolerance = tolerance_;
    // The goal configuration roots the search's goal tree.
    if (known) {
      if (known->size() > 0) {
        p.goal_state = state_of(*known);
        out.goal_configuration = *known;
      }
    } else if (options_.goal_configuration) {
      out.goal_configuration = goal_configuration(goal, out.goal_configuration_checks);
      if (out.goal_configuration.size() > 0) p.goal_state = state_of(out.goal_configuration);
    }
    // A coarse grid first, then a finer one if the coarse one proved it has no path, each anchored
    // at the stuck pose, bidirectional when a goal configuration is known, trying the straight way
    // to it from every cell that comes closer to it than any before (within 1.2 rad).
    const long search_start = body_.evaluations();
    budget = search_start + std::max<long>(0, options_.search_budget.max_checks);
    GridSearchResult s;
    for (const int cells : {std::max(2, options_.search_cells), 2 * std::max(2, options_.search_cells)}) {
      if (!in_budget()) break;
      GridSearchOptions go;
      go.cells = cells;
      go.weights = {0.0, 1.0, 0.0};
      go.termination = options_.search_budget;
      go.termination.max_checks = options_.search_budget.max_checks > 0 ? budget - body_.evaluations() : 0;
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
    out.search_checks = body_.evaluations() - search_start;
    out.which = "search";
    out.searches = 1;
    if (!s.path.empty()) {
      const double e = error_at(goal, full(s.path.back()));
      if (s.status == GridSearchResult::Status::Solved || e < out.goal_error) {
        // The search starts from the stuck pose itself (the walk's partial path is dropped).
        out.path.clear();
        out.path.push_back(stuck_);
        for (const Eigen::VectorXd& x : s.path) {
          const Eigen::VectorXd q = full(x);
          if ((q - out.path.back()).lpNorm<Eigen::Infinity>() > 1e-12) out.path.push_back(q);
        }
        out.goal_error = e;
      }
    }
    out.success = s.status == GridSearchResult::Status::Solved && out.goal_error <= tolerance_;
    // A grid path zigzags through cell centres: shortcut it (every shortcut checked as a motion),
    // with at most shortcut_checks more checks.
    if (out.success && options_.shortcut_checks > 0) {
      const long cap = body_.evaluations() + options_.shortcut_checks;
      auto more = [&] { return body_.evaluations() < cap; };
      auto motion = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return motion_free(a, b); };
      out.path = shortcut_path(out.path, motion, more);
      // Then seeded shortcuts between any two poses of it (each checked as a motion), within the same cap.
      out.path = random_shortcuts(resample_path(out.path, step_), step_, options_.walk.seed, motion, more);
    }
    out.checks = body_.evaluations();
    out.path = resample_path(out.path, step_);
    return out;
  }

 private:
  static std::vector<int> dof_list(const Figure& fig, const std::vector<bool>& dofs) {
    if (int(dofs.size()) != fig.dof_count()) throw std::invalid_argument("escape_goal: dofs must have one flag per DOF");
    std::vector<int> list;
    for (int i = 0; i < fig.dof_count(); ++i)
      if (dofs[std::size_t(i)]) list.push_back(i);
    if (list.empty()) throw std::invalid_argument("escape_goal: no DOF to move");
    return list;
  }
  static BodyProximityOptions moving_options(const BodyProximity& full_body, const std::vector<int>& list) {
    BodyProximityOptions bo = full_body.options();
    bo.moving_dofs = list;
    bo.near_within = 0.0;
    return bo;
  }
  // The <= search_dofs DOFs that can move the effector most (|Jacobian column| × open range) at the stuck pose.
  void select_searched() {
    forward_kinematics(fig_, data_, stuck_);
    const Eigen::Matrix3Xd J = point_jacobian(fig_, data_, point_.point.segment, point_.point.local);
    std::vector<std::pair<double, int>> reach;
    for (int k : list_) {
      const double room = std::min(fig_.q_max()[k] - fig_.q_min()[k], 2.0 * options_.search_span);
      const double lever = J.col(k).norm() * room;
      if (lever > 1e-6) reach.emplace_back(lever, k);
    }
    std::stable_sort(reach.begin(), reach.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    if (reach.size() > std::size_t(std::max(1, options_.search_dofs)))
      reach.resize(std::size_t(std::max(1, options_.search_dofs)));
    for (const auto& r : reach) searched_.push_back(r.second);
    searched_mask_.assign(std::size_t(fig_.dof_count()), false);
    for (int k : searched_) searched_mask_[std::size_t(k)] = true;
    if (searched_.empty()) return;
    box_ = box_around(fig_, stuck_, searched_, options_.search_span);
    box_lower_ = fig_.q_min();
    box_upper_ = fig_.q_max();
    for (std::size_t i = 0; i < searched_.size(); ++i) {
      box_lower_[searched_[i]] = box_.lower[Eigen::Index(i)];
      box_upper_[searched_[i]] = box_.upper[Eigen::Index(i)];
    }
  }
  double error_at(const IkConstraint& goal, const Eigen::VectorXd& q) {
    forward_kinematics(fig_, data_, q);
    return (world_point(data_, goal.point.segment, goal.point.local) - goal.target).norm();
  }
  DescentTerm pull_of(const IkConstraint& goal) const {
    const double kg = options_.goal_weight;
    const Figure& fig = fig_;
    return [&fig, kg, goal](const KinematicsData& d, Eigen::VectorXd& g) {
      const Eigen::Vector3d e = world_point(d, goal.point.segment, goal.point.local) - goal.target;
      const Eigen::Matrix3Xd J = point_jacobian(fig, d, goal.point.segment, goal.point.local);
      g = 2.0 * kg * (J.transpose() * e);
      return kg * e.squaredNorm();
    };
  }
  // Only "free?" is asked: BodyProximity::check gives evaluate's verdict without measuring the
  // pairs that cannot change it, and stops at the first collision.
  bool free_at(const Eigen::VectorXd& q) {
    const bool free = body_.check(q).free;
    if (options_.on_check) options_.on_check(q, free);
    return free;
  }
  // The samples resample_path returns for a -> b, so every pose of the returned path is one checked here.
  bool motion_free(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const int k = motion_steps(a, b, step_);
    for (int i = 1; i <= k; ++i)
      if (!free_at(motion_sample(a, b, i, k))) return false;
    return true;
  }
  Eigen::VectorXd full(const Eigen::VectorXd& x) const { return with_state(stuck_, searched_, x); }
  Eigen::VectorXd state_of(const Eigen::VectorXd& q) const {
    Eigen::VectorXd x(Eigen::Index(searched_.size()));
    for (std::size_t i = 0; i < searched_.size(); ++i) x[Eigen::Index(i)] = q[searched_[i]];
    return x;
  }

  const Figure& fig_;
  const Eigen::VectorXd& stuck_;
  IkConstraint point_;  // the effector (every aim's point)
  double tolerance_;
  const GoalEscapeOptions& options_;
  std::vector<int> list_;
  std::vector<bool> dofs_, moving_;
  BodyProximity body_;
  KinematicsData data_;
  double step_;
  std::vector<int> searched_;
  std::vector<bool> searched_mask_;
  CSpaceProblem box_;
  Eigen::VectorXd box_lower_, box_upper_;  // the box as figure-sized bounds (searched DOFs' box, the rest their limits)
};

void check_goal(const IkConstraint& goal) {
  if (goal.type != IkConstraint::Type::PointToPoint)
    throw std::invalid_argument("escape_goal: the goal must be a PointToPoint constraint");
}

}  // namespace

GoalEscapeResult escape_goal(const BodyProximity& full_body, const Eigen::VectorXd& stuck, const IkConstraint& goal,
                             const std::vector<bool>& dofs, double tolerance, const GoalEscapeOptions& options) {
  return escape_goal(full_body, stuck, std::vector<IkConstraint>{goal}, dofs, tolerance, options);  // one target
}

GoalEscapeResult escape_goal(const BodyProximity& full_body, const Eigen::VectorXd& stuck,
                             const std::vector<IkConstraint>& goals, const std::vector<bool>& dofs, double tolerance,
                             const GoalEscapeOptions& options) {
  if (goals.empty()) throw std::invalid_argument("escape_goal: no goal given");
  for (const IkConstraint& g : goals) {
    check_goal(g);
    if (g.point.segment != goals.front().point.segment || g.point.local != goals.front().point.local)
      throw std::invalid_argument("escape_goal: the goals must be targets of one effector point");
  }
  Escape escape(full_body, stuck, goals.front(), dofs, tolerance, options);
  // The first target that has a free goal configuration is aimed at; the last one otherwise (its
  // goal configuration solved, as for one goal, only if its walk fails).
  long checks = 0;
  for (std::size_t i = 0; i + 1 < goals.size(); ++i) {
    // A target the searched DOFs cannot reach has no goal configuration (it must lie within the tolerance).
    if (escape.searched_out_of_reach(goals[i])) continue;
    const Eigen::VectorXd qg = escape.goal_configuration(goals[i], checks);
    if (qg.size() > 0) {
      GoalEscapeResult r = escape.run(goals[i], &qg, checks);
      r.aim = int(i);
      return r;
    }
  }
  GoalEscapeResult r = escape.run(goals.back(), nullptr, checks);
  r.aim = int(goals.size()) - 1;
  return r;
}

}  // namespace posture
