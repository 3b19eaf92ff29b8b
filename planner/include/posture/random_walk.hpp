#pragma once
// Random-walk escape from a local minimum (paper section 4.4): perturb the involved DOFs by a
// uniform random offset in [-amplitude, amplitude] (rad), descend again, at most `max_walks`
// times. Seeded (std::mt19937_64, own uniform mapping): the same seed gives the same walks on
// every platform.
//
// The walk returns the path it took, not only where it ended: from the stuck pose, each
// perturbation (a straight joint-space move) and every accepted iterate of the descent that
// follows it. With `motion_valid` set, every segment of that path is checked (e.g. sampled at a
// fixed joint resolution) as it is made; a walk stops at its first colliding segment and ends at
// the last pose reached collision-free, so the returned path is a valid motion end to end.
#include <cstdint>
#include <functional>
#include <vector>

#include "posture/descent.hpp"

namespace posture {

struct RandomWalkOptions {
  int max_walks = 8;
  double amplitude = 0.2;          // rad
  std::uint64_t seed = 1;
  bool restart_from_best = true;   // each walk starts from the best pose so far (else the stuck pose)
  DescentOptions descent;          // its `trace` is ignored (the walk records its own)
  /// Optional motion validator on full poses: true if the straight motion from -> to is free.
  /// Empty: the path's segments are not checked.
  std::function<bool(const Eigen::VectorXd& from, const Eigen::VectorXd& to)> motion_valid;
  /// Optional, used instead of motion_valid when set: the same question, told how the walk's
  /// descent measured `to` (every end of a walk segment is a pose the descent evaluated: the
  /// perturbation is its start, the rest its iterates), so the validator need not measure `to`
  /// again (a colliding `to` is a colliding motion).
  std::function<bool(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const TracedMeasure& to_measure)>
      motion_valid_measured;
  /// An outside budget (e.g. the caller's collision checks): when set and true before a walk,
  /// no more walks are made (RandomWalkResult::budget_spent).
  std::function<bool()> exhausted;
};

struct RandomWalkResult {
  bool success = false;
  int walks = 0;                   // walks run
  int iterations = 0;              // descent iterations over all walks
  int truncated_walks = 0;         // walks stopped at a colliding segment (motion_valid set)
  bool budget_spent = false;       // stopped because RandomWalkOptions::exhausted said so
  DescentResult best;              // the successful (or best) walk's end (its pose is path.back())
  /// Full poses from q_stuck to best.q: the walks that led there (with restart_from_best, the
  /// chain of improving walks), each perturbation and descent step a segment.
  std::vector<Eigen::VectorXd> path;
};

/// success(r) decides when a walk has escaped (default: r.free). `score` ranks failed walks
/// (lower is better; default: r.objective). `extra` is passed to every descent.
RandomWalkResult random_walk(BodyProximity& body, const Eigen::VectorXd& q_stuck, const Eigen::VectorXd& q_ref,
                             const std::vector<bool>* mask, const RandomWalkOptions& options,
                             const std::function<bool(const DescentResult&)>& success = {},
                             const std::function<double(const DescentResult&)>& score = {},
                             const DescentTerm& extra = {});

}  // namespace posture
