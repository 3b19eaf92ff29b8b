#include "posture/motion_check.hpp"

#include "posture/goal_escape.hpp"

namespace posture {

MotionCheck check_motion(BodyProximity& body, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step) {
  MotionCheck r;
  const double tolerance = body.options().penetration_tolerance;
  r.steps = motion_steps(a, b, step);
  for (int i = 1; i < r.steps; ++i) {
    ++r.checked;
    BodyEvaluation e = body.evaluate(motion_sample(a, b, i, r.steps));
    if (!passable(e, tolerance)) {
      r.free = false;
      r.blocked_at = i;
      r.hit = std::move(e);
      return r;
    }
  }
  return r;
}

}  // namespace posture
