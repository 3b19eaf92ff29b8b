#pragma once
// Forward kinematics again after a few joints moved: only the segments whose own joint values
// changed (bit for bit) since the last call, and their descendants, are placed again; the others
// keep their frames. The result is the one forward_kinematics gives, to the last bit (both place
// a segment with detail::place_segment). For a checker that moves 4 DOFs of a 53-segment figure.
#include <cmath>
#include <cstring>
#include <vector>

#include "posture/kinematics.hpp"

namespace posture {

namespace detail {

// R <- R * Rot(axis, angle), with a fast path for axes along ±X, ±Y, ±Z (most of a human's).
inline void rotate_in_place(Eigen::Matrix3d& R, const Eigen::Vector3d& a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  auto mix = [&R](int i, int j, double cc, double ss) {  // col_i' = c col_i + s col_j; col_j' = -s col_i + c col_j
    const Eigen::Vector3d ci = R.col(i), cj = R.col(j);
    R.col(i) = cc * ci + ss * cj;
    R.col(j) = cc * cj - ss * ci;
  };
  if (std::abs(a.x()) == 1.0) return mix(1, 2, c, a.x() * s);
  if (std::abs(a.y()) == 1.0) return mix(2, 0, c, a.y() * s);
  if (std::abs(a.z()) == 1.0) return mix(0, 1, c, a.z() * s);
  const double t = 1.0 - c;
  Eigen::Matrix3d M;
  M << t * a.x() * a.x() + c, t * a.x() * a.y() - s * a.z(), t * a.x() * a.z() + s * a.y(),
      t * a.x() * a.y() + s * a.z(), t * a.y() * a.y() + c, t * a.y() * a.z() - s * a.x(),
      t * a.x() * a.z() - s * a.y(), t * a.y() * a.z() + s * a.x(), t * a.z() * a.z() + c;
  R = R * M;
}

/// Segment i's frame, its DOFs' world axes and anchors and its centre of mass, from its parent's
/// frame (already placed) and q.
inline void place_segment(const Figure& figure, KinematicsData& data, const Eigen::VectorXd& q, std::size_t i) {
  const Segment& s = figure.segments[i];
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  if (s.parent < 0) {
    R = s.origin.linear();
    p = s.origin.translation();
  } else {
    const Pose& P = data.world[std::size_t(s.parent)];
    R = P.linear() * s.origin.linear();
    p = P.translation() + P.linear() * s.origin.translation();
  }
  int d = s.first_dof;
  for (const Dof& dof : s.joint.dofs) {
    const Eigen::Vector3d a = R * dof.axis;
    data.axis[std::size_t(d)] = a;
    data.anchor[std::size_t(d)] = p;
    if (dof.type == Dof::Type::Prismatic)
      p += a * q[d];
    else
      rotate_in_place(R, dof.axis, q[d]);
    ++d;
  }
  Pose& W = data.world[i];
  W.linear() = R;
  W.translation() = p;
  data.com_world[i] = p + R * s.com;
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace detail

/// forward_kinematics(figure, data, q) where `data` holds the state forward_kinematics (or this
/// function) left for data.q, of the same figure unchanged since: segments whose joint values
/// and ancestors' are bit for bit those of data.q keep their frames, the others are placed again,
/// and the centre of mass is summed again over every segment. `dirty` is a scratch buffer.
inline void update_kinematics(const Figure& figure, KinematicsData& data, const Eigen::VectorXd& q,
                              std::vector<char>& dirty) {
  if (q.size() != figure.dof_count() || data.q.size() != q.size() || data.world.size() != figure.segments.size())
    return forward_kinematics(figure, data, q);  // its checks and messages
  dirty.assign(figure.segments.size(), 0);
  for (std::size_t i = 0; i < figure.segments.size(); ++i) {
    const Segment& s = figure.segments[i];
    bool moved = s.parent >= 0 && dirty[std::size_t(s.parent)];
    for (int k = 0; k < s.dof_count() && !moved; ++k) moved = !detail::same_bits(q[s.first_dof + k], data.q[s.first_dof + k]);
    if (!moved) continue;
    dirty[i] = 1;
    detail::place_segment(figure, data, q, i);
  }
  data.q = q;
  double mass = 0.0;
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < figure.segments.size(); ++i) {  // as forward_kinematics sums it
    mass += figure.segments[i].mass;
    mc += figure.segments[i].mass * data.com_world[i];
  }
  data.com = mc / mass;
}

}  // namespace posture
