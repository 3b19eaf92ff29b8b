#pragma once
// One motion check: whether the straight joint motion between two poses passes through anything,
// by measuring it at evenly spaced poses with a BodyProximity. The end stage
// (goal_continuation.hpp) checks its moves with it and the tests re-check trajectories with it;
// the collision filter's own check (CollisionFilter::blocked_motion) applies the same criterion
// (passable) to the same samples (motion_steps, motion_sample), skipping the ones a bound proves
// passable.
#include <Eigen/Core>

#include "posture/avoidance_model.hpp"

namespace posture {

/// Whether a pose inside a motion between two checked poses lets it pass: no measured pair deeper
/// than `tolerance` (the floor aside: a half-space cannot be passed through between two poses above
/// it, and a planted foot dips into it by a fraction of a millimetre mid-motion).
inline bool passable(const BodyEvaluation& e, double tolerance) { return e.clearance >= -tolerance; }

struct MotionCheck {
  bool free = true;     // every sample passable
  int steps = 1;        // the motion is cut into this many equal steps (motion_steps)
  int checked = 0;      // samples measured (the poses strictly between a and b)
  int blocked_at = -1;  // the first impassable sample (1 .. steps-1), or -1
  BodyEvaluation hit;   // its evaluation
};

/// The motion a -> b measured at its samples strictly between a and b (motion_sample's poses at
/// most `step` apart, max-norm), each against `body`'s penetration tolerance; stops at the first
/// impassable one. a and b themselves are the caller's to check (they are usually measured anyway).
MotionCheck check_motion(BodyProximity& body, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step = 0.01);

}  // namespace posture
