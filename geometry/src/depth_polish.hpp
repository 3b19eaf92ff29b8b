#pragma once
// Polish of a penetration normal for pairs of axial shapes (cylinder, elliptical cylinder,
// capsule): the depth is min over unit n of h(n) = h_A(n) + h_B(-n), the support function of
// A - B. Internal to geometry (used by distance.cpp after a loosely certified EPA).
//
// For these shapes h is a sum of norms, h_X(n) = c·n + |M n| + half |a·n|, smooth except where
// n is perpendicular to an axis (the side's support set is a segment) or, for flat ends, along it
// (the cap's is a disc). The minimiser is therefore on one of three kinds of set, each searched
// from EPA's normal:
// - a cap normal ±a (a point: h evaluated there);
// - the great circle perpendicular to an axis (a side against the other's rim or round side):
//   Newton in the circle's angle, the first derivative exact from the support point (s·dn/dθ,
//   which does not depend on which point of the side's segment the support map returns), the
//   second by central differences;
// - the open sphere (rim against rim): Newton in the tangent plane, the gradient the support
//   point's tangential part, the Hessian by central differences minus h I (the sphere's
//   curvature).
// Every h(n) is an upper bound on the depth (moving b by h(n) along n separates the pair), so the
// smallest found never makes the answer worse than EPA's; EPA's nearest face stays the certified
// lower bound.
#include <Eigen/Geometry>
#include <cmath>

#include "convex_solver.hpp"
#include "sphere_newton.hpp"
#include "straight_sides.hpp"

namespace posture::detail {

/// An axial shape's axis (world, unit) and whether its ends are flat.
struct PolishAxis {
  Eigen::Vector3d axis;
  bool flat = true;
};

inline constexpr double kPolishNearCircle = 0.05;  // |n0·axis| below which the circle is searched

struct PolishResult {
  double depth = 1e300;  // the smallest h(n) found (an upper bound on the depth)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  // Witnesses, a - b = depth normal: the support point of the shape whose support set in the
  // normal is a single point, and the other placed at depth along the normal from it; for two
  // sides (the normal perpendicular to both axes), where the side lines cross along it. The
  // caller checks that they are on the surfaces (they are not where neither set is a point).
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double start = 1e300;  // h(n0), the upper bound at the start normal
  int evaluations = 0;  // support-map calls
};

namespace polish_detail {

// h(n) and the support point s(n) of A - B.
template <class SA, class SB>
double h(const SA& sa, const SB& sb, const Eigen::Vector3d& n, Eigen::Vector3d& s, int& evaluations) {
  ++evaluations;
  s = support_md(sa, sb, n).w;
  return n.dot(s);
}

// h of general support maps for sphere_newton.hpp: second derivatives by central differences of
// the support point, Newton stopped at a tangential gradient of 1e-13, at most 8 sphere steps, a
// decrease of at most 1e-16 ends the search.
template <class SA, class SB>
struct SupportModel {
  struct Point {
    double f = 0.0;
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
  };
  const SA& sa;
  const SB& sb;
  int& evaluations;
  Point eval(const Eigen::Vector3d& n) {
    Point p;
    p.f = h(sa, sb, n, p.s, evaluations);
    return p;
  }
  double value(const Point& p) const { return p.f; }
  Eigen::Vector3d gradient(const Point& p) const { return p.s; }
  bool converged(double gt2, const Point&) const { return std::sqrt(gt2) < 1e-13; }
  Eigen::Matrix2d hessian(const Point& p, const Eigen::Vector3d& n, const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
    const double dt = 1e-5;
    Eigen::Matrix2d H;
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector3d tj = j ? t2 : t1;
      Eigen::Vector3d sp, sm;
      h(sa, sb, (n + dt * tj).normalized(), sp, evaluations);
      h(sa, sb, (n - dt * tj).normalized(), sm, evaluations);
      H(0, j) = t1.dot(sp - sm) / (2 * dt);
      H(1, j) = t2.dot(sp - sm) / (2 * dt);
    }
    return 0.5 * (H + H.transpose()) - p.f * Eigen::Matrix2d::Identity();
  }
  double curvature(const Point&, double t, const Eigen::Vector3d& u, const Eigen::Vector3d& w, const Eigen::Vector3d&) {
    auto slope = [&](double x) {
      Eigen::Vector3d s;
      h(sa, sb, Eigen::Vector3d(std::cos(x) * u + std::sin(x) * w), s, evaluations);
      return s.dot(Eigen::Vector3d(-std::sin(x) * u + std::cos(x) * w));
    };
    const double dt = 1e-6;
    return (slope(t + dt) - slope(t - dt)) / (2 * dt);
  }
  static constexpr sphere_newton::Options options() {
    sphere_newton::Options o;
    o.sphere_iterations = 8;
    o.circle_fallback = 1e-3;
    o.min_gain = 1e-16;
    o.ldlt = true;
    return o;
  }
};

// Newton along the great circle perpendicular to `axis`, from the projection of n0.
template <class SA, class SB>
double on_circle(const SA& sa, const SB& sb, const Eigen::Vector3d& axis, const Eigen::Vector3d& n0,
                 Eigen::Vector3d& out, int& evaluations) {
  SupportModel<SA, SB> model{sa, sb, evaluations};
  typename SupportModel<SA, SB>::Point v;
  if (!sphere_newton::on_circle(model, axis, n0, out, v, model.options())) return 1e300;
  return v.f;
}

// Newton on the sphere from n0, where h is f0 with support point s0.
template <class SA, class SB>
double on_sphere(const SA& sa, const SB& sb, const Eigen::Vector3d& n0, double f0, const Eigen::Vector3d& s0,
                 Eigen::Vector3d& out, int& evaluations) {
  SupportModel<SA, SB> model{sa, sb, evaluations};
  typename SupportModel<SA, SB>::Point v{f0, s0};
  out = n0;
  sphere_newton::on_sphere(model, out, v, model.options());
  return v.f;
}

}  // namespace polish_detail

/// The smallest h found from EPA's normal n0 over the cap normals, the circles perpendicular to
/// the axes and the open sphere.
template <class SA, class SB>
PolishResult polish_depth(const SA& sa, const SB& sb, const PolishAxis& A, const PolishAxis& B,
                          const Eigen::Vector3d& n0) {
  enum class Witness { FromA, FromB, Crossing };
  PolishResult r;
  Eigen::Vector3d s, n, s0;
  r.start = polish_detail::h(sa, sb, n0, s0, r.evaluations);
  Witness witness = Witness::FromA;
  auto consider = [&](double value, const Eigen::Vector3d& m, Witness w) {
    if (value < r.depth) {
      r.depth = value;
      r.normal = m;
      witness = w;
    }
  };
  // Caps: A's cap in n has a disc of support points, so B's point is the witness (and the other way).
  if (A.flat) {
    const Eigen::Vector3d m = A.axis.dot(n0) >= 0 ? A.axis : Eigen::Vector3d(-A.axis);
    consider(polish_detail::h(sa, sb, m, s, r.evaluations), m, Witness::FromB);
  }
  if (B.flat) {
    const Eigen::Vector3d m = B.axis.dot(n0) >= 0 ? B.axis : Eigen::Vector3d(-B.axis);
    consider(polish_detail::h(sa, sb, m, s, r.evaluations), m, Witness::FromA);
  }
  // Two sides: the normal perpendicular to both axes.
  if (const Eigen::Vector3d c = A.axis.cross(B.axis); c.norm() > 1e-5) {
    const Eigen::Vector3d m = c.dot(n0) >= 0 ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d(-c.normalized());
    consider(polish_detail::h(sa, sb, m, s, r.evaluations), m, Witness::Crossing);
  }
  // EPA's normal is within ~1e-3 rad of the minimiser: a circle is searched when it is near it,
  // the open sphere when no circle is.
  bool circle = false;
  if (std::abs(A.axis.dot(n0)) < kPolishNearCircle) {
    circle = true;
    consider(polish_detail::on_circle(sa, sb, A.axis, n0, n, r.evaluations), n, Witness::FromB);
  }
  if (std::abs(B.axis.dot(n0)) < kPolishNearCircle) {
    circle = true;
    consider(polish_detail::on_circle(sa, sb, B.axis, n0, n, r.evaluations), n, Witness::FromA);
  }
  if (!circle) consider(polish_detail::on_sphere(sa, sb, n0, r.start, s0, n, r.evaluations), n, Witness::FromA);
  if (witness == Witness::FromA) {
    r.a = sa(r.normal);
    r.b = r.a - r.depth * r.normal;
  } else if (witness == Witness::FromB) {
    r.b = sb(-r.normal);
    r.a = r.b + r.depth * r.normal;
  } else {  // side lines pa + t A.axis and pb + u B.axis, crossing where their difference is along n
    const Eigen::Vector3d pa = sa(r.normal), pb = sb(-r.normal);
    const double k = A.axis.dot(B.axis);
    double t, u;
    side_line_crossing(pa - pb, A.axis, B.axis, 1.0 - k * k, t, u);
    r.a = pa + t * A.axis;
    r.b = pb + u * B.axis;
  }
  r.evaluations += 2;
  return r;
}

}  // namespace posture::detail
