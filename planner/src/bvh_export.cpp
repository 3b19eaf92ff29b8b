// BVH export: the figure's hierarchy in rest-aligned joint frames, Y up. See trajectory_io.hpp
// for the mapping; the derivation is in docs/exports.md.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "posture/error.hpp"
#include "posture/trajectory_io.hpp"

namespace posture {

namespace {

const char* axis_letter(int k) { return k == 0 ? "X" : (k == 1 ? "Y" : "Z"); }

// Rest orientation (q = 0) of every segment frame in the world: the product of the origins.
std::vector<Eigen::Matrix3d> rest_rotations(const Figure& figure) {
  std::vector<Eigen::Matrix3d> rest(figure.segments.size());
  for (std::size_t j = 0; j < figure.segments.size(); ++j) {
    const Segment& s = figure.segments[j];
    const Eigen::Matrix3d parent = s.parent < 0 ? Eigen::Matrix3d::Identity() : rest[s.parent];
    rest[j] = parent * s.origin.rotation();
  }
  return rest;
}

// The joint motion of segment j (joint frame -> segment frame) at q.
Pose joint_motion(const Segment& s, const Eigen::VectorXd& q) {
  Pose m = Pose::Identity();
  for (int i = 0; i < s.dof_count(); ++i) {
    const Dof& d = s.joint.dofs[i];
    const double v = q[s.first_dof + i];
    if (d.type == Dof::Type::Prismatic)
      m.translate(d.axis * v);
    else
      m.rotate(Eigen::AngleAxisd(v, d.axis.normalized()));
  }
  return m;
}

// R = Rz(a) * Rx(b) * Ry(c); returns (a, b, c), b in [-pi/2, pi/2].
Eigen::Vector3d euler_zxy(const Eigen::Matrix3d& R) {
  const double sb = std::clamp(R(2, 1), -1.0, 1.0);
  const double b = std::asin(sb);
  if (std::abs(sb) < 1.0 - 1e-12) {
    return {std::atan2(-R(0, 1), R(1, 1)), b, std::atan2(-R(2, 0), R(2, 2))};
  }
  return {std::atan2(R(1, 0), R(0, 0)), b, 0.0};  // gimbal lock: put it all in a
}

double unwrap(double value, double previous) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  return value + two_pi * std::round((previous - value) / two_pi);
}

// Far end of a segment, in its frame: the farthest end point of its shapes (axis ends of cylinders
// and capsules, vertices of polyhedra) from the segment origin.
Eigen::Vector3d segment_tip(const Segment& s) {
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  auto consider = [&](const Eigen::Vector3d& p) {
    if (p.norm() > best.norm()) best = p;
  };
  for (const Shape& shape : s.shapes) {
    const double half = std::visit(
        [](const auto& g) -> double {
          using T = std::decay_t<decltype(g)>;
          if constexpr (std::is_same_v<T, Cylinder> || std::is_same_v<T, EllipticalCylinder> ||
                        std::is_same_v<T, Capsule>)
            return g.length / 2.0;
          else
            return 0.0;
        },
        shape.geometry);
    consider(shape.pose * Eigen::Vector3d(0, 0, half));
    consider(shape.pose * Eigen::Vector3d(0, 0, -half));
    // Polyhedra (the hand's and fingers' meshes): their farthest vertex.
    const TriangleMesh* mesh = nullptr;
    if (const auto* c = std::get_if<ConvexPolyhedron>(&shape.geometry)) mesh = c->hull.get();
    if (const auto* m = std::get_if<Mesh>(&shape.geometry)) mesh = m->mesh.get();
    if (mesh)
      for (const Eigen::Vector3d& v : mesh->vertices) consider(shape.pose * v);
  }
  return best;
}

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

}  // namespace

Eigen::Matrix3d zup_to_yup() {
  Eigen::Matrix3d M;
  M << 0, 1, 0,  //
      0, 0, 1,   //
      1, 0, 0;
  return M;
}

std::vector<BvhJoint> bvh_layout(const Figure& figure) {
  const Eigen::Matrix3d M = zup_to_yup();
  const auto rest = rest_rotations(figure);
  std::vector<BvhJoint> joints(figure.segments.size());
  std::vector<bool> has_child(figure.segments.size(), false);
  for (const auto& s : figure.segments)
    if (s.parent >= 0) has_child[s.parent] = true;

  for (std::size_t j = 0; j < figure.segments.size(); ++j) {
    const Segment& s = figure.segments[j];
    BvhJoint& b = joints[j];
    b.segment = static_cast<int>(j);
    b.name = s.name;
    b.parent = s.parent;
    // B: the joint frame's axes seen in the parent's BVH joint frame (for the root: the BVH world).
    const Eigen::Matrix3d parent_to_bvh = s.parent < 0 ? M : Eigen::Matrix3d(joints[s.parent].frame.transpose());
    const Eigen::Matrix3d B = parent_to_bvh * s.origin.rotation();
    if (s.parent < 0) {
      b.offset.setZero();
      for (const char* c : {"Xposition", "Yposition", "Zposition"}) {
        b.channels.push_back(c);
        b.dof.push_back(-1);
        b.sign.push_back(1.0);
      }
    } else {
      b.offset = parent_to_bvh * s.origin.translation();
    }
    for (int i = 0; i < s.dof_count(); ++i)
      if (s.joint.dofs[i].type == Dof::Type::Prismatic && s.parent >= 0)
        throw InputError(figure.source, "segments[" + std::to_string(j) + "].joint.dofs[" + std::to_string(i) + "]",
                         "prismatic DOF '" + s.joint.dofs[i].name +
                             "' on a non-root joint has no BVH channel; export a figure whose only sliding DOFs are the root's");
    // Rotation DOFs: one channel each if every axis, seen in the parent's BVH frame, is a distinct
    // BVH axis. Then the joint's BVH frame is B^T (L = prod R(B a_i, q_i)).
    std::vector<int> rot;
    for (int i = 0; i < s.dof_count(); ++i)
      if (s.joint.dofs[i].type == Dof::Type::Revolute) rot.push_back(i);
    bool aligned = true;
    std::vector<int> used;
    std::vector<std::pair<int, double>> mapped;
    for (int i : rot) {
      const Eigen::Vector3d a = B * s.joint.dofs[i].axis.normalized();
      int k = 0;
      a.cwiseAbs().maxCoeff(&k);
      if (std::abs(std::abs(a[k]) - 1.0) > 1e-9 || std::find(used.begin(), used.end(), k) != used.end()) {
        aligned = false;
        break;
      }
      used.push_back(k);
      mapped.emplace_back(k, a[k] > 0 ? 1.0 : -1.0);
    }
    if (aligned) {
      b.frame = B.transpose();
      for (std::size_t r = 0; r < rot.size(); ++r) {
        b.channels.push_back(std::string(axis_letter(mapped[r].first)) + "rotation");
        b.dof.push_back(s.first_dof + rot[r]);
        b.sign.push_back(mapped[r].second);
      }
      // Blender's importer reads exactly three rotation channels per joint: the axes the joint
      // cannot turn about follow as channels that are always 0.
      for (int k = 0; k < 3; ++k)
        if (std::find(used.begin(), used.end(), k) == used.end()) {
          b.channels.push_back(std::string(axis_letter(k)) + "rotation");
          b.dof.push_back(-1);
          b.sign.push_back(0.0);
        }
    } else {
      // Euler joint. Its BVH frame is the rest-aligned frame rounded to the nearest axis
      // permutation of the segment frame, so that children whose axes are the segment's axes
      // (the thumb's further joints) get one channel per DOF again.
      b.euler = true;
      const Eigen::Matrix3d exact = (M * rest[j]).transpose();  // rest-aligned: segment <- BVH
      Eigen::Matrix3d rounded = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) {
        int k = 0;
        exact.row(r).cwiseAbs().maxCoeff(&k);
        rounded(r, k) = exact(r, k) > 0 ? 1.0 : -1.0;
      }
      const bool permutation = (rounded.transpose() * rounded - Eigen::Matrix3d::Identity()).norm() < 1e-12 &&
                               rounded.determinant() > 0;
      b.frame = permutation ? rounded : exact;
      for (const char* c : {"Zrotation", "Xrotation", "Yrotation"}) {
        b.channels.push_back(c);
        b.dof.push_back(-1);
        b.sign.push_back(1.0);
      }
    }
    if (!has_child[j]) {
      b.end_site = true;
      b.end_offset = b.frame.transpose() * segment_tip(s);
    }
  }
  return joints;
}

Eigen::Matrix3d bvh_local_rotation(const Figure& figure, const std::vector<BvhJoint>& layout, int j,
                                   const Eigen::VectorXd& q) {
  const Segment& s = figure.segments[j];
  const Eigen::Matrix3d parent_to_bvh =
      s.parent < 0 ? zup_to_yup() : Eigen::Matrix3d(layout[s.parent].frame.transpose());
  return parent_to_bvh * s.origin.rotation() * joint_motion(s, q).rotation() * layout[j].frame;
}

Eigen::Vector3d bvh_euler_zxy(const Eigen::Matrix3d& R) { return euler_zxy(R); }

std::string trajectory_bvh(const Trajectory& tr, const Figure& figure) {
  if (!(tr.fps > 0.0)) throw InputError(tr.figure, "fps", "must be positive to write a BVH frame time");
  const Eigen::Matrix3d M = zup_to_yup();
  const auto joints = bvh_layout(figure);

  // HIERARCHY: depth-first, children in segment order.
  std::vector<std::vector<int>> children(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].parent >= 0) children[joints[j].parent].push_back(static_cast<int>(j));
  std::vector<int> order;  // joints in the order their channels appear in a MOTION row
  std::string out = "HIERARCHY\n";
  auto emit = [&](auto&& self, int j, int depth) -> void {
    const std::string ind(2 * depth, ' ');
    const BvhJoint& b = joints[j];
    out += ind + (b.parent < 0 ? "ROOT " : "JOINT ") + b.name + "\n" + ind + "{\n";
    out += ind + "  OFFSET " + fmt(b.offset.x()) + " " + fmt(b.offset.y()) + " " + fmt(b.offset.z()) + "\n";
    out += ind + "  CHANNELS " + std::to_string(b.channels.size());
    for (const auto& c : b.channels) out += " " + c;
    out += "\n";
    order.push_back(j);
    for (int c : children[j]) self(self, c, depth + 1);
    if (b.end_site) {
      out += ind + "  End Site\n" + ind + "  {\n";
      out += ind + "    OFFSET " + fmt(b.end_offset.x()) + " " + fmt(b.end_offset.y()) + " " + fmt(b.end_offset.z()) +
             "\n";
      out += ind + "  }\n";
    }
    out += ind + "}\n";
  };
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].parent < 0) emit(emit, static_cast<int>(j), 0);

  out += "MOTION\nFrames: " + std::to_string(tr.frames.size()) + "\nFrame Time: " + fmt(1.0 / tr.fps) + "\n";
  const double deg = 180.0 / std::numbers::pi;
  std::vector<Eigen::Vector3d> previous_euler(joints.size(), Eigen::Vector3d::Zero());
  for (const auto& f : tr.frames) {
    std::string row;
    for (int j : order) {
      const BvhJoint& b = joints[j];
      const Segment& s = figure.segments[j];
      if (b.parent < 0) {
        const Pose world = s.origin * joint_motion(s, f.q);
        const Eigen::Vector3d p = M * world.translation();
        row += fmt(p.x()) + " " + fmt(p.y()) + " " + fmt(p.z()) + " ";
      }
      if (b.euler) {
        Eigen::Vector3d e = euler_zxy(bvh_local_rotation(figure, joints, j, f.q));
        for (int k = 0; k < 3; ++k) e[k] = unwrap(e[k], previous_euler[j][k]);
        previous_euler[j] = e;
        row += fmt(e[0] * deg) + " " + fmt(e[1] * deg) + " " + fmt(e[2] * deg) + " ";
      } else {
        for (std::size_t c = 0; c < b.channels.size(); ++c) {
          if (b.dof[c] >= 0) row += fmt(b.sign[c] * f.q[b.dof[c]] * deg) + " ";
          else if (b.channels[c].ends_with("rotation")) row += "0 ";  // an axis the joint cannot turn about
        }
      }
    }
    if (!row.empty()) row.pop_back();
    out += row + "\n";
  }
  return out;
}

}  // namespace posture
