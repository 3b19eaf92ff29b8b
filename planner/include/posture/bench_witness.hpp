#pragma once
// A planner-neutral proof that a planning problem can be solved: an exhaustive breadth-first
// flood fill over a fine joint lattice (offline; no heuristic, no sampling, no goal connection,
// none of the benchmarked planners' ideas).
//
// The lattice is start + k·step in every DOF (step = the suite's motion resolution, 0.05 rad, so a
// lattice step is a motion checked by its two ends; or a multiple of it, edge_samples × 0.05 rad,
// whose steps are also checked at the points between their ends). Two fills grow breadth-first, one from the
// start and one from the goal's nearest lattice point (reached from the goal by a checked straight
// motion); the one with the smaller frontier grows next, and every lattice point is checked once.
// They meet when one steps onto a point the other has reached: the path runs start ... meeting
// point ... goal. Within the lattice and the bounds this finds a path whenever one exists, given
// the checks; when the fills run out of budget the problem stays unproved by this method.
#include <Eigen/Core>
#include <functional>
#include <vector>

namespace posture::bench {

struct LatticeWitness {
  std::vector<Eigen::VectorXd> path;  // start ... goal; empty when not found
  long checks = 0;                    // validity checks spent
  long points = 0;                    // lattice points reached (both fills)
  bool exhausted = false;             // a fill drained: no lattice path at all (not a budget stop)
};

/// `valid`: the shared checker; `motion_free`: a checked straight motion (for the goal's link to
/// the lattice). Deterministic (fixed neighbour order, FIFO). `edge_samples` > 1 (a lattice
/// coarser than the motion resolution, step = edge_samples × resolution): each lattice step is
/// also checked at the edge_samples - 1 points between its ends (counted in `checks`); a free
/// point whose step from one neighbour collides can still be entered from another.
LatticeWitness lattice_witness(const std::function<bool(const Eigen::VectorXd&)>& valid,
                               const std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>& motion_free,
                               const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const Eigen::VectorXd& start,
                               const Eigen::VectorXd& goal, double step, long max_checks, int edge_samples = 1);

}  // namespace posture::bench
