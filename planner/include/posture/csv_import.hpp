#pragma once
// Reading a CSV trajectory (as trajectory_csv writes it) back: header "t,arc,<dof names...>" with
// the figure's DOF names in its q order, then one row per frame (t in s, non-decreasing; arc; one
// number per DOF, radians, root x, y, z in m). Fields may be quoted ("..." with "" for a quote).
// fps is (frames - 1) / (t_last - t_first), rounded to an integer within 1e-6 (30 for one frame).
// Bad input throws InputError(file, "line N" or "line N, column C", what and how to fix).
#include <string>

#include "posture/figure.hpp"
#include "posture/trajectory.hpp"

namespace posture {

Trajectory trajectory_from_csv(const std::string& text, const Figure& figure, const std::string& file);
Trajectory read_csv_trajectory(const std::string& path, const Figure& figure);

}  // namespace posture
