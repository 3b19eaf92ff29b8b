#pragma once
// Escape from a local minimum of a motion's goal inside a transit (paper section 4.4).
//
// The avoidance can hold a motion's goal back for good: a hand rising under a shelf towards a
// target above it is pushed back under the board every frame, and plain descent (or the
// behaviours' straight pull) never brings it round the edge. Over the DOFs that motion moves
// (e.g. a reach's arm chain), with the rest of the body frozen where it is:
//   1. a seeded random walk (random_walk.hpp) descending potential + goal_weight·|effector − target|²,
//      every segment of its path checked as a motion; it has escaped when its end is free and within
//      `tolerance` of the target;
//   2. if that fails, a lazy grid search (grid_search.hpp) over the <= search_dofs of those DOFs
//      that can move the effector most (|Jacobian column| × the range open to the DOF), within
//      ±search_span of the stuck pose and the joint limits, anchored at the stuck pose, best-first
//      on closeness to the target, every step checked as a motion; a cell within `tolerance` of
//      the target is the goal. As in the escape suite's `full` method (bench_planning.hpp), the
//      search knows a goal configuration: the goal solved by IK over the searched DOFs without
//      regard to collision (the behaviours' own solve), descended to a free pose near it when it
//      collides; from it a second tree grows towards the stuck pose (bidirectional), and every
//      cell that comes closer to it tries the straight motion there. A coarse grid (search_cells
//      per DOF) first, then one twice as fine if the coarse one proves it has no path.
// A path the search found is shortcut: corner to corner (shortcut_path), then between any two of
// its poses drawn by a seeded generator, every shortcut checked as a motion (shortcut_checks).
// The result is a collision-free path of full joint vectors from the stuck pose to where the
// escape ended (consecutive poses at most `motion_step` apart in every DOF), which the collision
// filter plays over the following frames.
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/cspace.hpp"
#include "posture/ik.hpp"
#include "posture/random_walk.hpp"

namespace posture {

struct GoalEscapeOptions {
  RandomWalkOptions walk = default_walk();  // seed, number of walks, amplitude, descent
  static RandomWalkOptions default_walk() {
    RandomWalkOptions w;
    w.max_walks = 6;
    w.amplitude = 0.3;
    w.descent.pose_weight = 0.0;
    w.descent.max_iterations = 80;
    return w;
  }
  double goal_weight = 1.0;       // weight of |effector − target|² (m² per m²) in the walk's descent
  int search_dofs = 5;            // at most this many DOFs in the grid search
  int search_cells = 10;          // cells per DOF (coarse level; the fine one has twice as many)
  double search_span = 3.2;       // rad either side of the stuck pose (within the joint limits: all of it)
  bool goal_configuration = true; // solve the goal by IK for a goal state (bidirectional search)
  int goal_seeds = 6;             // random IK starts for it (besides the stuck pose and neutral)
  /// Collision checks the goal configuration may spend (its own budget, not the search's): no
  /// further start is tried once they are spent (0: no limit).
  long goal_configuration_checks = 1000;  // it spends 90-330 in the trap transit
  Termination search_budget = default_budget();
  static Termination default_budget() {
    Termination t;
    // Collision checks of the search (the walk's and the goal configuration's come on top). The
    // trap transit's escape needs 2,900 to 9,100 of them depending on where the hand is stuck
    // (session 11: 2,900 with the planes keyed by segment, 4,300 keyed by obstacle, 9,100 with
    // other uncommitted edits in the tree); 3,000 was at the edge.
    t.max_checks = 12000;
    t.max_expansions = 0;         // the check budget decides
    t.max_seconds = 20.0;         // a guard only: the check budget decides (runs repeat exactly)
    return t;
  }
  double motion_step = 0.05;      // rad: paths are checked (and returned) at this joint resolution
  /// Called with every pose escape_goal's state and motion checks test and whether it was free
  /// (e.g. a test recording them); not for the poses inside the walk's descents.
  std::function<void(const Eigen::VectorXd& q, bool free)> on_check;
  long shortcut_checks = 600;     // checks the shortcutting of a found search path may spend (0: none)
};

struct GoalEscapeResult {
  bool success = false;
  std::string which;              // "random_walk" or "search": the last method run
  int walks = 0;                  // random walks run
  int searches = 0;               // grid searches run (0 or 1)
  long cells_checked = 0;         // grid cells checked for collision
  long cells_visited = 0;         // grid cells expanded
  int iterations = 0;             // descent iterations of the walks
  long checks = 0;                // collision checks in all (walk, goal configuration, search, shortcuts)
  long goal_configuration_checks = 0;  // of those, the goal configuration's
  long search_checks = 0;         // of those, the grid search's
  Eigen::VectorXd goal_configuration;  // the free goal state the search aimed at (empty: none found)
  double start_error = std::numeric_limits<double>::infinity();  // effector to target at the stuck pose, m
  double goal_error = std::numeric_limits<double>::infinity();   // at the end of `path`, m
  std::vector<Eigen::VectorXd> path;  // stuck pose ... end (the best found when not successful)
  int aim = 0;                    // the target aimed at: its index in the goals given
  /// A reach bound proved that the walk's DOFs (all given) / the search's (the <= search_dofs
  /// chosen) cannot bring the effector within the tolerance of the aimed target: that escape (and
  /// for the search its goal configuration) was not run. The walk's bound implies the search's.
  bool walk_out_of_reach = false, search_out_of_reach = false;
};

/// `goal` is a PointToPoint constraint (effector point, target); `dofs` (size dof_count) the DOFs
/// the escape may move. `body` gives the figure, the scene and the distance options; the escape
/// measures with its own model of the moving segments only, with `body`'s allowed touches (a
/// planted support may sink into what it rests on as in the frame's own check). Throws std::invalid_argument unless
/// the goal is a PointToPoint constraint and some DOF is given.
GoalEscapeResult escape_goal(const BodyProximity& body, const Eigen::VectorXd& stuck, const IkConstraint& goal,
                             const std::vector<bool>& dofs, double tolerance, const GoalEscapeOptions& options = {});

/// The same escape with a choice of targets for one effector point, in order of preference (e.g.
/// a motion goal where its motion ends, then this frame's interpolated target): it aims at the
/// first that has a goal configuration (free, within `tolerance`, solved as the search's), else
/// at the last (GoalEscapeResult::aim says which; goal_configuration_checks counts every target's).
/// An end the limb cannot reach free from where the rest of the body is now is no goal for this
/// escape. Throws std::invalid_argument as escape_goal, for no goal, or for goals of different points.
GoalEscapeResult escape_goal(const BodyProximity& body, const Eigen::VectorXd& stuck,
                             const std::vector<IkConstraint>& goals, const std::vector<bool>& dofs, double tolerance,
                             const GoalEscapeOptions& options = {});

/// A C-space box over `dofs` (figure DOF indices) around q: q ± span within the joint limits, the
/// start state q's values (the grid searches of both escapes).
CSpaceProblem box_around(const Figure& figure, const Eigen::VectorXd& q, const std::vector<int>& dofs, double span);
/// q with a box state x written into its `dofs`.
Eigen::VectorXd with_state(Eigen::VectorXd q, const std::vector<int>& dofs, const Eigen::VectorXd& x);

/// How many equal steps the straight motion a -> b takes at most `max_step` (max-norm) apart, and
/// its k-th of `steps` poses (k = steps is exactly b): the samples escape_goal's motion checks visit.
int motion_steps(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double max_step);
Eigen::VectorXd motion_sample(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int k, int steps);
/// Greedy shortcutting of a joint-space path: from each pose, the straight motion to the farthest
/// later pose that `motion_free` accepts (trying n, n/2, n/4, ... poses ahead); once `more` (if
/// set) says no, the rest of the path is kept as it is.
std::vector<Eigen::VectorXd> shortcut_path(const std::vector<Eigen::VectorXd>& path,
                                           const std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>& motion_free,
                                           const std::function<bool()>& more = {});
/// Cuts a joint-space path into poses at most `max_step` apart (max-norm), keeping its corners:
/// the poses motion_sample gives for each of its segments, so a path whose segments were checked
/// at max_step comes back as exactly the poses checked.
std::vector<Eigen::VectorXd> resample_path(const std::vector<Eigen::VectorXd>& path, double max_step);

}  // namespace posture
