// Straight-line directions of an effector along its link, and the retreat along it.
#include "posture/link_retreat.hpp"

#include "posture/kinematics_update.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace posture {
namespace {

/// Damped least squares: the joint motion J^T (J J^T + λ² I)^-1 v, λ = 0.05.
Eigen::VectorXd damped_solve(const Eigen::MatrixXd& j, const Eigen::VectorXd& v) {
  const Eigen::MatrixXd a = j * j.transpose() + 0.05 * 0.05 * Eigen::MatrixXd::Identity(j.rows(), j.rows());
  return j.transpose() * a.ldlt().solve(v);
}

/// Weight of the link joint's rows when it follows the effector's line.
constexpr double kJointWeight = 0.7;

}  // namespace

int link_joint_segment(const Figure& figure, int site, const std::vector<int>& dofs) {
  if (site < 0 || site >= int(figure.sites.size()))
    throw std::out_of_range("link_joint_segment: no site " + std::to_string(site));
  for (int s = figure.sites[std::size_t(site)].segment; s >= 0; s = figure.segments[std::size_t(s)].parent)
    for (int d : dofs)
      if (figure.dof_segment(d) == s) return s;
  return -1;
}

LinkLines::LinkLines(const Figure& figure, const Eigen::VectorXd& q_base, std::vector<int> dofs, int site,
                     std::optional<Eigen::Vector3d> target, int joint_segment)
    : figure_(&figure), q_base_(q_base), dofs_(std::move(dofs)), kd_(figure), target_(target) {
  if (q_base_.size() != figure.dof_count())
    throw std::invalid_argument("LinkLines: the base pose has " + std::to_string(q_base_.size()) + " DOFs, the figure " +
                                std::to_string(figure.dof_count()));
  const int automatic = link_joint_segment(figure, site, dofs_);
  site_ = figure.sites[std::size_t(site)];
  if (automatic < 0) throw std::invalid_argument("LinkLines: none of the moving DOFs moves site '" + site_.name + "'");
  if (joint_segment >= 0 && !(joint_segment < figure.segment_count() && figure.is_ancestor(joint_segment, site_.segment)))
    throw std::invalid_argument("LinkLines: segment " + std::to_string(joint_segment) + " does not carry site '" + site_.name + "'");
  joint_segment_ = joint_segment >= 0 ? joint_segment : automatic;
  // The site's ancestors that a moving DOF's segment is (or is above): the site's chain below its
  // highest moving joint. Segments off this chain never move the site, the link joint or the
  // Jacobian's anchors, so at() places only these.
  for (int d : dofs_) dof_segment_.push_back(figure.dof_segment(d));
  for (int s = site_.segment; s >= 0; s = figure.segments[std::size_t(s)].parent) {
    chain_.push_back(s);
    bool above = false;  // another moving DOF's segment higher up still
    for (int m : dof_segment_) above = above || (m != s && figure.is_ancestor(m, s));
    if (!above) break;
  }
  std::reverse(chain_.begin(), chain_.end());
  q_ = q_base_;
  forward_kinematics(figure, kd_, q_);
}

Eigen::VectorXd LinkLines::full(const Eigen::VectorXd& x) const {
  Eigen::VectorXd q = q_base_;
  for (std::size_t i = 0; i < dofs_.size(); ++i) q[dofs_[i]] = x[Eigen::Index(i)];
  return q;
}

Eigen::Matrix3Xd LinkLines::jacobian(int segment, const Eigen::Vector3d& p) const {
  // As point_jacobian fills the columns of the DOFs that move `segment` (the rest zero).
  Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, Eigen::Index(dofs_.size()));
  for (std::size_t i = 0; i < dofs_.size(); ++i) {
    const int s = dof_segment_[i];
    if (s != segment && !figure_->is_ancestor(s, segment)) continue;
    const int d = dofs_[i];
    const Dof& dof = figure_->segments[std::size_t(s)].joint.dofs[std::size_t(d - figure_->segments[std::size_t(s)].first_dof)];
    out.col(Eigen::Index(i)) = dof.type == Dof::Type::Prismatic ? kd_.axis[std::size_t(d)]
                                                                 : Eigen::Vector3d(kd_.axis[std::size_t(d)].cross(p - kd_.anchor[std::size_t(d)]));
  }
  return out;
}

void LinkLines::at(const Eigen::VectorXd& x) {
  // The chain's frames as forward_kinematics places them (detail::place_segment, root first), the
  // rest of the figure left at q_base's: the same bits for every frame the lines read.
  for (std::size_t i = 0; i < dofs_.size(); ++i) q_[dofs_[i]] = x[Eigen::Index(i)];
  for (int s : chain_) detail::place_segment(*figure_, kd_, q_, std::size_t(s));
  effector_ = world_point(kd_, site_.segment, site_.position);
  joint_ = world_point(kd_, joint_segment_, Eigen::Vector3d::Zero());
  je_ = jacobian(site_.segment, kd_.world[std::size_t(site_.segment)] * site_.position);
}

Eigen::VectorXd LinkLines::out(const Eigen::VectorXd& x) {
  at(x);
  return damped_solve(je_, (joint_ - effector_).normalized());
}

std::vector<Eigen::VectorXd> LinkLines::all(const Eigen::VectorXd& x) {
  at(x);
  const Eigen::Matrix3Xd jj = jacobian(joint_segment_, kd_.world[std::size_t(joint_segment_)] * Eigen::Vector3d::Zero());
  const Eigen::Index k = je_.cols();
  Eigen::MatrixXd both(6, k);
  both << je_, kJointWeight * jj;
  std::vector<Eigen::VectorXd> dirs;
  const Eigen::Vector3d axis = (joint_ - effector_).normalized();
  for (double sign : {1.0, -1.0}) {
    dirs.push_back(damped_solve(je_, sign * axis));
    Eigen::VectorXd v(6);
    v << sign * axis, kJointWeight * sign * axis;
    dirs.push_back(damped_solve(both, v));
  }
  if (target_ && (*target_ - effector_).norm() > 1e-6) dirs.push_back(damped_solve(je_, (*target_ - effector_).normalized()));
  return dirs;
}

std::vector<Eigen::VectorXd> link_retreat(LinkLines& lines, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                          Eigen::VectorXd x, const std::function<bool(const Eigen::VectorXd&)>& valid,
                                          const std::function<bool()>& more, const LinkRetreatOptions& options) {
  std::vector<Eigen::VectorXd> states;
  for (int k = 0; k < options.max_steps && (!more || more()); ++k) {
    const Eigen::VectorXd dir = lines.out(x);
    const double len = dir.lpNorm<Eigen::Infinity>();
    if (!(len > 1e-9)) break;
    const Eigen::VectorXd y = x + dir * (options.step / len);
    if ((y.array() < lower.array()).any() || (y.array() > upper.array()).any() || !valid(y)) break;
    states.push_back(y);
    x = y;
  }
  return states;
}

}  // namespace posture
