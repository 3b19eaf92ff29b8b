#include "planar_faces.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <Eigen/Geometry>

namespace posture::detail {

namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
  return i;
}

// Area of the convex hull of 2-D points (Andrew's monotone chain).
double hull_area(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  double area = 0;
  for (std::size_t i = 0; i + 1 < k; ++i) area += h[i].x() * h[i + 1].y() - h[i + 1].x() * h[i].y();
  return 0.5 * std::abs(area);
}

}  // namespace

EdgeTriangles edge_triangles(const TriangleMesh& mesh) {
  EdgeTriangles edges;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = mesh.triangles[t][std::size_t(k)], b = mesh.triangles[t][std::size_t((k + 1) % 3)];
      if (a > b) std::swap(a, b);
      edges[{a, b}].push_back(int(t));
    }
  return edges;
}

PlanarFaces convex_planar_faces(const TriangleMesh& mesh, const EdgeTriangles& edges, std::size_t max_triangles) {
  const std::size_t nt = mesh.triangles.size();
  auto V = [&](std::size_t t, int k) -> const Eigen::Vector3d& {
    return mesh.vertices[std::size_t(mesh.triangles[t][std::size_t(k)])];
  };
  std::vector<Eigen::Vector3d> normal(nt);
  std::vector<double> area(nt), scale(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const Eigen::Vector3d n = (V(t, 1) - V(t, 0)).cross(V(t, 2) - V(t, 0));
    area[t] = 0.5 * n.norm();
    normal[t] = area[t] > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
    scale[t] = std::max({(V(t, 1) - V(t, 0)).norm(), (V(t, 2) - V(t, 0)).norm(), (V(t, 2) - V(t, 1)).norm()});
  }
  std::vector<int> parent(nt);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [e, ts] : edges) {
    if (ts.size() != 2) continue;
    const std::size_t t = std::size_t(ts[0]), u = std::size_t(ts[1]);
    if (area[t] <= 0 || area[u] <= 0 || normal[t].dot(normal[u]) < 1 - 1e-12) continue;
    bool coplanar = true;
    for (int k = 0; k < 3; ++k) coplanar = coplanar && std::abs(normal[t].dot(V(u, k) - V(t, 0))) <= 1e-12 * scale[t];
    if (coplanar) parent[std::size_t(find_root(parent, int(t)))] = find_root(parent, int(u));
  }
  std::map<int, std::vector<int>> groups;
  for (std::size_t t = 0; t < nt; ++t) groups[find_root(parent, int(t))].push_back(int(t));
  PlanarFaces out;
  out.face_of.assign(nt, -1);
  for (const auto& [root, ts] : groups) {
    // A group too large or not convex: each of its triangles is a face alone.
    auto alone = [&] {
      for (int t : ts) {
        out.face_of[std::size_t(t)] = int(out.faces.size());
        out.faces.push_back({t});
      }
    };
    if (ts.size() < 2 || ts.size() > max_triangles) {
      alone();
      continue;
    }
    const Eigen::Vector3d n = normal[std::size_t(ts[0])];
    const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
    std::vector<Eigen::Vector2d> pts;
    double total = 0;
    for (int t : ts) {
      total += area[std::size_t(t)];
      for (int k = 0; k < 3; ++k) pts.emplace_back(u.dot(V(std::size_t(t), k)), w.dot(V(std::size_t(t), k)));
    }
    if (std::abs(hull_area(pts) - total) > 1e-9 * total) {  // not convex: triangles alone
      alone();
      continue;
    }
    for (int t : ts) out.face_of[std::size_t(t)] = int(out.faces.size());
    out.faces.push_back(ts);
  }
  return out;
}

}  // namespace posture::detail
