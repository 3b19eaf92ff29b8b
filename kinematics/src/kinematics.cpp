// Forward kinematics, centre of mass and Jacobians.
#include "posture/kinematics.hpp"
#include "posture/kinematics_update.hpp"

#include <cmath>
#include <stdexcept>

namespace posture {

void KinematicsData::resize(const Figure& figure) {
  const auto m = static_cast<std::size_t>(figure.segment_count());
  const auto n = static_cast<std::size_t>(figure.dof_count());
  q = figure.neutral();
  world.assign(m, Pose::Identity());
  com_world.assign(m, Eigen::Vector3d::Zero());
  axis.assign(n, Eigen::Vector3d::UnitZ());
  anchor.assign(n, Eigen::Vector3d::Zero());
  com.setZero();
}

void forward_kinematics(const Figure& figure, KinematicsData& data, const Eigen::VectorXd& q) {
  if (q.size() != figure.dof_count())
    throw std::invalid_argument("forward_kinematics: q has " + std::to_string(q.size()) + " entries, figure '" +
                                figure.name + "' has " + std::to_string(figure.dof_count()) + " DOFs");
  if (data.world.size() != figure.segments.size() || static_cast<int>(data.axis.size()) != figure.dof_count())
    data.resize(figure);
  data.q = q;
  double mass = 0.0;
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < figure.segments.size(); ++i) {
    detail::place_segment(figure, data, q, i);
    mass += figure.segments[i].mass;
    mc += figure.segments[i].mass * data.com_world[i];
  }
  data.com = mc / mass;
}

Eigen::Vector3d center_of_mass(const Figure& figure, const KinematicsData& data) {
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < figure.segments.size(); ++i) {
    mc += figure.segments[i].mass * data.com_world[i];
    mass += figure.segments[i].mass;
  }
  return mc / mass;
}

Eigen::Vector3d world_point(const KinematicsData& data, int segment, const Eigen::Vector3d& local) {
  return data.world[segment] * local;
}

Eigen::Vector3d site_position(const Figure& figure, const KinematicsData& data, int site) {
  const Site& s = figure.sites.at(site);
  return data.world[s.segment] * s.position;
}

void point_jacobian(const Figure& figure, const KinematicsData& data, int segment, const Eigen::Vector3d& local,
                    Eigen::Ref<Eigen::Matrix3Xd> J) {
  J.setZero();
  const Eigen::Vector3d p = data.world[segment] * local;
  for (int s = segment; s >= 0; s = figure.segments[s].parent) {
    const Segment& seg = figure.segments[s];
    for (int k = 0; k < seg.dof_count(); ++k) {
      const int d = seg.first_dof + k;
      if (seg.joint.dofs[k].type == Dof::Type::Prismatic)
        J.col(d) = data.axis[d];
      else
        J.col(d) = data.axis[d].cross(p - data.anchor[d]);
    }
  }
}

Eigen::Matrix3Xd point_jacobian(const Figure& figure, const KinematicsData& data, int segment,
                                const Eigen::Vector3d& local) {
  Eigen::Matrix3Xd J(3, figure.dof_count());
  point_jacobian(figure, data, segment, local, J);
  return J;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> frame_jacobian(const Figure& figure, const KinematicsData& data, int segment) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, figure.dof_count());
  const Eigen::Vector3d p = data.world[segment].translation();
  for (int s = segment; s >= 0; s = figure.segments[s].parent) {
    const Segment& seg = figure.segments[s];
    for (int k = 0; k < seg.dof_count(); ++k) {
      const int d = seg.first_dof + k;
      if (seg.joint.dofs[k].type == Dof::Type::Prismatic) {
        J.block<3, 1>(0, d) = data.axis[d];
      } else {
        J.block<3, 1>(0, d) = data.axis[d].cross(p - data.anchor[d]);
        J.block<3, 1>(3, d) = data.axis[d];
      }
    }
  }
  return J;
}

void com_jacobian(const Figure& figure, const KinematicsData& data, Eigen::Ref<Eigen::Matrix3Xd> J) {
  const int m = figure.segment_count();
  // Subtree mass and mass-weighted COM sum, children folded into parents (children come later).
  thread_local std::vector<double> msum;
  thread_local std::vector<Eigen::Vector3d> mc;
  msum.assign(m, 0.0);
  mc.assign(m, Eigen::Vector3d::Zero());
  for (int i = m - 1; i >= 0; --i) {
    msum[i] += figure.segments[i].mass;
    mc[i] += figure.segments[i].mass * data.com_world[i];
    if (int p = figure.segments[i].parent; p >= 0) {
      msum[p] += msum[i];
      mc[p] += mc[i];
    }
  }
  const double total = msum[0];
  for (int i = 0; i < m; ++i) {
    const Segment& seg = figure.segments[i];
    for (int k = 0; k < seg.dof_count(); ++k) {
      const int d = seg.first_dof + k;
      if (seg.joint.dofs[k].type == Dof::Type::Prismatic)
        J.col(d) = data.axis[d] * (msum[i] / total);
      else
        J.col(d) = data.axis[d].cross(mc[i] - msum[i] * data.anchor[d]) / total;
    }
  }
}

Eigen::Matrix3Xd com_jacobian(const Figure& figure, const KinematicsData& data) {
  Eigen::Matrix3Xd J(3, figure.dof_count());
  com_jacobian(figure, data, J);
  return J;
}

void world_shapes(const Figure& figure, const KinematicsData& data, WorldShapes& out) {
  out.shapes.clear();
  out.segment.clear();
  out.shape_in_segment.clear();
  for (std::size_t i = 0; i < figure.segments.size(); ++i) {
    const auto& shapes = figure.segments[i].shapes;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      Shape s = shapes[k];
      s.pose = data.world[i] * shapes[k].pose;
      out.shapes.push_back(std::move(s));
      out.segment.push_back(static_cast<int>(i));
      out.shape_in_segment.push_back(static_cast<int>(k));
    }
  }
}

WorldShapes world_shapes(const Figure& figure, const KinematicsData& data) {
  WorldShapes out;
  world_shapes(figure, data, out);
  return out;
}

namespace {
// Half-extent of a shape along the unit direction u given in the shape's local frame.
struct SupportExtent {
  const Eigen::Vector3d& u;
  double operator()(const Sphere& s) const { return s.radius; }
  double operator()(const Cylinder& c) const {
    return c.radius * std::hypot(u.x(), u.y()) + 0.5 * c.length * std::abs(u.z());
  }
  double operator()(const EllipticalCylinder& e) const {
    return std::hypot(e.radius_x * u.x(), e.radius_y * u.y()) + 0.5 * e.length * std::abs(u.z());
  }
  double operator()(const Capsule& c) const { return c.radius + 0.5 * c.length * std::abs(u.z()); }
  double operator()(const Box& b) const { return 0.5 * b.size.dot(u.cwiseAbs()); }
  double operator()(const ConvexPolyhedron&) const { return 0.0; }
  double operator()(const Mesh&) const { return 0.0; }
};
}  // namespace

std::pair<Eigen::Vector3d, Eigen::Vector3d> figure_bounds(const Figure& figure, const KinematicsData& data) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < figure.segments.size(); ++i) {
    for (const Shape& local : figure.segments[i].shapes) {
      const Pose P = data.world[i] * local.pose;
      const TriangleMesh* mesh = nullptr;
      if (auto* c = std::get_if<ConvexPolyhedron>(&local.geometry)) mesh = c->hull.get();
      if (auto* mm = std::get_if<Mesh>(&local.geometry)) mesh = mm->mesh.get();
      if (mesh) {
        for (const auto& v : mesh->vertices) {
          Eigen::Vector3d w = P * v;
          lo = lo.cwiseMin(w);
          hi = hi.cwiseMax(w);
        }
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector3d u = P.linear().row(a).transpose();  // world axis a in the local frame
        const double e = std::visit(SupportExtent{u}, local.geometry);
        lo[a] = std::min(lo[a], P.translation()[a] - e);
        hi[a] = std::max(hi[a], P.translation()[a] + e);
      }
    }
  }
  return {lo, hi};
}

double standing_height(const Figure& figure) {
  KinematicsData data(figure);
  forward_kinematics(figure, data, figure.neutral());
  auto [lo, hi] = figure_bounds(figure, data);
  if (!std::isfinite(lo.z()) || !std::isfinite(hi.z())) return 0.0;
  return hi.z() - lo.z();
}

}  // namespace posture
