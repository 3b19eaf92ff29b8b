#pragma once
// Writing and reading motions (posture::Trajectory) in the formats people open:
//
//   .json  "posture-trajectory" version 1: lossless (every field of every frame, plus `extra`);
//          schema in docs/exports.md.
//   .bvh   motion capture (Biovision hierarchy): the figure's segments as joints, offsets in
//          metres, one rotation channel per DOF (degrees; padded to three with always-zero
//          channels), the root's position and rotation,
//          frame count and frame time; Y up (converted from the project's Z up, see below).
//   .csv   one row per frame: t, arc, then one column per DOF (radians; the root's x, y, z in m).
// All three are read back (BVH and CSV with the figure: bvh_import.hpp, csv_import.hpp).
//
// Axis mapping Z-up -> Y-up (BVH): bvh = (y, z, x) of the project's world (X forward, Y left,
// Z up), i.e. BVH +Z is the figure's forward, +Y up, +X its left. This is a proper rotation.
//
// BVH joint frames: BVH has no fixed rotations, so a joint's BVH frame at zero channels is the
// BVH world's. Each joint j has a constant `frame` F_j (BVH joint axes -> segment j axes): its BVH
// world rotation is W_j(q) = M R_j(q) F_j (M = zup_to_yup(), R_j the segment's world rotation). With
// B_j = F_parent^T R_origin_j (the joint frame's axes seen in the parent's BVH frame; M R_origin for
// the root), a joint whose rotation axes B_j a_i are distinct BVH axes gets one channel per DOF, in
// the joint's DOF order, value ±q in degrees, and F_j = B_j^T; the axes it cannot turn about follow
// as channels that are always 0, so that every joint has three rotation channels (Blender's BVH
// importer reads nothing else correctly). Any other joint (an oblique axis:
// the shipped thumbs' first joints, turned 35 degrees in the hand) gets three channels
// "Zrotation Xrotation Yrotation" carrying the ZXY Euler angles of its exact local rotation, and
// an F_j that puts its children's axes back on BVH axes. docs/exports.md explains why the oblique
// joint cannot have one channel per DOF.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "posture/figure.hpp"
#include "posture/trajectory.hpp"

namespace posture {

/// Output format chosen from a file name's extension (case-insensitive).
enum class TrajectoryFormat { Json, Bvh, Csv };
/// Throws InputError(path, "", ...) for an extension other than .json, .bvh, .csv.
TrajectoryFormat trajectory_format_from_path(const std::string& path);

/// Writes the trajectory to `path` in the format of its extension, atomically (whole or not at
/// all). The figure gives the hierarchy (BVH) and must have trajectory.dof_names as its DOFs
/// (checked for BVH and CSV; InputError otherwise). JSON does not use the figure.
void write_trajectory(const Trajectory& trajectory, const Figure& figure, const std::string& path);

/// The "posture-trajectory" JSON document, and its inverse. trajectory_from_json validates every
/// field and throws InputError(file, field, fix) on bad input (wrong format name or version,
/// missing or mistyped fields, a frame whose q has the wrong length, NaN, times going back).
nlohmann::json trajectory_to_json(const Trajectory& trajectory);
Trajectory trajectory_from_json(const nlohmann::json& j, const std::string& file);
/// Reads a .json trajectory file (InputError on any bad input, naming the file and the field).
Trajectory read_trajectory(const std::string& path);
/// Reads a trajectory in the format of its extension: .json (the figure is not used), .bvh
/// (read_bvh_trajectory) or .csv (read_csv_trajectory); both of those need the figure.
Trajectory read_trajectory(const std::string& path, const Figure& figure);

/// CSV text: header "t,arc,<dof names...>", one row per frame, numbers with 17 significant digits.
std::string trajectory_csv(const Trajectory& trajectory, const Figure& figure);

/// How the figure maps to BVH joints and channels.
struct BvhJoint {
  int segment = -1;                    // figure segment index
  std::string name;                    // joint name (the segment's name)
  int parent = -1;                     // index into the BvhJoint list, -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();   // BVH frame of the parent, Y up, m
  std::vector<std::string> channels;   // e.g. "Xposition", "Zrotation"
  /// Per channel: the DOF whose value it carries and its sign (value = sign * q[dof], in degrees
  /// for rotations); dof = -1 for the root's position channels, Euler-decomposed channels (see
  /// `euler`) and the always-zero channels of axes the joint cannot turn about (sign 0).
  std::vector<int> dof;
  std::vector<double> sign;
  bool euler = false;                  // channels are ZXY Euler angles of the local rotation
  /// F_j: maps this joint's BVH axes to the segment's axes (see above).
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  bool end_site = false;               // a leaf: has an "End Site" block
  Eigen::Vector3d end_offset = Eigen::Vector3d::Zero();
};
/// Throws InputError for a figure BVH cannot hold (a sliding DOF on a non-root joint).
std::vector<BvhJoint> bvh_layout(const Figure& figure);
/// The BVH local rotation of joint j (its channels' rotation) at q: F_parent^T R_origin R_joint(q) F_j.
Eigen::Matrix3d bvh_local_rotation(const Figure& figure, const std::vector<BvhJoint>& layout, int j,
                                   const Eigen::VectorXd& q);
/// (a, b, c) with R = Rz(a) Rx(b) Ry(c), b in [-pi/2, pi/2]: the Euler channels' angles, radians.
Eigen::Vector3d bvh_euler_zxy(const Eigen::Matrix3d& R);

/// BVH text for the trajectory (hierarchy + motion). Frame time is 1 / trajectory.fps.
std::string trajectory_bvh(const Trajectory& trajectory, const Figure& figure);

/// The rotation taking the project's Z-up world to BVH's Y-up world (bvh = kZupToYup * world).
Eigen::Matrix3d zup_to_yup();

}  // namespace posture
