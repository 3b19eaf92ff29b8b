// Cylinder / capsule side contacts in closed form (see capsule_sandwich.hpp for the argument).
#include "capsule_sandwich.hpp"

#include <cmath>

#include "side_contact_limits.hpp"

namespace posture::detail {

namespace {

struct Axial {
  Eigen::Vector3d centre, axis;  // world; axis unit
  double half = 0.0, radius = 0.0;
  bool flat = false;  // a cylinder (flat ends); false: a capsule
};

bool axial_of(const Shape& s, Axial& x) {
  if (const auto* c = std::get_if<Cylinder>(&s.geometry)) {
    x.half = 0.5 * c->length;
    x.radius = c->radius;
    x.flat = true;
  } else if (const auto* p = std::get_if<Capsule>(&s.geometry)) {
    x.half = 0.5 * p->length;
    x.radius = p->radius;
    x.flat = false;
  } else {
    return false;
  }
  x.centre = s.pose.translation();
  x.axis = s.pose.linear().col(2);
  return true;
}

constexpr double kParallel = 1e-12;  // sin of the angle between the axes below which they are parallel

// Whether the closest axis point at axial offset z is where the argument needs it: inside the
// segment (separated) or on the inner capsule's core (overlapping). A capsule needs nothing.
bool on_side(const Axial& x, double z, bool separated) {
  if (!x.flat) return true;
  const double limit = separated ? x.half : x.half - x.radius;
  return std::abs(z) < limit - kMargin;
}

}  // namespace

bool capsule_sandwich(const Shape& a, const Shape& b, bool signed_distance, DistanceResult& out) {
  Axial A, B;
  if (!axial_of(a, A) || !axial_of(b, B) || (!A.flat && !B.flat)) return false;
  Eigen::Vector3d pa, pb;
  const double c = segment_segment(A.centre - A.half * A.axis, A.centre + A.half * A.axis, B.centre - B.half * B.axis,
                                   B.centre + B.half * B.axis, &pa, &pb);
  const double rr = A.radius + B.radius;
  const bool separated = c > rr;
  if (!separated && !signed_distance) return false;
  if (!on_side(A, A.axis.dot(pa - A.centre), separated) || !on_side(B, B.axis.dot(pb - B.centre), separated))
    return false;
  Eigen::Vector3d n;
  const Eigen::Vector3d m = A.axis.cross(B.axis);
  const double mn = m.norm();
  // Nearly parallel axes: segment_segment takes them as parallel (the middle of the overlap), up
  // to ~sin(angle) x length from the true closest pair; that is below 1e-12 m for sin <= 1e-12, and
  // its crossing-lines solve is accurate for sin >= 1e-5. In between GJK/EPA decide.
  if (mn > kParallel && mn < kCrossing) return false;
  // Two cylinders' closest points are inside both segments, so pb - pa is along the common
  // perpendicular (the better conditioned of the two); a capsule's may be its core's end.
  if (mn >= kCrossing && (A.flat == B.flat || c <= 1e-9)) {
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
  out.point_a = pa + A.radius * n;
  out.point_b = pb - B.radius * n;
  return true;
}

}  // namespace posture::detail
