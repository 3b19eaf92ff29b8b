#pragma once
// A bounding-volume hierarchy (AABB tree, median split) over a triangle mesh in its local frame:
// closest point to a point, inside test (ray parity, closed meshes only), and distance to a
// convex support map or to another mesh. Internal to geometry.
#include <memory>
#include <vector>

#include "convex_solver.hpp"
#include "planar_faces.hpp"
#include "posture/shapes.hpp"
#include "posture/support.hpp"

namespace posture::detail {

class MeshBvh {
 public:
  explicit MeshBvh(const TriangleMesh& mesh);
  struct Node {
    Aabb box;
    int left = -1, right = -1;  // children (internal node)
    int first = 0, count = 0;   // triangle range in order_ (leaf)
  };
  const TriangleMesh& mesh() const { return *mesh_; }
  bool closed() const { return closed_; }
  /// Closest point on the surface to p (local frame); returns the distance.
  double closest_point(const Eigen::Vector3d& p, Eigen::Vector3d* q, int* triangle) const;
  /// Ray-parity inside test (meaningful only for closed meshes).
  bool inside(const Eigen::Vector3d& p) const;
  /// Distance from the surface to a convex shape given by a local-frame support map and its
  /// local AABB; witnesses in the local frame. Returns 0 with intersecting = true on contact.
  template <class S>
  ConvexResult distance_to_convex(const S& support, const Aabb& box, const Eigen::Vector3d& centre, double tol,
                                  int max_it) const;
  ConvexResult distance_to_mesh(const MeshBvh& other, const Eigen::Isometry3d& other_to_this, double tol,
                                int max_it) const;
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<int>& order() const { return order_; }
  Eigen::Vector3d vertex(int tri, int k) const { return mesh_->vertices[std::size_t(mesh_->triangles[std::size_t(tri)][std::size_t(k)])]; }
  /// The convex planar face holding triangle `tri` (planar_faces.hpp): its triangles.
  std::span<const int> planar_face(int tri) const { return faces_.of(tri); }

 private:
  int build(int first, int count, std::vector<Eigen::Vector3d>& centroids);
  const TriangleMesh* mesh_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  PlanarFaces faces_;
  bool closed_ = false;
};

/// The BVH of a mesh, built on first use and cached for the mesh's lifetime (thread-safe).
const MeshBvh& mesh_bvh(const std::shared_ptr<const TriangleMesh>& mesh);

template <class S>
ConvexResult MeshBvh::distance_to_convex(const S& support, const Aabb& box, const Eigen::Vector3d& centre,
                                         double tol, int max_it) const {
  ConvexResult best;
  best.distance = 1e300;
  struct Item {
    int node;
    double lb;
  };
  std::vector<Item> stack;
  stack.push_back({0, nodes_[0].box.distance(box)});
  Simplex simplex;
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    if (it.lb >= best.distance) continue;
    const Node& n = nodes_[std::size_t(it.node)];
    if (n.left < 0) {
      for (int k = n.first; k < n.first + n.count; ++k) {
        const int t = order_[std::size_t(k)];
        const Eigen::Vector3d A = vertex(t, 0), B = vertex(t, 1), C = vertex(t, 2);
        auto tri = [&](const Eigen::Vector3d& d) {
          const double a = A.dot(d), b = B.dot(d), c = C.dot(d);
          return a >= b ? (a >= c ? A : C) : (b >= c ? B : C);
        };
        ConvexResult r = gjk(tri, support, (A + B + C) / 3.0 - centre, tol, max_it, simplex);
        if (r.intersecting) {
          r.distance = 0.0;
          r.a.setZero();
          r.b.setZero();
          for (int i = 0; i < simplex.n; ++i) {
            r.a += simplex.lambda[i] * simplex.v[i].a;
            r.b += simplex.lambda[i] * simplex.v[i].b;
          }
          if (simplex.n == 4) r.a = r.b = 0.25 * (simplex.v[0].a + simplex.v[1].a + simplex.v[2].a + simplex.v[3].a);
          return r;
        }
        if (r.distance < best.distance) best = r;
      }
    } else {
      const double l = nodes_[std::size_t(n.left)].box.distance(box);
      const double r = nodes_[std::size_t(n.right)].box.distance(box);
      if (l < r) {
        if (r < best.distance) stack.push_back({n.right, r});
        if (l < best.distance) stack.push_back({n.left, l});
      } else {
        if (l < best.distance) stack.push_back({n.left, l});
        if (r < best.distance) stack.push_back({n.right, r});
      }
    }
  }
  return best;
}

}  // namespace posture::detail
