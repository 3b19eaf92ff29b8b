#pragma once
// The way out of a trap along the effector's own link (a hand in a box, a foot in a hole).
//
// A hand pushed into a box open on the forearm's side cannot leave it by steps along one joint at
// a time: the way out draws the hand back along the forearm, a curve in joint space that one-cell
// grid steps cut through the walls. This file gives that motion for any effector site and any set
// of moving DOFs, keyed by the effector only:
//   - the effector's *link joint*: the nearest joint at or above the effector's segment that one of
//     the moving DOFs turns (for the right palm with the arm's shoulder and elbow DOFs moving and
//     the wrist frozen: the elbow; with the wrist moving too: the wrist);
//   - LinkLines: joint-space directions (over the moving DOFs) that move the effector along
//     straight lines, by damped least squares on its Jacobian: out along its link (towards the
//     link joint), in, each once with the effector alone and once with the link joint following
//     the same line, and towards a target;
//   - link_retreat: the effector follows its link out in small checked steps (the direction
//     re-evaluated at every step) until the next pose collides, leaves the bounds or the step
//     count is reached.
// Used by the escape suite's search methods (bench_planning.cpp: the retreat once a grid level
// proves it has no path, and the grid search's extra step directions); goal_escape can call it
// with its own box (box_around) and stuck pose as the base.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "posture/figure.hpp"
#include "posture/kinematics.hpp"

namespace posture {

/// The segment whose joint is the effector site's link joint: the site's segment or its nearest
/// ancestor with one of `dofs` (figure DOF indices) in its joint; -1 when none of them moves the
/// site. Throws std::out_of_range for a site index out of range.
int link_joint_segment(const Figure& figure, int site, const std::vector<int>& dofs);

/// Straight-line directions of an effector over a subspace of DOFs. States are vectors over
/// `dofs` (their order); every other DOF stays at q_base's value.
class LinkLines {
 public:
  /// `joint_segment`: the segment whose joint origin the lines run to; -1: link_joint_segment's.
  /// Throws std::invalid_argument when no DOF of `dofs` moves the site (link_joint_segment < 0),
  /// when joint_segment is not the site's segment or an ancestor of it, or when q_base does not
  /// have the figure's DOF count.
  LinkLines(const Figure& figure, const Eigen::VectorXd& q_base, std::vector<int> dofs, int site,
            std::optional<Eigen::Vector3d> target = std::nullopt, int joint_segment = -1);
  /// The direction that moves the effector along its link towards the link joint at state x
  /// (any length; zero when the effector sits on the joint).
  Eigen::VectorXd out(const Eigen::VectorXd& x);
  /// Five directions at x: out, out with the link joint following, in, in with the joint
  /// following, and towards the target (when one is set and the effector is not on it).
  std::vector<Eigen::VectorXd> all(const Eigen::VectorXd& x);
  int joint_segment() const { return joint_segment_; }
  /// The full pose of state x.
  Eigen::VectorXd full(const Eigen::VectorXd& x) const;

 private:
  void at(const Eigen::VectorXd& x);
  /// The 3 x dofs Jacobian of a point fixed on `segment` (given in the world), from kd_'s state:
  /// point_jacobian's columns of dofs_, computed for those columns only.
  Eigen::Matrix3Xd jacobian(int segment, const Eigen::Vector3d& p) const;
  const Figure* figure_;
  Eigen::VectorXd q_base_;
  std::vector<int> dofs_;
  /// The site's chain from the highest segment a DOF of dofs_ turns down to the site's segment,
  /// root first: the only frames at() places again (the rest stay at q_base's, as
  /// forward_kinematics left them).
  std::vector<int> chain_;
  std::vector<int> dof_segment_;  // per entry of dofs_: the segment its joint belongs to
  Eigen::VectorXd q_;             // the full pose of the last at()
  KinematicsData kd_;
  Site site_;
  int joint_segment_ = -1;
  std::optional<Eigen::Vector3d> target_;
  Eigen::Vector3d effector_, joint_;
  Eigen::Matrix3Xd je_;  // effector Jacobian over dofs
};

struct LinkRetreatOptions {
  double step = 0.01;   // rad, max-norm: each step is a motion checked at both ends only
  int max_steps = 150;
};

/// The retreat's states after x (empty when its first step is blocked): x + step·dir/|dir|∞ with
/// dir = lines.out(x), re-evaluated at each step, while `more` (if set) allows another check, the
/// next state lies within [lower, upper] and `valid` accepts it.
std::vector<Eigen::VectorXd> link_retreat(LinkLines& lines, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                          Eigen::VectorXd x, const std::function<bool(const Eigen::VectorXd&)>& valid,
                                          const std::function<bool()>& more = {}, const LinkRetreatOptions& options = {});

}  // namespace posture
