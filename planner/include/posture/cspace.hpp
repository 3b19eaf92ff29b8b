#pragma once
// An abstract planning problem over a few DOFs (OMPL style: the planner knows only a box of
// states, a validity checker, a goal and a termination condition), so the lazy grid search here
// and OMPL's planners can be run on the same problems with the same checker.
//
// States are vectors of `lower.size()` DOF values (rad) in the problem's own DOF order.
#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace posture {

struct CSpaceProblem {
  Eigen::VectorXd lower, upper;   // state bounds (per DOF)
  Eigen::VectorXd start;          // start state (inside the bounds)
  /// State validity checker: true if the state is collision-free. Called once per grid cell the
  /// search reaches (the C-space is never built up front).
  std::function<bool(const Eigen::VectorXd&)> valid;
  /// Distance of a state to the goal (>= 0, any metric, e.g. hand to target in metres).
  std::function<double(const Eigen::VectorXd&)> goal_distance;
  double goal_tolerance = 0.0;    // a state is a goal when goal_distance <= this
  /// A goal state, if one is known (e.g. from inverse kinematics): its cell is a goal cell and it
  /// is appended to the path when valid; A* uses it for its heuristic.
  std::optional<Eigen::VectorXd> goal_state;
  /// Comfort of the step from -> to, in [0, 1] (1: most comfortable). Empty: always 1.
  std::function<double(const Eigen::VectorXd& from, const Eigen::VectorXd& to)> comfort;
  /// Optional motion validator: true if the straight joint-space motion between two (valid)
  /// neighbouring states is collision-free (e.g. checked at a fine resolution). Empty: only the
  /// states are checked.
  std::function<bool(const Eigen::VectorXd& from, const Eigen::VectorXd& to)> motion_valid;
  /// Clearance of a state (m), recorded for the path's poses only. Empty: NaN.
  std::function<double(const Eigen::VectorXd&)> clearance;
  /// Optional extra step directions at a state (problem units, any length, zero ones ignored):
  /// besides the 2·d steps of one cell along one DOF, the grid search also steps from each
  /// expanded state along each of these, scaled to one cell (the largest component, in cells of
  /// its DOF, is 1). Such a state is kept as it is (off the cell centres) and filed under the cell
  /// it falls in, so a cell still holds one state. Meant for ways out that are diagonals in joint
  /// space, e.g. the joint motion that moves a hand along its forearm. Empty: axis steps only.
  std::function<std::vector<Eigen::VectorXd>(const Eigen::VectorXd&)> step_directions;

  int dimension() const { return static_cast<int>(lower.size()); }
};

/// When a search must stop (every budget applies; 0 or negative: no limit on that one).
struct Termination {
  long max_checks = 100000;       // validity checks
  long max_expansions = 100000;   // cells expanded
  double max_seconds = 10.0;      // wall time
  /// An outside budget (e.g. the caller's collision checks, spent in its own validity and motion
  /// checks too): when set and true, the search stops and reports Budget, not "no path". Checked
  /// by every planner loop before each step, and once more when the open list has drained (a
  /// checker that refuses every state once its budget is spent drains it).
  std::function<bool()> exhausted;

  /// Starts the clock.
  void start() { t0_ = std::chrono::steady_clock::now(); }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  bool time_out() const { return max_seconds > 0 && elapsed() > max_seconds; }
  bool outside_budget_spent() const { return exhausted && exhausted(); }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace posture
