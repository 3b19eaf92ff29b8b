#pragma once
// Exact distance between any two shapes, with witness points (coal/FCL style: shapes are plain
// data, queries are free functions over request/result structs). World frame, metres.
//
// Methods: closed forms for sphere/capsule pairs (point and segment cores), point/sphere/capsule
// cores against boxes, cylinders and elliptical cylinders through the convex solver, GJK with a
// certified duality gap for every convex pair (its support functions are exact, so the solve is on
// the exact surface: cylinders, elliptical cylinders, boxes, convex polyhedra), EPA for penetration
// depth, and a bounding-volume hierarchy over triangles for meshes (distance to the mesh surface).
#include <Eigen/Core>

#include "posture/shapes.hpp"

namespace posture {

struct DistanceRequest {
  /// Compute penetration depth (negative distance) for overlapping shapes. If false, overlapping
  /// shapes report distance 0 and the witnesses are some common point.
  bool signed_distance = true;
  /// Absolute accuracy of the iterative solvers (metres): |reported - exact| <= tolerance for
  /// separated convex pairs (a certified GJK duality gap) and for overlapping ones (EPA's gap, or
  /// for two of cylinder, elliptical cylinder and capsule with closed_forms on the search's depth
  /// certified by two inscribed balls or by a flat end's or side's cap with EPA's polytope), with
  /// one exception: an overlapping axial pair neither certifies (two rims, deep pairs: ~30-45 % of
  /// the random overlapping ones) is certified to max(tolerance, 1e-5) only (its depth is an upper
  /// bound, so the error is on the safe side; see docs/geometry.md). A tolerance >= 1e-5 is met
  /// by every convex pair (a mesh's penetration depth: mesh_depth_tolerance below).
  double tolerance = 1e-9;
  /// Iteration caps of GJK and EPA.
  int max_iterations = 128;
  /// Penetration depth in closed meshes (branch and bound, see distance() below). Off by default
  /// (the planner turns it on, with supports as allowed pairs and `depth_allowance` bounding
  /// their query). Off: crossing surfaces report 0, a shape wholly inside minus its surface
  /// distance.
  bool mesh_depth = false;
  /// Its certified absolute accuracy in metres, and the cap on distance-field evaluations.
  double mesh_depth_tolerance = 1e-4;
  int mesh_depth_max_evaluations = 20000;
  /// Bounded query (m, 0 = off): a penetration no deeper than this is only certified as such, not
  /// measured. When the pair's depth is certified <= depth_allowance (or the shapes are apart), the
  /// result has within_allowance = true and its distance and witnesses are not exact (distance is
  /// then >= the exact signed distance and >= -depth_allowance). A pair
  /// found deeper is measured in full, as without the allowance. Mesh depth stops its branch and
  /// bound once every cell is bounded by the allowance or a point deeper than it is found; EPA
  /// stops once a support plane within the allowance is found.
  double depth_allowance = 0.0;
  /// Exact closed forms ahead of GJK/EPA where their preconditions hold: cylinder–cylinder and
  /// cylinder–capsule pairs nearest (or deepest) side to side, between two capsules on each axis;
  /// and for separated pairs of two of cylinder, elliptical cylinder and capsule, GJK stopped at a
  /// loose gap and the normal polished, taken when certified to `tolerance` (docs/geometry.md).
  /// false: the general solvers for every such pair (the same answer to 1e-9; for comparisons).
  bool closed_forms = true;
  /// With closed_forms: separated axial pairs first without GJK (the flat ends facing the other
  /// shape, then Newton from the axis segments' closest points' direction; certified to
  /// `tolerance` as the polish after GJK is, ~30 % fewer instructions, docs/geometry.md session
  /// 14). Off by default for now: its answers differ from GJK's path within the tolerance, and
  /// that moves the planner's Figs. 9-11 end stage (AvoidTransit.Figs9to11EndStageIsTheStraightest
  /// OfADenserSweepOfItsFamily then misses its 0.01 rad margin by 7e-5).
  bool separation_without_gjk = false;
  /// "Apart by more than this?" (m, 0 = off): a convex pair whose certified lower bound on the
  /// distance exceeds stop_above as soon as one is had (GJK's v·w/|v|, a separating plane of an
  /// axial pair, the capsules around two axial shapes' axes) is not measured further: the result
  /// has stopped_above = true and its distance is that lower bound (> stop_above, <= the exact
  /// distance), its witnesses only points of the two shapes' bounds. Pairs that are not apart by
  /// more are measured as without it (an exact closed form may also answer first). Pairs with a
  /// mesh are always measured in full.
  double stop_above = 0.0;
};

struct DistanceResult {
  /// Signed distance: > 0 separated, < 0 penetration depth (the length of the shortest
  /// translation of b that separates the shapes). Meshes: see distance() below.
  double distance = 0.0;
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  // witness on a's surface, world
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  // witness on b's surface, world
  /// Unit normal from a to b: separated, (point_b - point_a)/distance; penetrating, the direction
  /// in which moving b by |distance| separates the shapes.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  /// The unit normal n (from a to b) the answer was certified with: for a separated convex pair
  /// the support planes of n part the shapes by at least distance - tolerance, -(h_a(n) +
  /// h_b(-n)) >= distance - tolerance (GJK's and the closed forms': `normal`; a polished axial
  /// pair's: Newton's n, within sqrt(2 tolerance / distance) rad of `normal`); overlapping, the
  /// direction the depth was measured along (h_a(n) + h_b(-n) = -distance). Pairs with no such
  /// certificate (meshes, a stalled GJK) report `normal`.
  Eigen::Vector3d certified_normal = Eigen::Vector3d::Zero();
  int iterations = 0;  // solver iterations (0 for closed forms)
  /// With DistanceRequest::depth_allowance > 0: the signed distance is certified >= -allowance
  /// (then distance and witnesses are only bounds, see there). Always false without an allowance.
  bool within_allowance = false;
  /// With DistanceRequest::stop_above > 0: the pair was certified apart by more than it, and
  /// `distance` is only a lower bound (see there).
  bool stopped_above = false;
};

/// Whether a pair asked with DistanceRequest::depth_allowance = `allowance` is within it: certified
/// so by the bounded query, or measured no deeper (separated or touching pairs included, also with
/// allowance 0). The one test of the proximity models and CollisionSet.
inline bool is_within_allowance(const DistanceResult& r, double allowance) {
  return r.within_allowance || r.distance >= -allowance;
}

/// Signed distance between two shapes. Convex pairs: exact up to request.tolerance, penetration
/// by EPA (overlapping axial pairs with closed_forms: see DistanceRequest::tolerance). Pairs with a Mesh, separated: distance between the surfaces (exact up to tolerance).
/// With request.mesh_depth, a shape overlapping the inside of a CLOSED mesh: minus the depth of the shape's deepest point
/// below the mesh surface, max over x in shape ∩ mesh of dist(x, surface), certified within
/// request.mesh_depth_tolerance (branch and bound on the distance field, then a local ascent);
/// the witness on the other shape is that deepest point (it may be inside the shape, not on its
/// surface), the one on the mesh its nearest surface point, and moving the shape by |distance|
/// along the normal brings the deepest point to the surface. Two closed meshes (mesh_depth): the
/// same depth both ways round (the deepest point of a's volume in b and of b's in a), the larger
/// one, with its point and surface point as witnesses. Without mesh_depth, or with an OPEN mesh
/// (no inside): crossing surfaces give 0; one wholly inside the other (closed or convex) gives
/// minus the distance between the surfaces (a lower bound on the depth).
DistanceResult distance(const Shape& a, const Shape& b, const DistanceRequest& request = {});

/// Signed distance from a world point to a shape (negative inside; for a mesh, inside means
/// inside a closed mesh by ray parity), with the closest surface point in `closest` and the
/// outward unit normal there in `normal` (both world). Exact closed forms for every convex type
/// (point-to-ellipse by a safeguarded root solve to 1e-12 relative).
double point_distance(const Shape& s, const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr,
                      Eigen::Vector3d* normal = nullptr);

/// Signed distance from a shape to the floor half-space z <= height (exact: the shape's lowest
/// point). point_a is that point, point_b its projection on the floor, normal = -Z.
DistanceResult floor_distance(const Shape& s, double height);

/// Closest points between segments [p0,p1] and [q0,q1]; returns the distance.
double segment_segment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                       const Eigen::Vector3d& q1, Eigen::Vector3d* cp, Eigen::Vector3d* cq);

}  // namespace posture
