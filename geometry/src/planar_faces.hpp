#pragma once
// The convex planar faces of a triangle mesh: edge-connected coplanar triangles whose union is a
// convex polygon (a box mesh's six rectangles). Internal to geometry (mesh depth's cell bound).
#include <vector>

#include "posture/shapes.hpp"

namespace posture::detail {

/// For each triangle, the triangles of its face (itself included): the maximal set of coplanar
/// triangles joined through shared edges when their union is convex (its 2-D hull has their total
/// area) and holds at most `max_triangles`; otherwise the triangle alone. The distance to a
/// face is then a convex function (the distance to a convex set), like the distance to one triangle.
std::vector<std::vector<int>> convex_planar_faces(const TriangleMesh& mesh, std::size_t max_triangles = 16);

}  // namespace posture::detail
