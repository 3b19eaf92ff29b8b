#pragma once
// Local-minimum detection (paper section 4.4): the descent no longer makes progress while the
// pose still carries potential (is still colliding), or the goal is no longer approached.
#include <limits>

#include "posture/descent.hpp"

namespace posture {

/// True if the descent stalled (or ran out of iterations) while still colliding.
inline bool stuck_in_collision(const DescentResult& r) { return !r.free && (r.stalled || r.budget_exhausted); }

/// Watches a goal distance over successive attempts: stuck when it has not improved by at least
/// `min_progress` (m) for `patience` updates in a row while still above `goal_tolerance`.
class ProgressMonitor {
 public:
  ProgressMonitor(double goal_tolerance, double min_progress = 1e-3, int patience = 3)
      : tol_(goal_tolerance), min_progress_(min_progress), patience_(patience) {}
  /// Feed the current goal distance; returns true when stuck.
  bool update(double distance) {
    if (distance <= tol_) {
      idle_ = 0;
      best_ = distance;
      return false;
    }
    if (distance < best_ - min_progress_) {
      best_ = distance;
      idle_ = 0;
    } else {
      ++idle_;
    }
    return idle_ >= patience_;
  }
  void reset() {
    best_ = std::numeric_limits<double>::infinity();
    idle_ = 0;
  }
  double best() const { return best_; }

 private:
  double tol_, min_progress_;
  int patience_;
  double best_ = std::numeric_limits<double>::infinity();
  int idle_ = 0;
};

/// A motion goal held back by collision over successive frames: `update` is fed, once per frame,
/// how far the accepted pose misses the goal and how far the behaviours' own proposal misses it.
/// The goal is held when the accepted pose misses it by more than `hold` beyond the proposal; it
/// is a local minimum once it has been held without being approached (by min_progress) for
/// `patience` frames in a row.
class GoalHold {
 public:
  explicit GoalHold(double hold = 0.02, int patience = 3, double min_progress = 2e-3)
      : hold_(hold), monitor_(0.0, min_progress, patience) {}
  /// Returns true when the goal is stuck (held and not approached for `patience` frames).
  bool update(double accepted_error, double proposed_error) {
    held_ = accepted_error - proposed_error > hold_;
    if (!held_) {
      monitor_.reset();
      return false;
    }
    return monitor_.update(accepted_error);
  }
  bool held() const { return held_; }
  void reset() { monitor_.reset(); }

 private:
  double hold_;
  ProgressMonitor monitor_;
  bool held_ = false;
};

}  // namespace posture
