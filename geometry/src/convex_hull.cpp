// CGAL's 3-D convex hull, confined to this translation unit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <stdexcept>

#include "posture/mesh_io.hpp"

namespace posture {

std::shared_ptr<const TriangleMesh> convex_hull(const std::vector<Eigen::Vector3d>& points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using SM = CGAL::Surface_mesh<K::Point_3>;
  if (points.size() < 4) throw std::invalid_argument("convex hull needs at least 4 points");
  std::vector<K::Point_3> pts;
  pts.reserve(points.size());
  for (const auto& p : points) pts.emplace_back(p.x(), p.y(), p.z());
  SM sm;
  CGAL::convex_hull_3(pts.begin(), pts.end(), sm);
  if (sm.number_of_faces() < 4) throw std::invalid_argument("convex hull is flat: the points are coplanar");
  // CGAL's vertex and face order depends on where its internal nodes landed in memory (it varies
  // with the heap's layout, for example with the length of a command-line argument). Support
  // functions break ties by vertex order, so the hull is put in a canonical order: vertices
  // sorted lexicographically, each triangle rotated to start at its smallest index (orientation
  // kept), triangles sorted. The same points then give the same hull, bit for bit, in every run.
  std::vector<SM::Vertex_index> order(sm.vertices().begin(), sm.vertices().end());
  std::sort(order.begin(), order.end(), [&](SM::Vertex_index a, SM::Vertex_index b) {
    const auto &pa = sm.point(a), &pb = sm.point(b);
    if (pa.x() != pb.x()) return pa.x() < pb.x();
    if (pa.y() != pb.y()) return pa.y() < pb.y();
    return pa.z() < pb.z();
  });
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = "convex hull";
  std::vector<int> index(sm.num_vertices(), -1);
  for (auto v : order) {
    index[v.idx()] = static_cast<int>(mesh->vertices.size());
    const auto& p = sm.point(v);
    mesh->vertices.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : sm.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) t[k] = index[v.idx()];
      ++k;
    }
    if (k != 3) continue;
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    mesh->triangles.push_back(t);
  }
  std::sort(mesh->triangles.begin(), mesh->triangles.end());
  return mesh;
}

}  // namespace posture
