#pragma once
// The convex planar faces of a triangle mesh: edge-connected coplanar triangles whose union is a
// convex polygon (a box mesh's six rectangles). Internal to geometry (mesh depth's cell bound).
#include <map>
#include <span>
#include <utility>
#include <vector>

#include "posture/shapes.hpp"

namespace posture::detail {

/// Each undirected edge (smaller vertex index first) with the triangles that have it.
using EdgeTriangles = std::map<std::pair<int, int>, std::vector<int>>;
EdgeTriangles edge_triangles(const TriangleMesh& mesh);

/// The faces of a mesh and, for each triangle, the index of the face holding it.
struct PlanarFaces {
  std::vector<std::vector<int>> faces;  // each face's triangles
  std::vector<int> face_of;             // triangle -> index into faces
  std::span<const int> of(int tri) const { return faces[std::size_t(face_of[std::size_t(tri)])]; }
};

/// For each triangle, the triangles of its face (itself included): the maximal set of coplanar
/// triangles joined through shared edges when their union is convex (its 2-D hull has their total
/// area) and holds at most `max_triangles`; otherwise the triangle alone. The distance to a
/// face is then a convex function (the distance to a convex set), like the distance to one triangle.
/// `edges` is edge_triangles(mesh).
PlanarFaces convex_planar_faces(const TriangleMesh& mesh, const EdgeTriangles& edges, std::size_t max_triangles = 16);
inline PlanarFaces convex_planar_faces(const TriangleMesh& mesh, std::size_t max_triangles = 16) {
  return convex_planar_faces(mesh, edge_triangles(mesh), max_triangles);
}

}  // namespace posture::detail
