#pragma once
// Exact closed form for cylinder–cylinder and cylinder–capsule pairs whose nearest (separated) or
// deepest (overlapping) points lie on the cylinders' round sides. Internal to geometry.
#include "posture/distance.hpp"

namespace posture::detail {

/// A cylinder lies between two capsules on its axis: the one of its own radius and length
/// (around it) and the one of its radius whose core is shortened by the radius at each end
/// (inside it, when the cylinder is at least as long as it is wide). With c the distance between
/// the axis segments and pa, pb its closest points:
/// - separated (c > ra + rb), pa and pb inside their segments (not at an end): the outer capsules
///   are c - ra - rb apart, a lower bound, and pa + ra n, pb - rb n (n from pa to pb,
///   perpendicular to a cylinder's axis) are points of the two sides that far apart: the distance
///   is exactly c - ra - rb;
/// - overlapping (c < ra + rb), pa and pb on the inner capsules' cores: the inner capsules need a
///   translation of ra + rb - c to separate (a lower bound on the depth), and moving b by that
///   along n (perpendicular to both axes) separates the cylinders: the depth is exactly ra + rb - c.
/// A capsule is its own inner and outer capsule. Returns false (the caller uses GJK/EPA) for any
/// other pair, for pa or pb within 1e-9 m of an end (of the segment, or of the inner core when
/// overlapping), for parallel axes touching (c ≈ 0) and for an overlap without signed_distance.
bool capsule_sandwich(const Shape& a, const Shape& b, bool signed_distance, DistanceResult& out);

}  // namespace posture::detail
