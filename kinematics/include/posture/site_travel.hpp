#pragma once
// How far a pose moves the figure's sites: the per-frame speed bounds (the IK's trust region,
// IkOptions::max_site_travel; the collision filter's AvoidanceOptions::max_site_speed; the end
// stage's GoalContinuationOptions::max_site_speed) all measure a step as the largest distance any
// site moves.
#include <algorithm>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "posture/figure.hpp"
#include "posture/kinematics.hpp"

namespace posture {

/// Every site's world position for `data`'s pose (forward_kinematics done), in figure.sites order.
inline void site_positions(const Figure& figure, const KinematicsData& data, std::vector<Eigen::Vector3d>& out) {
  out.resize(figure.sites.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = site_position(figure, data, static_cast<int>(i));
}

/// The largest distance a site lies, in `data`'s pose, from its position in `before` (the first
/// before.size() sites; 0 when `before` is empty).
inline double largest_site_move(const Figure& figure, const KinematicsData& data,
                                const std::vector<Eigen::Vector3d>& before) {
  double far = 0.0;
  for (std::size_t i = 0; i < before.size(); ++i)
    far = std::max(far, (site_position(figure, data, static_cast<int>(i)) - before[i]).norm());
  return far;
}

}  // namespace posture
