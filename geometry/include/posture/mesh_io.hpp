#pragma once
// Loading polyhedral meshes (OBJ, OFF, STL, PLY) through OpenMesh.
#include <memory>
#include <string>

#include "posture/shapes.hpp"

namespace posture {

/// Loads and triangulates a mesh in double precision (text formats: the coordinates as written,
/// not OpenMesh's float parse), scaled by `scale` about its file origin. Throws InputError
/// naming the file (and `field`, the place in the calling file that names it) if the file does
/// not exist, does not parse, or has no triangles.
std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, double scale = 1.0,
                                              const std::string& referring_file = "",
                                              const std::string& field = "file");

/// Triangulated convex hull of a set of points (CGAL), as a mesh. Throws std::invalid_argument
/// if the points are coplanar or fewer than 4.
std::shared_ptr<const TriangleMesh> convex_hull(const std::vector<Eigen::Vector3d>& points);

}  // namespace posture
