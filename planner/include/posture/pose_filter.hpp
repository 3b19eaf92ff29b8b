#pragma once
// The per-frame hook where collision avoidance (issue 5) plugs into the motion system.
//
// Every frame the timeline (timeline.hpp) lets the active motions set their constraints, solves
// them together (solve_ik) into a *proposed* pose, then hands it to a PoseFilter together with the
// active constraints. The filter returns the pose it accepts. If it changed the pose (e.g. pushed
// it out of an obstacle), the timeline re-solves the behaviours starting from the filter's pose
// and asks the filter again, up to TimelineOptions::filter_rounds times (paper Fig. 5: avoidance
// and behaviours alternate until the pose is collision-free and the constraints hold).
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "posture/figure.hpp"
#include "posture/ik.hpp"

namespace posture {

/// What the filter sees of one frame.
struct ProposedFrame {
  int frame = 0;                                  // frame index in the trajectory
  double t = 0.0;                                 // s
  int round = 0;                                  // 0 on the first call of this frame
  const Figure* figure = nullptr;
  const Eigen::VectorXd* proposed = nullptr;      // the pose the behaviours produced
  const Eigen::VectorXd* previous = nullptr;      // the pose accepted on the previous frame
  const std::vector<IkConstraint>* constraints = nullptr;  // active behaviour constraints
  const std::vector<bool>* free_dofs = nullptr;   // DOFs the active motions move (size dof_count)
  /// The same constraints (same size and order) with each motion goal's target where its motion
  /// ends (Motion::end_goals: a reach in progress aims at its final point, not at this frame's
  /// interpolated one); behaviours and goals whose end is not known as in `constraints`. May point
  /// to `constraints` itself when no target differs; null: not known (use `constraints`).
  const std::vector<IkConstraint>* final_constraints = nullptr;
};

/// The filter's answer.
struct FrameVerdict {
  Eigen::VectorXd q;            // the accepted pose (within joint limits)
  bool changed = false;         // true: q differs from the proposal; behaviours are re-solved from it
  double clearance = std::numeric_limits<double>::quiet_NaN();  // min signed distance, m
  double potential = 0.0;
  int iterations = 0;
  std::string escape;           // "", "random_walk", "search"
  std::string closest_pair;
  /// The answer would have moved some body site faster than the filter's speed limit allows
  /// (AvoidanceOptions::max_site_speed): q is taken only as far as the limit lets it from the pose
  /// before, the rest is left to the following frames.
  bool held_back = false;
};

class PoseFilter {
 public:
  virtual ~PoseFilter() = default;
  /// Called once before the first frame of a run (e.g. to reset escape state).
  virtual void begin(const Figure& /*figure*/, const Eigen::VectorXd& /*q_start*/) {}
  virtual FrameVerdict accept(const ProposedFrame& frame) = 0;
};

/// Accepts every proposal unchanged (no collision avoidance): the default of this issue.
class PassThroughFilter final : public PoseFilter {
 public:
  FrameVerdict accept(const ProposedFrame& frame) override;
};

}  // namespace posture
