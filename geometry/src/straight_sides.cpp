// Elliptical cylinder side-to-side contacts (see straight_sides.hpp for the argument).
#include "straight_sides.hpp"

#include <cmath>

#include "posture/support.hpp"
#include "side_contact_limits.hpp"

namespace posture::detail {

namespace {

struct Side {
  Eigen::Vector3d centre, x, y, axis;  // world; local X, Y (the radii's directions) and Z
  double rx = 0.0, ry = 0.0, half = 0.0;
};

bool side_of(const Shape& s, Side& out) {
  if (const auto* c = std::get_if<Cylinder>(&s.geometry)) {
    out.rx = out.ry = c->radius;
    out.half = 0.5 * c->length;
  } else if (const auto* e = std::get_if<EllipticalCylinder>(&s.geometry)) {
    out.rx = e->radius_x;
    out.ry = e->radius_y;
    out.half = 0.5 * e->length;
  } else {
    return false;
  }
  out.centre = s.pose.translation();
  out.x = s.pose.linear().col(0);
  out.y = s.pose.linear().col(1);
  out.axis = s.pose.linear().col(2);
  return true;
}

// Offset of the cross-section's support point in direction n (perpendicular to the axis), and
// the support value of the ellipse, n·offset.
Eigen::Vector3d ellipse_offset(const Side& s, const Eigen::Vector3d& n, double& value) {
  const Eigen::Vector2d e = ellipse_support(s.rx, s.ry, s.x.dot(n), s.y.dot(n), &value);
  return e.x() * s.x + e.y() * s.y;
}

}  // namespace

bool straight_sides(const Shape& a, const Shape& b, bool signed_distance, double tolerance, DistanceResult& out) {
  Side A, B;
  if (!side_of(a, A) || !side_of(b, B)) return false;
  const Eigen::Vector3d m = A.axis.cross(B.axis);
  const double mn = m.norm();
  if (mn < kCrossing) return false;
  Eigen::Vector3d n = m / mn;
  double ea, eb;
  Eigen::Vector3d oa = ellipse_offset(A, n, ea), ob = ellipse_offset(B, n, eb);
  double h = (A.centre - B.centre).dot(n) + ea + eb;  // h_A(n) + h_B(-n)
  const double h_other = -(A.centre - B.centre).dot(n) + ea + eb;  // the same at -n (ellipses are symmetric)
  if (h_other < h) {
    n = -n;
    oa = -oa;
    ob = -ob;
    h = h_other;
  }
  if (h >= 0 && !signed_distance) return false;
  // The side lines A.centre + oa + t A.axis and B.centre - ob + u B.axis cross (along n) where
  // w + t A.axis - u B.axis is parallel to n.
  const Eigen::Vector3d w = (A.centre + oa) - (B.centre - ob);
  double t, u;
  side_line_crossing(w, A.axis, B.axis, mn * mn, t, u);
  if (!(std::abs(t) < A.half - kMargin) || !(std::abs(u) < B.half - kMargin)) return false;
  const Eigen::Vector3d pa = A.centre + oa + t * A.axis, pb = B.centre - ob + u * B.axis;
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
