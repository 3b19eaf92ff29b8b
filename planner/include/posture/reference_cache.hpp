#pragma once
// Solved reference poses cached on disk (issue 4): solving a posture's reference pose takes a few
// hundred IK iterations; a cache directory keeps each solved pose in a small JSON file named after
// the posture and a 64-bit FNV-1a hash of what the solve depends on (the figure file's text, the
// posture goal file's text, and the seat for a posture on the seat). Changing any of them changes
// the key, so a stale file is never found. A file that is found is still checked when loaded: its
// DOF names must be the figure's and the pose must meet the posture's constraints (check_posture,
// 1 cm / 0.05 rad, COM over the support); otherwise it is ignored and the pose solved again.
//
//   {"format": "posture-reference-pose", "version": 1, "posture": "Squat", "key": "9f2c...",
//    "dofs": ["root_x", ...], "q": [0.01, ...]}
#include <Eigen/Core>
#include <optional>
#include <string>

#include "posture/body_map.hpp"
#include "posture/figure.hpp"
#include "posture/posture_goal.hpp"
#include "posture/seat.hpp"

namespace posture {

/// The cache file for this figure, goal and (if `on_seat`) seat under `dir`.
std::string reference_cache_path(const std::string& dir, const Figure& figure, const PostureGoal& goal,
                                 const Seat& seat, bool on_seat);

/// The cached pose if the file exists, is readable, names the figure's DOFs and meets the goal
/// (heading `yaw`); std::nullopt otherwise (never throws for a bad or stale file).
std::optional<Eigen::VectorXd> load_cached_reference(const std::string& path, const Figure& figure,
                                                     const BodyMap& body, const PostureGoal& goal, const Seat& seat,
                                                     double yaw);

/// Writes the pose (atomically; creates the directory). Throws std::runtime_error if it cannot.
void store_cached_reference(const std::string& path, const Figure& figure, const PostureGoal& goal,
                            const Eigen::VectorXd& q);

}  // namespace posture
