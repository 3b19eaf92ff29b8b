#include "posture/support.hpp"

#include <cmath>

namespace posture {

namespace {

struct LocalSupport {
  const Eigen::Vector3d& d;
  Eigen::Vector3d operator()(const Sphere& s) const {
    const double n = d.norm();
    return n > 1e-300 ? Eigen::Vector3d(d * (s.radius / n)) : Eigen::Vector3d(s.radius, 0, 0);
  }
  Eigen::Vector3d operator()(const Cylinder& c) const {
    const Eigen::Vector2d e = ellipse_support(c.radius, c.radius, d.x(), d.y());
    return {e.x(), e.y(), d.z() >= 0 ? 0.5 * c.length : -0.5 * c.length};
  }
  Eigen::Vector3d operator()(const EllipticalCylinder& c) const {
    const Eigen::Vector2d e = ellipse_support(c.radius_x, c.radius_y, d.x(), d.y());
    return {e.x(), e.y(), d.z() >= 0 ? 0.5 * c.length : -0.5 * c.length};
  }
  Eigen::Vector3d operator()(const Capsule& c) const {
    const double n = d.norm();
    Eigen::Vector3d p = n > 1e-300 ? Eigen::Vector3d(d * (c.radius / n)) : Eigen::Vector3d(c.radius, 0, 0);
    p.z() += d.z() >= 0 ? 0.5 * c.length : -0.5 * c.length;
    return p;
  }
  Eigen::Vector3d operator()(const Box& b) const {
    return {d.x() >= 0 ? 0.5 * b.size.x() : -0.5 * b.size.x(), d.y() >= 0 ? 0.5 * b.size.y() : -0.5 * b.size.y(),
            d.z() >= 0 ? 0.5 * b.size.z() : -0.5 * b.size.z()};
  }
  static Eigen::Vector3d vertices(const TriangleMesh* m, const Eigen::Vector3d& d) {
    if (!m || m->vertices.empty()) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d* best = &m->vertices[0];
    double bd = best->dot(d);
    for (const auto& v : m->vertices) {
      const double x = v.dot(d);
      if (x > bd) {
        bd = x;
        best = &v;
      }
    }
    return *best;
  }
  Eigen::Vector3d operator()(const ConvexPolyhedron& c) const { return vertices(c.hull.get(), d); }
  Eigen::Vector3d operator()(const Mesh& m) const { return vertices(m.mesh.get(), d); }
};

}  // namespace

Eigen::Vector3d support_local(const ShapeGeometry& g, const Eigen::Vector3d& dir) {
  return std::visit(LocalSupport{dir}, g);
}

Eigen::Vector3d support_world(const Shape& s, const Eigen::Vector3d& dir) {
  return s.pose * support_local(s.geometry, s.pose.linear().transpose() * dir);
}

bool is_convex(const ShapeGeometry& g) { return !std::holds_alternative<Mesh>(g); }

Aabb world_aabb(const Shape& s) {
  Aabb box;
  const Eigen::Matrix3d& R = s.pose.linear();
  const Eigen::Vector3d t = s.pose.translation();
  if (const auto* m = std::get_if<Mesh>(&s.geometry)) {
    for (const auto& v : m->mesh->vertices) box.extend(s.pose * v);
    return box;
  }
  if (const auto* c = std::get_if<ConvexPolyhedron>(&s.geometry)) {
    for (const auto& v : c->hull->vertices) box.extend(s.pose * v);
    return box;
  }
  // Exact for the smooth/axial types and boxes: extent along world axis k is the support value.
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d dl = R.row(k).transpose();  // world axis k in local coordinates
    const double hi = dl.dot(support_local(s.geometry, dl));
    const double lo = dl.dot(support_local(s.geometry, -dl));
    box.min[k] = t[k] + lo;
    box.max[k] = t[k] + hi;
  }
  return box;
}

}  // namespace posture
