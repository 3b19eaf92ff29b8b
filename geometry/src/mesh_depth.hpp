#pragma once
// Penetration depth of a shape in a closed triangle mesh: the depth, below the mesh surface, of
// the shape's deepest point. Internal to geometry (distance() uses it).
#include <Eigen/Core>

#include "mesh_bvh.hpp"
#include "posture/shapes.hpp"

namespace posture::detail {

struct MeshDepth {
  double depth = 0.0;  // max over x in shape ∩ mesh interior of dist(x, mesh surface); 0 if none
  double bound = 0.0;  // certified upper bound on the exact depth (bound - depth <= tolerance unless capped)
  Eigen::Vector3d deepest = Eigen::Vector3d::Zero();  // the deepest point found (in the shape), mesh frame
  Eigen::Vector3d surface = Eigen::Vector3d::Zero();  // its nearest point on the mesh surface, mesh frame
  int evaluations = 0;
  bool within = false;  // with floor > 0: the depth is certified <= floor (depth is then only a lower bound)
};

/// Branch and bound on the 1-Lipschitz function f(x) = signed distance below the surface of the
/// closed mesh `bvh` (positive inside), maximised over the shape `s` (given in the mesh's frame;
/// any type, membership by its signed point distance), then a local projected ascent from the
/// best point. Stops when the best upper bound is within `tolerance` of the best value, or after
/// `max_evaluations` evaluations of f. With floor > 0 (a bounded query), cells whose bound is
/// <= floor are not refined either: the search stops once every cell is bounded by the floor
/// (`within`, no polish) or goes on to the exact depth once a point deeper than the floor is found.
/// Each cell is bounded by the convex planar face (planar_faces.hpp) of the triangle nearest its
/// centre, and a short ascent runs from the best point whenever it gains more than the tolerance.
/// `previous_search` = true runs the search as it was before 2026-12-14 (the nearest triangle
/// alone, the ascent only at the end), for the tests' comparison.
MeshDepth mesh_penetration_depth(const MeshBvh& bvh, const Shape& s, double tolerance, int max_evaluations,
                                 double floor = 0.0, bool previous_search = false);

}  // namespace posture::detail
