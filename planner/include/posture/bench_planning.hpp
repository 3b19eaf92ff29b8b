#pragma once
// Planning problems of the `escape` and `reach` suites and the methods run on them.
//
// A problem: the figure, a scene, a full base pose (every DOF not searched stays there, and the
// segments they move are frozen as obstacles), the searched DOFs with their bounds, and start
// and goal states in that subspace (rad). Every method sees the same validity checker:
// BodyProximity (analytic distances) says the pose is free (no penetration deeper than 1 mm).
//
// escape families (hand/arm traps, right arm: shoulder flex/abduct/rotate + elbow flex, + forearm
// pronation from difficulty 3): "box" (hand inside a box open on the forearm's side), "pillar"
// (a pillar on the straight way), "shelf" (a board between start and goal heights), "bars"
// (two bars, the straight way through one of them), "back" (goal hand behind the back).
// Difficulty 0..4 grows obstacle size / narrows the passage. Full suite: 5 families × 5
// difficulties × 4 = 100 problems; quick: 5 × 2 = 10.
// reach: right arm (shoulder 3, elbow, pronation, wrist flex) + spine (lumbar flex; + thorax
// twist at 8 DOFs, + wrist deviation at 9, + lumbar lateral bend at 10) = 7 to 10 DOFs in turn,
// into seeded clutter of 6–24 obstacles. Full: 40 problems (10 per DOF count); quick: 4.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/bench_result.hpp"
#include "posture/bench_suite.hpp"
#include "posture/bench_sweep.hpp"
#include "posture/figure.hpp"
#include "posture/scene.hpp"

namespace posture::bench {

struct PlanningProblem {
  std::string family;
  int difficulty = 0;
  Scene scene;
  Eigen::VectorXd q_base;          // full pose
  std::vector<int> dofs;           // figure DOF indices searched
  std::string effector = "right_palm";  // site the problem moves (the search's lines and retreat follow it)
  Eigen::VectorXd lower, upper;    // bounds of the searched DOFs (rad)
  Eigen::VectorXd start, goal;     // subspace states (rad)
  bool straight_line_blocked = false;  // the straight joint-space path collides (a real trap)
  /// A collision-free path start -> goal found at generation time (checked every 0.05 rad at the
  /// shared checker's tolerance): the proof that the problem can be solved. Escape problems are
  /// only kept with one (see make_escape_problem).
  std::vector<Eigen::VectorXd> witness;
  std::string witness_kind;        // "straight", "via" (one or two intermediate states), "RRTConnect", "lattice"
  long witness_checks = 0;         // checks the neutral (lattice) witness search spent (0: not run)
  Eigen::VectorXd full(const Eigen::VectorXd& x) const;
};

/// Budget of one planning run: the deterministic collision-check budget, and a wall-clock cap
/// (a safety net; a run stopped by it is marked unsolved and is not reproducible).
struct PlanningBudget {
  long checks = 20000;
  double seconds = 10.0;
};

/// The shared checker's options for a problem searching `dofs`: analytic distances, free = no
/// pair deeper than 1 mm, the descent's penetration weight 100.
BodyProximityOptions checker_options(const std::vector<int>& dofs);

/// Generates problem `index` of the escape (families cycle, difficulty = (index / 5) % 5) or
/// reach suite from `seed`. Start and goal are always free. An escape problem is kept only with a
/// witness path (PlanningProblem::witness): the straight way, else a path through one or two
/// seeded random via states, else a long OMPL RRTConnect run (30000 checks, its own seed stream,
/// at most 2 per problem); a candidate without one is resampled, so every problem is solvable.
/// With neutral_checks > 0 a problem whose witness came from RRTConnect also gets a
/// planner-neutral one where it can (bench_witness.hpp's lattice flood fill within that many
/// checks: 0.2 rad lattice steps first, then 0.1, then 0.05, each step checked every 0.05 rad;
/// the path re-checked every 0.05 rad): it replaces the RRTConnect witness (kind
/// "lattice"); the problem itself (scene, start, goal) is the same.
PlanningProblem make_escape_problem(const Figure& figure, int index, std::uint64_t seed, long neutral_checks = 0);
PlanningProblem make_reach_problem(const Figure& figure, int index, std::uint64_t seed);

/// Methods: "descent", "descent+walk", "descent+search", "full" (descent, walk, then search),
/// "astar" (descent then A* search), "search" (best-first grid search alone), "RRTConnect",
/// "PRM", "KPIECE1" (OMPL, when built with it). Fills solved, time, checks, cells, path length,
/// clearance and comfort of `row`.
void run_planning_method(const Figure& figure, const PlanningProblem& problem, const std::string& method,
                         std::uint64_t seed, const PlanningBudget& budget, BenchRow& row);

/// Result of an OMPL planner on a problem (bench_ompl.cpp).
struct OmplOutcome {
  bool solved = false;
  std::vector<Eigen::VectorXd> path;
  long checks = 0;
  double seconds = 0.0;
};
bool have_ompl();
/// The suite's certified motion checks for an OMPL run (bench_sweep.hpp), the same ones our
/// methods use: `measure` checks a state (or recalls it: a state measured before is not checked
/// again) and returns {free, certificate} (per certificate group, then the moving pairs), each
/// entry wanted up to its entry of the second argument (m; infinity: all of it, see
/// certified_motion); `known` recalls a state's certificate without checking (NaN: not
/// measured); `evaluations` counts the checks really made (the budget and the reported checks
/// use it); `bound` has as many entries as the certificates.
struct OmplCertifier {
  std::function<std::pair<bool, Clearances>(const Eigen::VectorXd&, const Clearances&)> measure;
  std::function<Clearances(const Eigen::VectorXd&)> known;
  std::function<long()> evaluations;
  SweepBound bound;
};
/// planner: "RRTConnect", "PRM" or "KPIECE1"; valid: the shared checker; seeded, deterministic
/// under the check budget (PRM's solution check runs in-line every 32 checks instead of in
/// OMPL's parallel thread). With `certifier`, states are checked through it and motions by
/// certified_motion (bench_sweep.hpp), as ours are; without, every motion sample is checked.
OmplOutcome run_ompl(const std::string& planner, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                     const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                     const std::function<bool(const Eigen::VectorXd&)>& valid, std::uint64_t seed,
                     const PlanningBudget& budget, const OmplCertifier* certifier = nullptr);

/// True if the polyline `path` (subspace states) is collision-free under the problem's shared
/// checker, sampled every `resolution` rad (max-norm) including its ends.
bool path_free(const Figure& figure, const PlanningProblem& problem, const std::vector<Eigen::VectorXd>& path,
               double resolution = 0.05);

std::unique_ptr<Suite> make_escape_suite(const SuiteOptions& options);
std::unique_ptr<Suite> make_reach_suite(const SuiteOptions& options);

}  // namespace posture::bench
