// Elliptical cylinder side-to-side contacts (see straight_sides.hpp for the argument).
#include "straight_sides.hpp"

#include <cmath>

#include "axial_support.hpp"
#include "posture/support.hpp"
#include "side_contact_limits.hpp"

namespace posture::detail {

namespace {

// Offset of the cross-section's support point in direction n (perpendicular to the axis), and
// the support value of the ellipse, n·offset.
Eigen::Vector3d ellipse_offset(const Axial& s, const Eigen::Vector3d& n, double& value) {
  const Eigen::Vector2d e = ellipse_support(s.rx, s.ry, s.x.dot(n), s.y.dot(n), &value);
  return e.x() * s.x + e.y() * s.y;
}

}  // namespace

bool straight_sides(const Shape& a, const Shape& b, bool signed_distance, double tolerance, DistanceResult& out) {
  // Two circular cylinders: their side lines in n (below) are the axes moved along n, so they
  // cross where the axes' common perpendicular meets them; outside either segment this fails
  // below, and apart with both inside, capsule_sandwich (tried first) has answered.
  if (const auto *ca = std::get_if<Cylinder>(&a.geometry), *cb = std::get_if<Cylinder>(&b.geometry); ca && cb) {
    const Eigen::Vector3d za = a.pose.linear().col(2), zb = b.pose.linear().col(2), m = za.cross(zb);
    const double mn = m.norm();
    if (!(mn >= kCrossing)) return false;
    const Eigen::Vector3d w = a.pose.translation() - b.pose.translation();
    double t, u;
    side_line_crossing(w, za, zb, mn * mn, t, u);
    if (!(std::abs(t) < 0.5 * ca->length - kMargin) || !(std::abs(u) < 0.5 * cb->length - kMargin) ||
        std::abs(w.dot(m)) > (ca->radius + cb->radius) * mn)
      return false;
  }
  Axial A, B;  // cylinders and elliptical cylinders (flat ends)
  if (!axial_of(a, A) || !axial_of(b, B) || A.capsule || B.capsule) return false;
  const Eigen::Vector3d m = A.a.cross(B.a);
  const double mn = m.norm();
  if (mn < kCrossing) return false;
  Eigen::Vector3d n = m / mn;
  double ea, eb;
  Eigen::Vector3d oa = ellipse_offset(A, n, ea), ob = ellipse_offset(B, n, eb);
  double h = (A.c - B.c).dot(n) + ea + eb;  // h_A(n) + h_B(-n)
  const double h_other = -(A.c - B.c).dot(n) + ea + eb;  // the same at -n (ellipses are symmetric)
  if (h_other < h) {
    n = -n;
    oa = -oa;
    ob = -ob;
    h = h_other;
  }
  if (h >= 0 && !signed_distance) return false;
  // The side lines A.c + oa + t A.a and B.c - ob + u B.a cross (along n) where
  // w + t A.a - u B.a is parallel to n.
  const Eigen::Vector3d w = (A.c + oa) - (B.c - ob);
  double t, u;
  side_line_crossing(w, A.a, B.a, mn * mn, t, u);
  if (!(std::abs(t) < A.half - kMargin) || !(std::abs(u) < B.half - kMargin)) return false;
  const Eigen::Vector3d pa = A.c + oa + t * A.a, pb = B.c - ob + u * B.a;
  if (h >= 0) {  // overlapping: certify U = h with two balls about a point between the witnesses
    double lower = -1e300;
    for (const double f : {0.5, 0.0, 1.0, 0.25, 0.75}) {
      const Eigen::Vector3d c = pb + f * (pa - pb);
      lower = std::max(lower, -point_distance(a, c) - point_distance(b, c));
      if (h - lower <= tolerance) break;
    }
    if (h - lower > tolerance) return false;
  }
  out = DistanceResult{};
  out.distance = -h;
  out.normal = n;  // separated: from a to b; overlapping: moving b by h along it separates
  out.point_a = pa;
  out.point_b = pb;
  return true;
}

}  // namespace posture::detail
