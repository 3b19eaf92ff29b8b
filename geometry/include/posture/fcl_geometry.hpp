#pragma once
// A posture shape as an FCL collision geometry, for comparing against FCL (benchmarks, test
// oracles). Header-only: include it only from targets that link fcl; the geometry library itself
// does not depend on FCL.
#include <fcl/fcl.h>

#include <memory>
#include <variant>
#include <vector>

#include "posture/shapes.hpp"

namespace posture {

/// The same solid in FCL's types (shape-local frame, lengths in metres), or nullptr for the shapes
/// FCL has no exact counterpart of (elliptical cylinders, meshes).
inline std::shared_ptr<fcl::CollisionGeometryd> to_fcl(const ShapeGeometry& g) {
  if (auto* s = std::get_if<Sphere>(&g)) return std::make_shared<fcl::Sphered>(s->radius);
  if (auto* c = std::get_if<Cylinder>(&g)) return std::make_shared<fcl::Cylinderd>(c->radius, c->length);
  if (auto* c = std::get_if<Capsule>(&g)) return std::make_shared<fcl::Capsuled>(c->radius, c->length);
  if (auto* b = std::get_if<Box>(&g)) return std::make_shared<fcl::Boxd>(b->size);
  if (auto* c = std::get_if<ConvexPolyhedron>(&g)) {
    auto verts = std::make_shared<std::vector<Eigen::Vector3d>>(c->hull->vertices);
    auto faces = std::make_shared<std::vector<int>>();
    for (const auto& t : c->hull->triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
    return std::make_shared<fcl::Convexd>(verts, int(c->hull->triangles.size()), faces);
  }
  return nullptr;
}

}  // namespace posture
