#pragma once
// Reading a BVH back into a trajectory of the figure's DOFs: the inverse of trajectory_bvh().
//
// The BVH must be of this figure as posture writes it (bvh_layout): the same joints with the same
// parents, OFFSETs within 1e-6 m, and each joint's CHANNELS exactly the layout's. Values are mapped
// back to the Z-up world: a one-channel-per-DOF joint gives q = ±value (degrees -> radians); an
// Euler joint's exact local rotation is solved for its DOFs (closed form for one or two axes,
// Gauss-Newton for more), each angle taken nearest the previous frame's; the root's position
// channels give its sliding DOFs. fps = 1 / Frame Time (rounded to an integer within 1e-6),
// t = frame / fps. Everything else of a frame (arc, contacts, clearance, ...) is not in a BVH and
// is left at its default. Bad input throws InputError(file, "line N", what and how to fix).
#include <string>

#include "posture/figure.hpp"
#include "posture/trajectory.hpp"

namespace posture {

/// `file` names the source in errors; the trajectory's `figure` is figure.source.
Trajectory trajectory_from_bvh(const std::string& text, const Figure& figure, const std::string& file);
Trajectory read_bvh_trajectory(const std::string& path, const Figure& figure);

}  // namespace posture
