// Cylinder / capsule side contacts in closed form (see capsule_sandwich.hpp for the argument).
#include "capsule_sandwich.hpp"

#include <cmath>

#include "axial_support.hpp"
#include "side_contact_limits.hpp"

namespace posture::detail {

namespace {

constexpr double kParallel = 1e-12;  // sin of the angle between the axes below which they are parallel

// Whether the closest axis point at axial offset z is where the argument needs it: inside the
// segment (separated) or on the inner capsule's core (overlapping). A capsule needs nothing.
bool on_side(const Axial& x, double z, bool separated) {
  if (x.capsule) return true;
  const double limit = separated ? x.half : x.half - x.rx;
  return std::abs(z) < limit - kMargin;
}

}  // namespace

bool capsule_sandwich(const Shape& a, const Shape& b, bool signed_distance, DistanceResult& out) {
  Axial A, B;  // cylinders and capsules (not elliptical cylinders)
  if (std::holds_alternative<EllipticalCylinder>(a.geometry) || std::holds_alternative<EllipticalCylinder>(b.geometry) ||
      !axial_of(a, A) || !axial_of(b, B) || (A.capsule && B.capsule))
    return false;
  Eigen::Vector3d pa, pb;
  const double c = segment_segment(A.c - A.half * A.a, A.c + A.half * A.a, B.c - B.half * B.a,
                                   B.c + B.half * B.a, &pa, &pb);
  const double rr = A.rx + B.rx;
  const bool separated = c > rr;
  if (!separated && !signed_distance) return false;
  if (!on_side(A, A.a.dot(pa - A.c), separated) || !on_side(B, B.a.dot(pb - B.c), separated))
    return false;
  Eigen::Vector3d n;
  const Eigen::Vector3d m = A.a.cross(B.a);
  const double mn = m.norm();
  // Nearly parallel axes: segment_segment takes them as parallel (the middle of the overlap), up
  // to ~sin(angle) x length from the true closest pair; that is below 1e-12 m for sin <= 1e-12, and
  // its crossing-lines solve is accurate for sin >= 1e-5. In between GJK/EPA decide.
  if (mn > kParallel && mn < kCrossing) return false;
  // Two cylinders' closest points are inside both segments, so pb - pa is along the common
  // perpendicular (the better conditioned of the two); a capsule's may be its core's end.
  if (mn >= kCrossing && (A.capsule == B.capsule || c <= 1e-9)) {
    n = m / mn;
    if (n.dot(pb - pa) < 0) n = -n;
  } else if (c > 1e-9) {
    n = (pb - pa) / c;
  } else {  // parallel axes through each other: no unique direction, GJK/EPA decides
    return false;
  }
  out = DistanceResult{};
  out.distance = c - rr;
  out.normal = n;
  out.point_a = pa + A.rx * n;
  out.point_b = pb - B.rx * n;
  return true;
}

}  // namespace posture::detail
