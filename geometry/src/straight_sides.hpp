#pragma once
// Elliptical (and circular) cylinder pairs meeting along their straight sides, axes crossing:
// exact or certified without GJK/EPA. Internal to geometry.
#include "posture/distance.hpp"

namespace posture::detail {

/// For n perpendicular to both axes, each shape's support set in n is a segment of its side (a
/// line along its axis through the ellipse's support point); across n the two lines cross at
/// one point of each, pa and pb, with pa - pb = h(n) n, h(n) = h_A(n) + h_B(-n) the support
/// function of A - B. When both crossing points lie inside their segments (1e-9 m from the ends):
/// - separated (h(n) < 0 for one of ±n): -h(n) is a lower bound on the distance (a separating
///   plane) and |pa - pb| realises it, so the distance is exactly -h(n);
/// - overlapping: U = min over ±n of h(n) is an upper bound on the depth, and for any point c,
///   depth >= depth of c in A + depth of c in B (two balls about c, one inside each shape, need
///   that much translation to part). Tried at c on the segment [pb, pa]; when the bound is within
///   `tolerance` of U, the depth is U (certified to `tolerance`).
/// Returns false otherwise (rims, caps, axes with sine < 1e-5, a certificate that does not close,
/// an overlap without signed_distance); the caller then uses GJK/EPA.
bool straight_sides(const Shape& a, const Shape& b, bool signed_distance, double tolerance, DistanceResult& out);

/// Where the lines pa + t A and pb + u B (unit axes A, B, w = pa - pb) cross along their common
/// normal: w + t A - u B is perpendicular to both axes. `den` is 1 - (A·B)², which is |A×B|²
/// (callers pass whichever they have).
inline void side_line_crossing(const Eigen::Vector3d& w, const Eigen::Vector3d& A, const Eigen::Vector3d& B,
                               double den, double& t, double& u) {
  const double k = A.dot(B), wa = w.dot(A), wb = w.dot(B);
  t = (k * wb - wa) / den;
  u = k * t + wb;
}

}  // namespace posture::detail
