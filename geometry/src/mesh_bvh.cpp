#include "mesh_bvh.hpp"

#include "planar_faces.hpp"

#include <map>
#include <mutex>
#include <numeric>
#include <unordered_map>

namespace posture::detail {

MeshBvh::MeshBvh(const TriangleMesh& mesh) : mesh_(&mesh) {
  const std::size_t nt = mesh.triangles.size();
  order_.resize(nt);
  std::iota(order_.begin(), order_.end(), 0);
  std::vector<Eigen::Vector3d> centroids(nt);
  for (std::size_t t = 0; t < nt; ++t)
    centroids[t] = (vertex(int(t), 0) + vertex(int(t), 1) + vertex(int(t), 2)) / 3.0;
  nodes_.reserve(2 * nt / 4 + 4);
  if (nt > 0) build(0, int(nt), centroids);
  // Closed iff every undirected edge is shared by exactly two triangles.
  const EdgeTriangles edges = edge_triangles(mesh);
  closed_ = !edges.empty();
  for (const auto& [e, ts] : edges) closed_ = closed_ && ts.size() == 2;
  faces_ = convex_planar_faces(mesh, edges);
}

int MeshBvh::build(int first, int count, std::vector<Eigen::Vector3d>& centroids) {
  const int id = int(nodes_.size());
  nodes_.push_back({});
  Aabb box, cbox;
  for (int k = first; k < first + count; ++k) {
    const int t = order_[std::size_t(k)];
    for (int j = 0; j < 3; ++j) box.extend(vertex(t, j));
    cbox.extend(centroids[std::size_t(t)]);
  }
  nodes_[std::size_t(id)].box = box;
  if (count <= 4) {
    nodes_[std::size_t(id)].first = first;
    nodes_[std::size_t(id)].count = count;
    return id;
  }
  int axis = 0;
  (cbox.max - cbox.min).maxCoeff(&axis);
  const int mid = first + count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](int a, int b) { return centroids[std::size_t(a)][axis] < centroids[std::size_t(b)][axis]; });
  const int l = build(first, mid - first, centroids);
  const int r = build(mid, first + count - mid, centroids);
  nodes_[std::size_t(id)].left = l;
  nodes_[std::size_t(id)].right = r;
  return id;
}

double MeshBvh::closest_point(const Eigen::Vector3d& p, Eigen::Vector3d* q, int* triangle) const {
  double best2 = 1e300;
  Eigen::Vector3d bq = Eigen::Vector3d::Zero();
  int bt = -1;
  std::vector<int> stack{0};
  Aabb pb;
  pb.extend(p);
  while (!stack.empty()) {
    const Node& n = nodes_[std::size_t(stack.back())];
    stack.pop_back();
    const double lb = n.box.distance(pb);
    if (lb * lb >= best2) continue;
    if (n.left < 0) {
      for (int k = n.first; k < n.first + n.count; ++k) {
        const int t = order_[std::size_t(k)];
        double a, b, c;
        const Eigen::Vector3d x = closest_point_triangle(p, vertex(t, 0), vertex(t, 1), vertex(t, 2), a, b, c);
        const double d2 = (x - p).squaredNorm();
        if (d2 < best2) {
          best2 = d2;
          bq = x;
          bt = t;
        }
      }
    } else {
      const double l = nodes_[std::size_t(n.left)].box.distance(pb);
      const double r = nodes_[std::size_t(n.right)].box.distance(pb);
      if (l < r) {
        stack.push_back(n.right);
        stack.push_back(n.left);
      } else {
        stack.push_back(n.left);
        stack.push_back(n.right);
      }
    }
  }
  if (q) *q = bq;
  if (triangle) *triangle = bt;
  return std::sqrt(best2);
}

bool MeshBvh::inside(const Eigen::Vector3d& p) const {
  if (!closed_) return false;
  // Cast a ray in a fixed generic direction and count crossings (Moller-Trumbore).
  const Eigen::Vector3d dir = Eigen::Vector3d(0.5773502691896258, 0.5780502691896258, 0.5766502691896258).normalized();
  const Eigen::Vector3d inv(1.0 / dir.x(), 1.0 / dir.y(), 1.0 / dir.z());
  int crossings = 0;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes_[std::size_t(stack.back())];
    stack.pop_back();
    // Slab test (dir components are all positive).
    const Eigen::Vector3d t0 = (n.box.min - p).cwiseProduct(inv), t1 = (n.box.max - p).cwiseProduct(inv);
    const double tmin = std::max(0.0, t0.cwiseMin(t1).maxCoeff());
    const double tmax = t0.cwiseMax(t1).minCoeff();
    if (tmin > tmax) continue;
    if (n.left >= 0) {
      stack.push_back(n.left);
      stack.push_back(n.right);
      continue;
    }
    for (int k = n.first; k < n.first + n.count; ++k) {
      const int t = order_[std::size_t(k)];
      const Eigen::Vector3d A = vertex(t, 0), e1 = vertex(t, 1) - A, e2 = vertex(t, 2) - A;
      const Eigen::Vector3d h = dir.cross(e2);
      const double det = e1.dot(h);
      if (std::abs(det) < 1e-300) continue;
      const double f = 1.0 / det;
      const Eigen::Vector3d s = p - A;
      const double u = f * s.dot(h);
      if (u < 0.0 || u > 1.0) continue;
      const Eigen::Vector3d qv = s.cross(e1);
      const double v = f * dir.dot(qv);
      if (v < 0.0 || u + v > 1.0) continue;
      if (f * e2.dot(qv) > 0.0) ++crossings;
    }
  }
  return crossings % 2 == 1;
}

ConvexResult MeshBvh::distance_to_mesh(const MeshBvh& other, const Eigen::Isometry3d& T, double tol,
                                       int max_it) const {
  // Boxes of the other mesh's nodes in this frame are recomputed from their corners (conservative).
  auto moved = [&](const Aabb& b) {
    Aabb o;
    for (int c = 0; c < 8; ++c)
      o.extend(T * Eigen::Vector3d((c & 1) ? b.max.x() : b.min.x(), (c & 2) ? b.max.y() : b.min.y(),
                                   (c & 4) ? b.max.z() : b.min.z()));
    return o;
  };
  ConvexResult best;
  best.distance = 1e300;
  std::vector<std::pair<int, int>> stack{{0, 0}};
  Simplex simplex;
  while (!stack.empty()) {
    auto [i, j] = stack.back();
    stack.pop_back();
    const Node& a = nodes_[std::size_t(i)];
    const Node& b = other.nodes_[std::size_t(j)];
    const Aabb bb = moved(b.box);
    if (a.box.distance(bb) >= best.distance) continue;
    if (a.left < 0 && b.left < 0) {
      for (int ka = a.first; ka < a.first + a.count; ++ka)
        for (int kb = b.first; kb < b.first + b.count; ++kb) {
          const int ta = order_[std::size_t(ka)], tb = other.order_[std::size_t(kb)];
          const Eigen::Vector3d A0 = vertex(ta, 0), A1 = vertex(ta, 1), A2 = vertex(ta, 2);
          const Eigen::Vector3d B0 = T * other.vertex(tb, 0), B1 = T * other.vertex(tb, 1), B2 = T * other.vertex(tb, 2);
          auto sa = [&](const Eigen::Vector3d& d) {
            const double x = A0.dot(d), y = A1.dot(d), z = A2.dot(d);
            return x >= y ? (x >= z ? A0 : A2) : (y >= z ? A1 : A2);
          };
          auto sb = [&](const Eigen::Vector3d& d) {
            const double x = B0.dot(d), y = B1.dot(d), z = B2.dot(d);
            return x >= y ? (x >= z ? B0 : B2) : (y >= z ? B1 : B2);
          };
          ConvexResult r = gjk(sa, sb, (A0 + A1 + A2 - B0 - B1 - B2) / 3.0, tol, max_it, simplex);
          if (r.intersecting) {
            r.distance = 0.0;
            r.a = r.b = (A0 + A1 + A2) / 3.0;
            return r;
          }
          if (r.distance < best.distance) best = r;
        }
    } else if (b.left < 0 || (a.left >= 0 && (a.box.max - a.box.min).squaredNorm() >= (b.box.max - b.box.min).squaredNorm())) {
      stack.emplace_back(a.left, j);
      stack.emplace_back(a.right, j);
    } else {
      stack.emplace_back(i, b.left);
      stack.emplace_back(i, b.right);
    }
  }
  return best;
}

const MeshBvh& mesh_bvh(const std::shared_ptr<const TriangleMesh>& mesh) {
  static std::mutex mutex;
  struct Entry {
    std::weak_ptr<const TriangleMesh> owner;
    std::unique_ptr<MeshBvh> bvh;
  };
  static std::unordered_map<const TriangleMesh*, Entry> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(mesh.get());
  if (it != cache.end() && !it->second.owner.expired() && it->second.owner.lock() == mesh) return *it->second.bvh;
  Entry e{mesh, std::make_unique<MeshBvh>(*mesh)};
  auto& slot = cache[mesh.get()];
  slot = std::move(e);
  return *slot.bvh;
}

}  // namespace posture::detail
