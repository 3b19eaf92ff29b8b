#pragma once
// Reference distances computed with CGAL, for validating the fast kernel (distance.hpp) and for
// users who want a second opinion on a result. Slow (exact arithmetic, no caching): not for use in
// a planner loop. CGAL itself stays inside geometry/src/cgal_reference.cpp.
//
// - polytope_distance: CGAL::Polytope_distance_d with exact arithmetic (Homogeneous<Gmpzf>): the
//   distance between the convex hulls of two point sets is exact for the given double coordinates;
//   only the final conversion to double rounds (relative error ~1e-16).
// - polytope_penetration_depth: the hull of the Minkowski difference A - B (CGAL::convex_hull_3,
//   exact predicates); the depth is the distance from the origin to the nearest hull facet.
// - MeshReference: CGAL::AABB_tree over a triangle mesh for point, segment and triangle queries,
//   and CGAL::Side_of_triangle_mesh for inside tests of closed meshes.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "posture/pose.hpp"
#include "posture/shapes.hpp"

namespace posture::cgal {

struct ReferenceResult {
  double distance = 0.0;  // >= 0; 0 when the sets intersect
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero(), point_b = Eigen::Vector3d::Zero();
};

/// Exact distance between conv(a) and conv(b) with its realizing points (CGAL Polytope_distance_d).
ReferenceResult polytope_distance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

/// Penetration depth of intersecting convex hulls: the length of the shortest translation of b that
/// separates conv(a) and conv(b), and its direction in `normal` (unit). 0 if they do not overlap.
double polytope_penetration_depth(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                                  Eigen::Vector3d* normal = nullptr);

/// The world-frame vertices of a box or convex polyhedron (what the two functions above take).
std::vector<Eigen::Vector3d> polytope_vertices(const Shape& s);

/// A triangle mesh placed in the world, with CGAL's AABB tree over its triangles.
class MeshReference {
 public:
  MeshReference(const TriangleMesh& mesh, const Pose& pose);
  ~MeshReference();
  MeshReference(const MeshReference&) = delete;
  MeshReference& operator=(const MeshReference&) = delete;

  /// Unsigned distance from p to the surface, closest surface point in `closest`.
  double point_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr) const;
  /// Unsigned distance from segment [p0, p1] to the surface (0 if it crosses it).
  double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) const;
  /// Unsigned distance from triangle ABC to the surface (0 if they intersect).
  double triangle_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) const;
  /// Indices of the mesh triangles that meet the box [lo, hi] (world).
  std::vector<int> triangles_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;
  /// World vertices of triangle t.
  std::array<Eigen::Vector3d, 3> triangle(int t) const;
  /// Inside a closed mesh (CGAL::Side_of_triangle_mesh); false for open meshes and on the surface.
  bool inside(const Eigen::Vector3d& p) const;
  bool closed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posture::cgal
