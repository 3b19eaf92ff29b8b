#pragma once
// Random pairs of axial shapes meeting side to side (their axes' common perpendicular given), with
// near-degenerate cases, and the oracles the side-contact tests share: the general solvers
// (closed_forms = false), bisection on the overlap test, FCL.
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"

#ifdef POSTURE_WITH_FCL
#include "posture/fcl_geometry.hpp"
#endif

namespace posture::test {

struct Case {
  Shape a, b;
};

inline Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& v) {
  return v.cross(std::abs(v.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).normalized();
}

inline Pose axis_pose(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis) {
  Pose p = Pose::Identity();
  const Eigen::Vector3d x = any_perpendicular(axis);
  p.linear().col(0) = x;
  p.linear().col(1) = axis.cross(x);
  p.linear().col(2) = axis;
  p.translation() = centre;
  return p;
}

// a: cylinder; b: cylinder or capsule. Closest axis points at axial offsets za, zb (some near a
// rim or the inner core's end), axes at angle `tilt` about their common perpendicular n.
inline Case side_case(std::mt19937& rng, bool b_capsule) {
  std::uniform_real_distribution<double> u(0.0, 1.0), r(0.05, 0.3), l(0.1, 1.0);
  const double ra = r(rng), la = l(rng), rb = r(rng), lb = l(rng);
  const double ha = 0.5 * la, hb = 0.5 * lb;
  const Eigen::Vector3d aa = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
  const Eigen::Vector3d ca(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  Eigen::Vector3d n = any_perpendicular(aa);
  n = Eigen::AngleAxisd(2 * M_PI * u(rng), aa) * n;
  static const double tilts[] = {0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3};
  const double tilt = u(rng) < 0.3 ? tilts[int(u(rng) * 6) % 6] : M_PI * u(rng);
  const Eigen::Vector3d ab = Eigen::AngleAxisd(tilt, n) * aa;
  const double gap = (u(rng) < 0.5 ? -0.9 * u(rng) : 0.3 * u(rng)) * (ra + rb);
  // Axial offsets: uniform, or a hair either side of the rim / of the inner core's end.
  auto offset = [&](double h, double radius) {
    const double p = u(rng);
    if (p < 0.6) return (2 * u(rng) - 1) * h;
    static const double hairs[] = {-1e-6, -1e-8, -1e-10, 0.0, 1e-10, 1e-8, 1e-6};
    const double end = p < 0.8 ? h : h - radius;
    return (u(rng) < 0.5 ? -1 : 1) * (end + hairs[int(u(rng) * 7) % 7]);
  };
  const double za = std::clamp(offset(ha, ra), -ha, ha), zb = std::clamp(offset(hb, rb), -hb, hb);
  const Eigen::Vector3d pa = ca + za * aa, pb = pa + (ra + rb + gap) * n;
  Case c;
  c.a = Shape{Cylinder{ra, la}, axis_pose(ca, aa)};
  c.b = Shape{b_capsule ? ShapeGeometry(Capsule{rb, lb}) : ShapeGeometry(Cylinder{rb, lb}), axis_pose(pb - zb * ab, ab)};
  return c;
}

inline DistanceRequest general() {
  DistanceRequest r;
  r.closed_forms = false;
  return r;
}

// Shortest translation of b along u that separates the pair, by bisection on the overlap test.
inline double separating(const Shape& a, const Shape& b, const Eigen::Vector3d& u, double range = 2.0) {
  DistanceRequest overlap_only = general();
  overlap_only.signed_distance = false;
  double lo = 0, hi = range;
  for (int k = 0; k < 48; ++k) {
    const double mid = 0.5 * (lo + hi);
    Shape m = b;
    m.pose.translation() += mid * u;
    (distance(a, m, overlap_only).distance > 0 ? hi : lo) = mid;
  }
  return hi;
}

#ifdef POSTURE_WITH_FCL
// FCL's distance (its signed distance, by libccd's EPA, when asked).
inline double fcl_distance(const Shape& a, const Shape& b, bool signed_distance = false) {
  fcl::CollisionObjectd oa(to_fcl(a.geometry), a.pose), ob(to_fcl(b.geometry), b.pose);
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  req.enable_signed_distance = signed_distance;
  req.gjk_solver_type = signed_distance ? fcl::GST_LIBCCD : fcl::GST_INDEP;
  req.distance_tolerance = 1e-12;
  fcl::DistanceResultd res;
  fcl::distance(&oa, &ob, req, res);
  return res.min_distance;
}
#endif


// a: elliptical cylinder; b: elliptical cylinder (or a circular one). Their side lines (the
// support sets along n, perpendicular to both axes) cross at axial offsets za, zb (some a hair
// from an end), pa - pb = depth n (depth < 0: apart), axes at angle `tilt` about n.
inline Case elliptical_side_case(std::mt19937& rng, bool b_circular) {
  std::uniform_real_distribution<double> u(0.0, 1.0), r(0.05, 0.3), l(0.1, 1.0);
  const double rxa = r(rng), rya = rxa * (0.3 + 0.7 * u(rng)), la = l(rng);
  const double rxb = r(rng), ryb = b_circular ? rxb : rxb * (0.3 + 0.7 * u(rng)), lb = l(rng);
  const Eigen::Vector3d aa = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
  const Eigen::Vector3d ca(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  Pose pa_pose = axis_pose(ca, aa);
  pa_pose.linear() = pa_pose.linear() * Eigen::AngleAxisd(2 * M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d n = Eigen::AngleAxisd(2 * M_PI * u(rng), aa) * any_perpendicular(aa);
  static const double tilts[] = {1e-5, 1e-4, 1e-3, 1e-2};
  const double tilt = u(rng) < 0.3 ? tilts[int(u(rng) * 4) % 4] : M_PI * u(rng);
  const Eigen::Vector3d ab = Eigen::AngleAxisd(tilt, n) * aa;
  Pose pb_pose = axis_pose(Eigen::Vector3d::Zero(), ab);
  pb_pose.linear() = pb_pose.linear() * Eigen::AngleAxisd(2 * M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Support offsets of the cross-sections along n (A) and -n (B).
  auto offset = [](const Pose& p, double rx, double ry, const Eigen::Vector3d& d) {
    const double ux = rx * p.linear().col(0).dot(d), uy = ry * p.linear().col(1).dot(d);
    const double v = std::hypot(ux, uy);
    return Eigen::Vector3d((rx * ux / v) * p.linear().col(0) + (ry * uy / v) * p.linear().col(1));
  };
  auto axial = [&](double h) {
    if (u(rng) < 0.7) return (2 * u(rng) - 1) * h;
    static const double hairs[] = {-1e-6, -1e-8, -1e-10, 0.0, 1e-10, 1e-8, 1e-6};
    return std::clamp((u(rng) < 0.5 ? -1 : 1) * (h + hairs[int(u(rng) * 7) % 7]), -h, h);
  };
  const double depth = u(rng) < 0.5 ? 0.5 * u(rng) * std::min(rya, ryb) : -0.3 * u(rng);
  const Eigen::Vector3d side_a = ca + offset(pa_pose, rxa, rya, n) + axial(0.5 * la) * aa;
  const Eigen::Vector3d side_b = side_a - depth * n;
  pb_pose.translation() = side_b - offset(pb_pose, rxb, ryb, -n) - axial(0.5 * lb) * ab;
  Case c;
  c.a = Shape{EllipticalCylinder{rxa, rya, la}, pa_pose};
  c.b = Shape{b_circular ? ShapeGeometry(Cylinder{rxb, lb}) : ShapeGeometry(EllipticalCylinder{rxb, ryb, lb}), pb_pose};
  return c;
}

// A closed form's answer: witnesses on the surfaces, as far apart as reported, along the unit
// normal; overlapping, moving b along it by the depth - 1e-5 still overlaps and by + 1e-5 parts
// them (GJK's own overlap test is off by up to ~1e-6 for nearly parallel sides in contact).
inline void expect_consistent_answer(const Case& c, const DistanceResult& r) {
  EXPECT_NEAR(point_distance(c.a, r.point_a), 0.0, 1e-12);
  EXPECT_NEAR(point_distance(c.b, r.point_b), 0.0, 1e-12);
  EXPECT_NEAR((r.point_b - r.point_a).norm(), std::abs(r.distance), 1e-10);
  EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
  EXPECT_NEAR((r.point_b - r.point_a).dot(r.normal), r.distance, 1e-10);
  if (r.distance < 0) {
    Shape m = c.b;
    m.pose.translation() += (-r.distance - 1e-5) * r.normal;
    EXPECT_LE(distance(c.a, m, general()).distance, 0.0);
    m.pose.translation() += 2e-5 * r.normal;
    EXPECT_GT(distance(c.a, m, general()).distance, 0.0);
  }
}

// 300 overlapping pairs (at least 1 mm deep) from `draw` that a closed form answered: the depth is
// the shortest separating translation, along the normal and no shorter along 10 random directions.
// (The oracle's overlap test is GJK's, near contact good to ~1e-7 on nearly parallel sides: 1e-6.)
template <class Draw>
void expect_depth_is_shortest_translation(std::mt19937& rng, Draw draw) {
  std::normal_distribution<double> g(0.0, 1.0);
  int tested = 0;
  for (int i = 0; tested < 300 && i < 5000; ++i) {
    const Case c = draw(i);
    const DistanceResult r = distance(c.a, c.b);
    if (r.iterations != 0 || r.distance > -1e-3) continue;
    ++tested;
    EXPECT_NEAR(separating(c.a, c.b, r.normal), -r.distance, 1e-6);
    for (int k = 0; k < 10; ++k)
      EXPECT_GE(separating(c.a, c.b, Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized()), -r.distance - 1e-6);
  }
  EXPECT_EQ(tested, 300);
}

}  // namespace posture::test
