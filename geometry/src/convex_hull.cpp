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
  // with the heap's layout, for example with the length of a command-line argument), and so does
  // the diagonal it picks where several hull points are coplanar. Support functions break ties by
  // vertex order and sensors are placed on the triangles, so the hull is put in a canonical form:
  // vertices sorted lexicographically; each planar face (the triangles joined across edges whose
  // four points are exactly coplanar) fanned from its smallest vertex, orientation kept, its
  // collinear (zero-area) fan triangles left out; triangles sorted. The same points then give the
  // same hull, bit for bit, in every run and in any input order.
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
  // Planar faces: union-find over the triangles.
  std::vector<std::size_t> parent(sm.num_faces());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (auto h : sm.halfedges()) {
    const auto o = sm.opposite(h);
    if (sm.is_border(h) || sm.is_border(o)) continue;
    const auto& a = sm.point(sm.source(h));
    const auto& b = sm.point(sm.target(h));
    const auto& c = sm.point(sm.target(sm.next(h)));
    const auto& d = sm.point(sm.target(sm.next(o)));
    if (CGAL::coplanar(a, b, c, d)) parent[root(sm.face(h).idx())] = root(sm.face(o).idx());
  }
  // Each face's boundary: its halfedges whose opposite lies in another face, keyed by source.
  std::vector<std::vector<SM::Halfedge_index>> boundary(sm.num_faces());
  for (auto f : sm.faces())
    for (auto h : CGAL::halfedges_around_face(sm.halfedge(f), sm))
      if (sm.is_border(sm.opposite(h)) || root(sm.face(sm.opposite(h)).idx()) != root(f.idx()))
        boundary[root(f.idx())].push_back(h);
  // One pair of vertex-sized arrays for every face: `has` is cleared again for the face's own
  // vertices after it (`from` is read only where `has` is set).
  std::vector<SM::Halfedge_index> from(sm.num_vertices());
  std::vector<char> has(sm.num_vertices(), 0);
  for (const auto& edges : boundary) {
    if (edges.empty()) continue;
    for (auto h : edges) {
      from[sm.source(h).idx()] = h;
      has[sm.source(h).idx()] = 1;
    }
    auto start = *std::min_element(edges.begin(), edges.end(), [&](auto x, auto y) {
      return index[sm.source(x).idx()] < index[sm.source(y).idx()];
    });
    std::vector<SM::Vertex_index> cycle;
    for (auto h = start;;) {
      cycle.push_back(sm.source(h));
      const auto next = sm.target(h);
      if (next == sm.source(start) || !has[next.idx()] || cycle.size() > edges.size()) break;
      h = from[next.idx()];
    }
    for (std::size_t k = 1; k + 1 < cycle.size(); ++k) {
      if (CGAL::collinear(sm.point(cycle[0]), sm.point(cycle[k]), sm.point(cycle[k + 1]))) continue;
      mesh->triangles.push_back({index[cycle[0].idx()], index[cycle[k].idx()], index[cycle[k + 1].idx()]});
    }
    for (auto h : edges) has[sm.source(h).idx()] = 0;
  }
  std::sort(mesh->triangles.begin(), mesh->triangles.end());
  return mesh;
}

}  // namespace posture
