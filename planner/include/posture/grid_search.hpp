#pragma once
// Incremental (lazy) search over a discretised C-space (paper section 4.4). The box of a
// CSpaceProblem is cut into `cells` intervals per DOF; a cell's pose is its centre. A cell is
// checked for collision only when the search first reaches it (as a neighbour of an expanded
// cell), never the whole grid up front: cells live in a hash table keyed by their indices, so
// memory grows with the cells reached, not with cells^d, and any number of DOFs (up to 16) works.
// Neighbours are the 2·d cells one step along one DOF, plus, when the problem gives extra step
// directions (CSpaceProblem::step_directions), one cell along each of them: those states stay
// where the step put them (off the cell centres) and are filed under the cell they fall in.
//
// anchor_at_start shifts the grid so that the start state is a cell centre (the first steps then
// leave the start along the DOFs, by exactly one cell width). With a known goal state and
// connect_radius > 0, every expanded cell that comes closer to the goal than any before, and lies
// within connect_radius (max-norm, in the problem's units) of it, tries the straight motion to the
// goal state (motion_valid); when it is free the search ends there.
//
// Orderings:
//   BestFirst  expand the open cell with the highest promising-index (promising_index.hpp);
//              comfort is the problem's comfort of the step parent -> cell.
//   Greedy     the paper's reading: from the cell just expanded, go on to its neighbour with the
//              highest promising-index; only when none of them is free (or its step collides)
//              fall back to the best neighbour of the cell expanded before it, and so on (a
//              depth-first search that takes neighbours best first, with backtracking).
//   AStar      expand the open cell with the lowest g + w·h: g = steps so far, each costing
//              1 + (1 - comfort); h = grid distance to the goal cell (goal_state known; with
//              step costs >= 1 it is consistent, so w = 1 gives shortest paths) or
//              cells · (1 - closeness); w = astar_weight.
// The path runs from the start state through cell centres to the goal (goal_state appended if
// it is valid). Colliding cells are recorded (promise 0) and never entered; with a motion
// validator, a step whose motion collides is not taken (the cell may still be entered from
// another neighbour).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "posture/cspace.hpp"
#include "posture/promising_index.hpp"

namespace posture {

enum class SearchOrder { BestFirst, AStar, Greedy };
/// "best-first", "astar" or "greedy"; throws std::invalid_argument otherwise.
SearchOrder parse_search_order(const std::string& s);
std::string to_string(SearchOrder o);

struct GridSearchOptions {
  int cells = 10;                 // per DOF
  SearchOrder order = SearchOrder::BestFirst;
  PromiseWeights weights;
  Termination termination;
  bool anchor_at_start = false;   // the start state is a cell centre
  double connect_radius = 0.0;    // try the straight motion to goal_state from closer cells (0: off)
  /// Lazy evaluation: a cell, and the step into it from its parent, are checked only when the
  /// cell is taken from the open list to be expanded, not when it is generated as a neighbour
  /// (about 2·d times fewer checks). A cell whose step from its parent collides goes back to
  /// unreached (another expanded neighbour may still reach it). The free-space factor then counts
  /// neighbours not known to collide.
  bool lazy = false;
  /// A*: the key is g + astar_weight · h (weighted A*; > 1 trades optimality, at most that
  /// factor, for far fewer expansions). Must be >= 1.
  double astar_weight = 1.0;
  /// Bidirectional (BestFirst and AStar, with a free goal_state): a second tree grows from the
  /// goal state towards the start, the two taking turns, each with the same ordering and
  /// laziness (its closeness and heuristic measured to the start). The trees join when one steps
  /// into a cell the other has expanded (that step checked), or when an expanded cell that comes
  /// closer to the other tree's nearest expanded cell than any of its tree before, within
  /// connect_radius, reaches it by a checked straight motion (this replaces the goal connection).
  /// A local minimum on either side (a box around the start, a shelf over the goal) then costs
  /// only the cells on its side up to where the trees meet.
  bool bidirectional = false;
  /// Bidirectional: the goal tree starts expanding only once the start tree has expanded this
  /// many cells in a row without coming closer to the goal (0: from the first expansion). Until
  /// then the goal state is the goal tree's only cell, and the start tree's connections go to it.
  long bidirectional_after = 0;
};

struct SearchedCell {
  Eigen::VectorXd q;      // cell centre (problem DOF order)
  double promise = 0.0;   // promising-index when generated (0 when colliding)
  bool free = false;
  bool expanded = false;
};

struct GridSearchResult {
  enum class Status { Solved, NoPath, Budget };
  Status status = Status::NoPath;
  std::string message;                 // what stopped the search
  std::vector<Eigen::VectorXd> path;   // start ... goal (or the best found when not solved)
  std::vector<double> path_clearance;  // per path pose (problem.clearance), m
  long cells_visited = 0;              // cells expanded
  long cells_checked = 0;              // validity checks (grid cells plus an off-grid goal state)
  long grid_cells = 0;                 // cells^d (saturated at LONG_MAX)
  long goal_connections = 0;           // straight motions to the goal state (or the other tree) tried
  long goal_tree_cells = 0;            // of cells_visited, those expanded by the goal tree (bidirectional)
  long edge_checks = 0;                // motion_valid calls (steps between neighbouring cells)
  double best_goal_distance = 0.0;     // of the last path pose
  double seconds = 0.0;
  std::vector<SearchedCell> cells;     // every cell the search reached, in the order reached
};
std::string to_string(GridSearchResult::Status s);

/// Runs the search. Throws std::invalid_argument on an ill-formed problem (sizes, bounds, no
/// checker, cells < 2, more than 16 DOFs).
GridSearchResult grid_search(const CSpaceProblem& problem, GridSearchOptions options);

}  // namespace posture
