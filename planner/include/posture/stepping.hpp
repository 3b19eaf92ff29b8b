#pragma once
// Automatic stepping: the balance behaviour's "with the feet moving if they must" (issue 4).
//
// While the figure stands on its feet alone (every contact carrying weight is a foot, every foot
// planted and no motion of the arc moving one over the next step's time), each frame the stepper
// looks at the pose the behaviours were solved into:
//   - the centre of mass is off the support polygon (balance could not keep it: e.g. a forward
//     joint motion leaning the body out), or
//   - the COM is pressed against the balance margin (within 1 cm) while a goal is held back, and solving
//     the same frame without the balance behaviour (from the same start) takes that goal at least
//     `held_back` nearer and the COM off the feet (a reach or a lean that carries the COM out), or
//   - the COM is pressed against the margin with no goal active and its velocity carries it off
//     the polygon within a step's time (what the IK may not move, a forward joint motion, leans
//     the body out).
// Then one foot steps toward where the COM is going (the COM, led by its velocity over half a
// step, or where the unbalanced solve put it): the foot and the length are the smallest step along
// that direction that makes the feet's new polygon hold that COM `clearance` inside, feet staying
// on their sides, at most `max_length`. The step is an ordinary contact motion (the foot unloads,
// the balance behaviour moves the COM over the other foot, the foot lifts, travels and lands, then
// is planted), so the frames record it: its name in the active motions, the foot leaving and
// rejoining the support contacts. The balance behaviour then goes on over the new polygon.
// Deterministic: no random choice (ties go to the trailing foot, then the first foot listed).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "posture/behaviour_state.hpp"
#include "posture/body_map.hpp"
#include "posture/figure.hpp"
#include "posture/ik.hpp"
#include "posture/kinematics.hpp"
#include "posture/motion.hpp"
#include "posture/motion_sequence.hpp"

namespace posture {

struct SteppingOptions {
  bool enabled = false;
  std::vector<std::string> feet = {"left_foot", "right_foot"};  // contact groups that may step
  double duration = 0.6;    // s: unloading, swing and landing of one step
  double unload = 0.35;     // share of the step spent shifting the weight off the foot
  double lift = 0.05;       // m: swing height at mid-step
  double max_length = 0.5;  // m: longest step
  double clearance = 0.04;  // m: the COM the step aims for lies this far inside the new polygon
  double held_back = 0.03;  // m (or rad): a goal held back by balance gets this much nearer without it
  double min_width = 0.12;  // m: the feet stay at least this far apart across the heading
};

/// A step decided by the stepper.
struct StepPlan {
  int group = -1;                        // the foot (BodyMap contact group)
  std::vector<Eigen::Vector3d> targets;  // world landing point of each of its points
  Eigen::Vector2d aim = Eigen::Vector2d::Zero();  // the COM the new polygon is made to hold
  bool off_balance = false;              // why: the COM was off the support (else: a goal held back)
};

/// Per contact group of `body`: whether a contact or release motion of `arc` runs during part of
/// [from, to] (s, the arc's time): such a group is the arc's to move, not the stepper's.
std::vector<bool> reserved_contacts(const BodyMap& body, const MotionSequence& arc, double from, double to);

class Stepper {
 public:
  Stepper(const Figure& figure, const BodyMap& body, SteppingOptions options);
  const SteppingOptions& options() const { return options_; }
  /// Forget the COM history and any step in progress (at the start of a run).
  void reset();
  /// After a frame at time t (s, any clock) was solved and accepted: `data` holds its forward
  /// kinematics, `constraints` the behaviours it was solved with from `q_start` (free_dofs as in
  /// the solve). `reserved[g]`: a motion of the arc moves contact group g before the step could
  /// end. Returns the step to take now, if balance needs one.
  std::optional<StepPlan> check(double t, const KinematicsData& data, const BehaviourState& state,
                                const std::vector<IkConstraint>& constraints, const Eigen::VectorXd& q_start,
                                const IkOptions& ik, const std::vector<bool>* free_dofs,
                                const std::vector<bool>& reserved);
  /// The contact motion that carries out a step starting at `start` (s, in the arc's time).
  MotionSpec motion(const StepPlan& plan, double start) const;
  /// Where a foot should go so the feet's polygon holds `aim` `clearance` inside: the shortest
  /// such step; if none within max_length does, the full-length step that brings the polygon
  /// nearest to it (nullopt: no step brings it nearer than now).
  std::optional<StepPlan> plan_step(const BehaviourState& state, const Eigen::Vector2d& aim) const;
  int steps_taken() const { return steps_; }

 private:
  const Figure* figure_;
  const BodyMap* body_;
  SteppingOptions options_;
  std::vector<int> feet_;        // contact group of each foot
  KinematicsData scratch_;       // the solve without balance
  double busy_until_ = -1e300;   // a step in progress
  bool has_previous_ = false;
  double previous_t_ = 0.0;
  Eigen::Vector2d previous_com_ = Eigen::Vector2d::Zero();
  int steps_ = 0;
};

}  // namespace posture
