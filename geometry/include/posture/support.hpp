#pragma once
// Support functions and bounding boxes of the shapes: the primitive that the convex distance
// solver (GJK/EPA) and the broad phase are built on. All in metres.
#include <Eigen/Core>
#include <cmath>

#include "posture/shapes.hpp"

namespace posture {

/// Support point of a shape in its LOCAL frame: argmax over the shape of p . dir (dir need not be
/// unit; a zero dir returns some point of the shape). Meshes use their vertices (their hull).
Eigen::Vector3d support_local(const ShapeGeometry& g, const Eigen::Vector3d& dir);

/// Support point of the ellipse x²/a² + y²/b² <= 1 in direction (dx, dy); `value`, if given, gets
/// |(a dx, b dy)|, the support value of a unit direction (0 and the centre for a zero direction).
inline Eigen::Vector2d ellipse_support(double a, double b, double dx, double dy, double* value = nullptr) {
  const double ax = a * dx, by = b * dy;
  const double n = std::sqrt(ax * ax + by * by);
  if (value) *value = n;
  if (n < 1e-300) return {0.0, 0.0};
  return {a * ax / n, b * by / n};
}

/// Support point in the world frame (the shape's pose applied).
Eigen::Vector3d support_world(const Shape& s, const Eigen::Vector3d& dir);

/// True if the shape is convex (everything except Mesh).
bool is_convex(const ShapeGeometry& g);

/// Axis-aligned bounding box, world frame.
struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e300);
  void extend(const Eigen::Vector3d& p) { min = min.cwiseMin(p); max = max.cwiseMax(p); }
  void extend(const Aabb& b) { min = min.cwiseMin(b.min); max = max.cwiseMax(b.max); }
  Aabb inflated(double margin) const { return {min.array() - margin, max.array() + margin}; }
  bool overlaps(const Aabb& b) const { return (min.array() <= b.max.array()).all() && (b.min.array() <= max.array()).all(); }
  /// Euclidean distance between the boxes (0 if they overlap): a lower bound on shape distance.
  double distance(const Aabb& b) const {
    return (min - b.max).cwiseMax(b.min - max).cwiseMax(0.0).norm();
  }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
};

/// Tight world AABB of a shape: exact for sphere, capsule, cylinder, elliptical cylinder and
/// box (per-axis support extents); the vertices' box for convex polyhedra and meshes.
Aabb world_aabb(const Shape& s);

}  // namespace posture
