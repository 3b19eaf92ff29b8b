#pragma once
// Separated pairs of axial shapes (cylinder, elliptical cylinder, capsule): the distance from
// GJK's loosely converged normal, polished by Newton on the closed-form support function and
// certified from both sides. Internal to geometry (used by distance.cpp).
//
// For separated convex A and B the distance is max over unit n of -h(n), h(n) = h_A(n) + h_B(-n)
// (axial_support.hpp). Any n gives the lower bound L(n) = -h(n) (the planes n·x = h_A(n) and
// n·x = -h_B(-n) part the shapes) and any points pa of A and pb of B the upper bound |pa - pb|;
// an answer is taken only when the two are within `tolerance`, so it is exact to it, with the
// witnesses on the surfaces. The minimiser of h is where the contact is:
// - a rim or a capsule's round end on both shapes: h is smooth there, Newton on the sphere;
// - a side (a·n = 0; its support set is a segment of the side line): Newton on the great circle
//   perpendicular to that axis, the side's witness the point of its segment nearest the other's;
// - a flat end (n = ±a; a disc): the other's support point, projected on the disc.
// - two sides (n perpendicular to both axes): where the side lines cross along n.
// Near the minimiser U - L is second
// order in the angle error (|∇h tangential|² / (2 distance)), so Newton needs few steps.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "axial_support.hpp"
#include "posture/distance.hpp"
#include "side_contact_limits.hpp"
#include "sphere_newton.hpp"
#include "straight_sides.hpp"

namespace posture::detail {

struct SeparationPolish {
  double distance = 0.0;  // |a - b|, within `tolerance` of the exact distance
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // the certifying normal n (a to b): -h(n) >= distance - tolerance
  int evaluations = 0;  // evaluations of h
};

inline constexpr double kNearSide = 0.05;  // |n·axis| below which a side is tried
inline constexpr double kNearCap = 0.95;   // |n·axis| above which a flat end is tried

namespace separation_detail {

enum class Contact { Smooth, SideA, SideB, CapA, CapB, Sides };

constexpr double kNearlyParallelSides = 1e-3;  // |axis·n| of both shapes below which a side's witness is projected

// Where Newton's tangential gradient g_t is small enough for the certificate: U - L is about
// |g_t|² / (2 |g|); asked to be 1e-3 of the tolerance.
inline bool converged(double gt2, double g, double tolerance) { return gt2 <= 2e-3 * tolerance * g; }

// A point of the cap (flat end at axial offset `end`) of X nearest to the point p projected on it:
// the projection, pulled radially onto the ellipse when outside it.
inline Eigen::Vector3d on_cap(const Axial& X, const Eigen::Vector3d& p, double end) {
  const Eigen::Vector3d d = p - X.c;
  const double px = X.x.dot(d), py = X.y.dot(d);
  const double e = px * px / X.rx2 + py * py / X.ry2;
  const double s = e > 1.0 ? 1.0 / std::sqrt(e) : 1.0;
  return X.c + (s * px) * X.x + (s * py) * X.y + end * X.a;
}

// The point of X's side line (through base, along the axis) nearest to p, within the segment.
inline Eigen::Vector3d on_side(const Axial& X, const Eigen::Vector3d& base, const Eigen::Vector3d& p) {
  return base + std::clamp(X.a.dot(p - base), -X.half, X.half) * X.a;
}

// The two-sided certificate at n for the contact type: witnesses on the shapes, |pa - pb| - L(n).
// `v` is h's evaluation at n.
inline bool certify(const Axial& A, const Axial& B, const Eigen::Vector3d& n, const AxialPairValue& v, Contact type,
                    double tolerance, SeparationPolish& out) {
  const double lower = -v.h;
  if (!(lower > 0)) return false;
  Eigen::Vector3d pa = v.pa, pb = v.pb;
  const Eigen::Vector3d &ba = v.ba, &bb = v.bb;  // the side lines' base points
  // Nearly parallel sides (the other axis nearly perpendicular to n too): its support point is an
  // arbitrary end of its segment, so the witnesses are projected on each other's segment in turn.
  const bool parallel = std::abs(A.a.dot(n)) < kNearlyParallelSides && std::abs(B.a.dot(n)) < kNearlyParallelSides;
  switch (type) {
    case Contact::Smooth: break;
    case Contact::SideA:
      pa = on_side(A, ba, pb);
      if (parallel) {
        pb = on_side(B, bb, pa);
        pa = on_side(A, ba, pb);
      }
      break;
    case Contact::SideB:
      pb = on_side(B, bb, pa);
      if (parallel) {
        pa = on_side(A, ba, pb);
        pb = on_side(B, bb, pa);
      }
      break;
    case Contact::CapA: pa = on_cap(A, pb, sign_of(A.a.dot(n)) * A.half); break;
    case Contact::CapB: pb = on_cap(B, pa, -sign_of(B.a.dot(n)) * B.half); break;
    case Contact::Sides: {  // where the two side lines cross along n, within both segments
      const double k = A.a.dot(B.a);
      double t, u;
      side_line_crossing(ba - bb, A.a, B.a, 1.0 - k * k, t, u);
      pa = ba + std::clamp(t, -A.half, A.half) * A.a;
      pb = bb + std::clamp(u, -B.half, B.half) * B.a;
      break;
    }
  }
  const double upper = (pa - pb).norm();
  if (!(upper - lower <= tolerance)) return false;
  out.distance = upper;
  out.a = pa;
  out.b = pb;
  out.normal = n;
  return true;
}

inline bool certify(const Axial& A, const Axial& B, const Eigen::Vector3d& n, Contact type, double tolerance,
                    SeparationPolish& out) {
  ++out.evaluations;
  return certify(A, B, n, axial_pair_value(A, B, n), type, tolerance, out);
}

// The flat end of X (not a capsule) facing Y's centre, outward normal e = ±X's axis (a separating
// end plane has Y's centre beyond it): Y's support point against e, projected on the end (pulled
// onto its ellipse when outside, as on_cap does), certified as certify does: the plane's gap is
// the lower bound, the two points' distance the upper. `x_is_a`: X is A (then n = e) or B (n = -e).
inline bool end_contact(const Axial& X, const Axial& Y, bool x_is_a, double tolerance, SeparationPolish& out) {
  ++out.evaluations;
  const double s = sign_of(X.a.dot(Y.c - X.c));
  const Eigen::Vector3d e = s * X.a;
  // Y's support value against e is at least its half length's share (its centre's cross-section
  // holds the centre): the gap can be no larger than this.
  if (!(e.dot(Y.c - X.c) - X.half - Y.half * std::abs(Y.a.dot(e)) > 0)) return false;
  Eigen::Vector3d q;
  const double m = Y.cross_section(e, q);
  const Eigen::Vector3d py = (m > 1e-300 ? Eigen::Vector3d(Y.c - q / m) : Y.c) + (-sign_of(Y.a.dot(e)) * Y.half) * Y.a;
  const double lower = e.dot(py - X.c) - X.half;
  if (!(lower > 0)) return false;
  const Eigen::Vector3d px = on_cap(X, py, s * X.half);
  const double upper = (px - py).norm();
  if (!(upper - lower <= tolerance)) return false;
  out.distance = upper;
  out.a = x_is_a ? px : py;
  out.b = x_is_a ? py : px;
  out.normal = x_is_a ? e : Eigen::Vector3d(-e);
  return true;
}

// The closed-form support function of the pair for sphere_newton.hpp: Hessians exact, Newton
// stopped where the certificate can close (see converged), steps at most 0.3 rad.
struct AxialModel {
  using Point = AxialPairValue;
  const Axial &A, &B;
  double tolerance;
  int& evaluations;
  Point eval(const Eigen::Vector3d& n) {
    ++evaluations;
    return axial_pair_value(A, B, n);
  }
  double value(const Point& v) const { return v.h; }
  Eigen::Vector3d gradient(const Point& v) const { return v.pa - v.pb; }
  bool converged(double gt2, const Point& v) const { return separation_detail::converged(gt2, (v.pa - v.pb).norm(), tolerance); }
  Eigen::Matrix2d hessian(const Point& v, const Eigen::Vector3d&, const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) const {
    Eigen::Matrix2d H;
    H(0, 0) = axial_pair_hessian(A, B, v, t1, t1) - v.h;
    H(1, 1) = axial_pair_hessian(A, B, v, t2, t2) - v.h;
    H(0, 1) = H(1, 0) = axial_pair_hessian(A, B, v, t1, t2);
    return H;
  }
  double curvature(const Point& v, double, const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d& dn) const {
    return axial_pair_hessian(A, B, v, dn, dn) - v.h;
  }
  static constexpr sphere_newton::Options options() {
    sphere_newton::Options o;
    o.max_step = 0.3;
    return o;
  }
};

// polish_separation_direct's model: the same h, stopped once the certificate can close with
// room (|g| + h <= tolerance / 2 is the smooth contact's certificate itself; the tangential
// gradient's estimate asked to 1/20 of the tolerance) and the 2x2 Hessian from one set of
// projections per shape.
struct DirectModel : AxialModel {
  bool leave_near_sides = false;  // end the sphere's Newton at |axis·n| < kNearSide (a side's kink)
  bool leave(const Eigen::Vector3d& n) const {
    return leave_near_sides && (std::abs(A.a.dot(n)) < kNearSide || std::abs(B.a.dot(n)) < kNearSide);
  }
  bool converged(double gt2, const Point& v) const {
    const double g = (v.pa - v.pb).norm();
    return g + v.h <= 0.5 * tolerance || gt2 <= 0.1 * tolerance * g;
  }
  Eigen::Matrix2d hessian(const Point& v, const Eigen::Vector3d&, const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) const {
    double h11 = -v.h, h22 = -v.h, h12 = 0.0;
    auto add = [&](const Axial& X, double m, const Eigen::Vector3d& q) {
      if (!(m > 1e-300)) return;
      const double q1 = q.dot(t1), q2 = q.dot(t2), im = 1.0 / m, im2 = im * im;
      double f11, f22, f12;
      if (X.capsule) {
        f11 = X.rx2;
        f22 = X.rx2;
        f12 = 0.0;
      } else {
        const double x1 = X.x.dot(t1), x2 = X.x.dot(t2), y1 = X.y.dot(t1), y2 = X.y.dot(t2);
        f11 = X.rx2 * x1 * x1 + X.ry2 * y1 * y1;
        f22 = X.rx2 * x2 * x2 + X.ry2 * y2 * y2;
        f12 = X.rx2 * x1 * x2 + X.ry2 * y1 * y2;
      }
      h11 += (f11 - q1 * q1 * im2) * im;
      h22 += (f22 - q2 * q2 * im2) * im;
      h12 += (f12 - q1 * q2 * im2) * im;
    };
    add(A, v.ma, v.qa);
    add(B, v.mb, v.qb);
    Eigen::Matrix2d H;
    H << h11, h12, h12, h22;
    return H;
  }
};

// Newton on the sphere from n0; returns the last normal.
inline Eigen::Vector3d on_sphere(const Axial& A, const Axial& B, const Eigen::Vector3d& n0, double tolerance,
                                 int& evaluations) {
  AxialModel model{A, B, tolerance, evaluations};
  Eigen::Vector3d n = n0;
  AxialPairValue v = model.eval(n);
  sphere_newton::on_sphere(model, n, v, AxialModel::options());
  return n;
}

// Newton on the great circle perpendicular to `axis` from the projection of n0 on it (n0 itself
// when it is along the axis).
inline Eigen::Vector3d on_circle(const Axial& A, const Axial& B, const Eigen::Vector3d& axis, const Eigen::Vector3d& n0,
                                 double tolerance, int& evaluations) {
  AxialModel model{A, B, tolerance, evaluations};
  Eigen::Vector3d n;
  AxialPairValue v;
  return sphere_newton::on_circle(model, axis, n0, n, v, AxialModel::options()) ? n : n0;
}

}  // namespace separation_detail


/// The certified distance of a separated axial pair from GJK's normal n0 (from a to b); false
/// when no candidate's certificate closes within `tolerance` (the caller goes on with GJK).
inline bool polish_separation(const Axial& A, const Axial& B, const Eigen::Vector3d& n0, double tolerance,
                              SeparationPolish& out) {
  using namespace separation_detail;
  out.evaluations = 0;
  // Flat ends, a point each: the cheapest to try.
  const double ca = A.a.dot(n0), cb = B.a.dot(n0);
  if (!A.capsule && std::abs(ca) > kNearCap && certify(A, B, sign_of(ca) * A.a, Contact::CapA, tolerance, out))
    return true;
  if (!B.capsule && std::abs(cb) > kNearCap && certify(A, B, sign_of(cb) * B.a, Contact::CapB, tolerance, out))
    return true;
  // Two sides (a capsule's against a cylinder's or another capsule's has no closed form ahead):
  // the normal perpendicular to both axes, towards b.
  if (const Eigen::Vector3d m = A.a.cross(B.a);
      std::abs(ca) < kNearSide && std::abs(cb) < kNearSide && m.norm() > kCrossing &&
      certify(A, B, m.dot(n0) >= 0 ? Eigen::Vector3d(m.normalized()) : Eigen::Vector3d(-m.normalized()), Contact::Sides,
              tolerance, out))
    return true;
  if (std::abs(ca) < kNearSide &&
      certify(A, B, on_circle(A, B, A.a, n0, tolerance, out.evaluations), Contact::SideA, tolerance, out))
    return true;
  if (std::abs(cb) < kNearSide &&
      certify(A, B, on_circle(A, B, B.a, n0, tolerance, out.evaluations), Contact::SideB, tolerance, out))
    return true;
  const Eigen::Vector3d n = on_sphere(A, B, n0, tolerance, out.evaluations);
  return certify(A, B, n, Contact::Smooth, tolerance, out);
}

/// The certified distance of a separated axial pair without GJK (false: the caller runs GJK and
/// polish_separation). First each flat end facing the other shape (n = ±axis, towards the other's
/// centre: a separating end plane has the other's centre beyond it), exact where the other's
/// support point projects inside the end; then the polish from the direction between the axis
/// segments' closest points, where its planes part the pair (h < 0 there: never for overlapping
/// pairs, so they cost a few evaluations here), with the great circle of a side tried where the
/// sphere's Newton ends near one (the side is a kink of h, where that Newton stalls).
inline bool polish_separation_direct(const Axial& A, const Axial& B, double tolerance, SeparationPolish& out) {
  using namespace separation_detail;
  out.evaluations = 0;
  if (!A.capsule && end_contact(A, B, true, tolerance, out)) return true;
  if (!B.capsule && end_contact(B, A, false, tolerance, out)) return true;
  Eigen::Vector3d pa, pb;
  const double c = segment_segment(A.c - A.half * A.a, A.c + A.half * A.a, B.c - B.half * B.a, B.c + B.half * B.a, &pa, &pb);
  if (!(c > 1e-9)) return false;
  Eigen::Vector3d n0 = (pb - pa) / c;
  DirectModel model{{A, B, tolerance, out.evaluations}};
  const AxialPairValue v0 = model.eval(n0);
  if (!(v0.h < 0)) return false;
  const double ca = A.a.dot(n0), cb = B.a.dot(n0);
  if (const Eigen::Vector3d m = A.a.cross(B.a);
      std::abs(ca) < kNearSide && std::abs(cb) < kNearSide && m.norm() > kCrossing &&
      certify(A, B, m.dot(n0) >= 0 ? Eigen::Vector3d(m.normalized()) : Eigen::Vector3d(-m.normalized()), Contact::Sides,
              tolerance, out))
    return true;
  Eigen::Vector3d n;
  AxialPairValue v;
  auto circle = [&](const Eigen::Vector3d& axis, const Eigen::Vector3d& from, Contact type) {
    return sphere_newton::on_circle_retracted(model, axis, from, n, v, AxialModel::options()) &&
           certify(A, B, n, v, type, tolerance, out);
  };
  if (std::abs(ca) < kNearSide && circle(A.a, n0, Contact::SideA)) return true;
  if (std::abs(cb) < kNearSide && circle(B.a, n0, Contact::SideB)) return true;
  // The sphere's Newton, left where it comes near a side (a kink of h, where it would stall): that
  // side's circle, then the sphere again from where it was left.
  n = n0;
  v = v0;
  model.leave_near_sides = true;
  sphere_newton::on_sphere(model, n, v, AxialModel::options());
  if (certify(A, B, n, v, Contact::Smooth, tolerance, out)) return true;
  const Eigen::Vector3d n1 = n;
  const AxialPairValue v1 = v;
  const bool near_a = std::abs(A.a.dot(n1)) < kNearSide, near_b = std::abs(B.a.dot(n1)) < kNearSide;
  if (near_a && circle(A.a, n1, Contact::SideA)) return true;
  if (near_b && circle(B.a, n1, Contact::SideB)) return true;
  if (!near_a && !near_b) return false;
  n = n1;
  v = v1;
  model.leave_near_sides = false;
  sphere_newton::on_sphere(model, n, v, AxialModel::options());
  return certify(A, B, n, v, Contact::Smooth, tolerance, out);
}

}  // namespace posture::detail
