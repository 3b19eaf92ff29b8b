#pragma once
// Penetration depth of two overlapping axial shapes (cylinder, elliptical cylinder, capsule)
// without EPA: the minimiser of the closed-form support function h(n) = h_A(n) + h_B(-n)
// (axial_support.hpp) searched by the separation polish's Newton (sphere_newton.hpp), certified
// from below by two balls, else left to EPA. Internal to geometry (distance.cpp uses it where a
// capsule is in the pair: two cylinders are certified too rarely for it to beat EPA).
//
// Upper bound: any h(n) (moving b by h(n) along n separates the pair). Lower bound: for any point
// c, the ball of radius d_A(c) (c's depth in A) about c lies in A and the one of radius d_B(c) in
// B, so A - B holds the ball of radius d_A(c) + d_B(c) about the origin and the depth is at least
// that. With the witnesses a (on A) and b (on B), a - b = h n, c is taken on the segment from b to
// a, where the two balls tangent at the witnesses can meet: split by each witness's ball room
// (the largest ball inside the shape tangent there: a capsule's radius; a side's cross-section
// room, b_minor² |∇ of the ellipse form|, and the room to the flat ends; a flat end's room to the
// side and to the other end; 0 at a rim). The answer is taken only when h(n) - (d_A(c) + d_B(c))
// <= tolerance, with d_A, d_B by point_distance (exact closed forms), so it is exact to
// `tolerance` like EPA's. Where the rooms do not add up to the depth (a rim against a rim or
// against a side thinner than the depth; deep pairs) the pair goes to EPA.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "posture/distance.hpp"
#include "separation_polish.hpp"

namespace posture::detail {

/// Whether distance() tries axial_depth before EPA (on by default). Off only for A/B measurements
/// of the EPA path in one binary (bench_geometry's BM_PairDepthEpa, the tests' comparisons); the
/// flag is per thread (ScopedEpaDepth sets it for a scope).
inline bool& axial_depth_enabled() {
  thread_local bool on = true;
  return on;
}
struct ScopedEpaDepth {
  bool was = axial_depth_enabled();
  ScopedEpaDepth() { axial_depth_enabled() = false; }
  ~ScopedEpaDepth() { axial_depth_enabled() = was; }
  ScopedEpaDepth(const ScopedEpaDepth&) = delete;
  ScopedEpaDepth& operator=(const ScopedEpaDepth&) = delete;
};

struct AxialDepth {
  double depth = 0.0;  // h(normal): an upper bound on the depth, within `lower` + tolerance of it
  double lower = 0.0;  // the two balls' certified lower bound
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // a - b = depth normal
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // the way b moves to separate
  int evaluations = 0;  // evaluations of h
  bool witnessed = false;  // the witnesses were on the surfaces (the certificate was tried)
};

namespace axial_depth_detail {

enum class Witness { FromA, FromB, Crossing };

// The radius of the largest ball inside X tangent at its surface point p, where X's outward
// normal is `out` (0 at a rim). Only chooses where the certificate's balls meet; the certificate
// itself measures the depths by point_distance.
inline double ball_room(const Axial& X, const Eigen::Vector3d& p, const Eigen::Vector3d& out) {
  if (X.capsule) return X.rx;
  const Eigen::Vector3d d = p - X.c;
  const double z = X.a.dot(d), za = X.a.dot(out), px = X.x.dot(d), py = X.y.dot(d);
  const double minor = std::min(X.rx, X.ry);
  if (std::abs(za) < 1e-9) {  // a side: the inward normal meets the ellipse's medial axis
    const double g = std::sqrt(px * px / (X.rx2 * X.rx2) + py * py / (X.ry2 * X.ry2));
    return std::max(0.0, std::min(minor * minor * g, X.half - std::abs(z)));
  }
  if (std::abs(za) > 1.0 - 1e-12) {  // a flat end: the disc about p inside the ellipse, the other end
    const double e = px * px / X.rx2 + py * py / X.ry2;
    return std::max(0.0, std::min(X.half, minor * (1.0 - std::sqrt(e))));
  }
  return 0.0;  // a rim
}

// The smallest h found, the normal and which witness is unique there.
struct Best {
  double h = 1e300;
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  Witness witness = Witness::FromA;
  void consider(double value, const Eigen::Vector3d& m, Witness w) {
    if (value < h) {
      h = value;
      n = m;
      witness = w;
    }
  }
};

// From the start n0: Newton on the sphere, then the circles of the sides it ends near, the flat
// ends' normals and the two sides' normal on its side.
inline void search(const Axial& A, const Axial& B, const Eigen::Vector3d& n0, double tolerance, Best& best,
                   int& evaluations) {
  using namespace separation_detail;
  const Eigen::Vector3d n1 = on_sphere(A, B, n0, tolerance, evaluations);
  AxialModel model{A, B, tolerance, evaluations};
  best.consider(model.eval(n1).h, n1, Witness::FromA);
  if (std::abs(A.a.dot(n1)) < kNearSide) {
    const Eigen::Vector3d m = on_circle(A, B, A.a, n1, tolerance, evaluations);
    best.consider(model.eval(m).h, m, Witness::FromB);
  }
  if (std::abs(B.a.dot(n1)) < kNearSide) {
    const Eigen::Vector3d m = on_circle(A, B, B.a, n1, tolerance, evaluations);
    best.consider(model.eval(m).h, m, Witness::FromA);
  }
  if (!A.capsule) {
    const Eigen::Vector3d m = sign_of(A.a.dot(n1)) * A.a;
    best.consider(model.eval(m).h, m, Witness::FromB);
  }
  if (!B.capsule) {
    const Eigen::Vector3d m = sign_of(B.a.dot(n1)) * B.a;
    best.consider(model.eval(m).h, m, Witness::FromA);
  }
  if (const Eigen::Vector3d c = A.a.cross(B.a); c.norm() > kCrossing) {
    const Eigen::Vector3d m = c.dot(n1) >= 0 ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d(-c.normalized());
    best.consider(model.eval(m).h, m, Witness::Crossing);
  }
}

// The witnesses of the search's best normal and the two balls' certificate there.
inline bool certify(const Axial& A, const Axial& B, const Shape& sa, const Shape& sb, const Best& best,
                    double tolerance, AxialDepth& out) {
  const AxialPairValue v = axial_pair_value(A, B, best.n);
  ++out.evaluations;
  const double D = v.h;
  if (!(D > 0)) return false;
  Eigen::Vector3d a, b;
  if (best.witness == Witness::FromA) {
    a = v.pa;
    b = a - D * best.n;
  } else if (best.witness == Witness::FromB) {
    b = v.pb;
    a = b + D * best.n;
  } else {
    const double k = A.a.dot(B.a);
    double t, u;
    side_line_crossing(v.ba - v.bb, A.a, B.a, 1.0 - k * k, t, u);
    a = v.ba + t * A.a;
    b = v.bb + u * B.a;
  }
  out.depth = D;
  out.normal = best.n;
  out.a = a;
  out.b = b;
  if (!(std::abs(point_distance(sa, a)) <= tolerance) || !(std::abs(point_distance(sb, b)) <= tolerance)) return false;
  out.witnessed = true;
  // The balls: A's tangent at a (inward -n), B's at b (inward +n), meeting at c = b + t n.
  const double ra = ball_room(A, a, best.n), rb = ball_room(B, b, -best.n);
  if (!(ra + rb >= D - tolerance)) return false;
  const double t = 0.5 * (std::max(0.0, D - ra) + std::min(D, rb));
  const Eigen::Vector3d c = b + t * best.n;
  out.lower = -point_distance(sa, c) - point_distance(sb, c);
  return D - out.lower <= tolerance;
}

}  // namespace axial_depth_detail

/// A cap of directions about the search's normal n in which one shape's end or side at n alone
/// proves h >= depth - tolerance (the lemmas below, docs/geometry.md session 13): returns the
/// cosine of its half-angle (at most 1.5 rad), or -1 where neither shape has a flat end or a side
/// at n or the room is missing. With D = h(n), a0 = s_A(n), b0 = s_B(-n) (support points, so
/// a0 - B and A - b0 lie in A - B), and for X the shape with the end or side at n, p the other's
/// support point relative to X's centre, p⟂ its projection on X's cross-section:
/// - X's flat end at n: for n' = cos t n + sin t u (u ⟂ n, t <= pi/2) the support value of a0 - B
///   (or A - b0) at n' is cos t D + sin t (u·p + m_X(u)) >= D cos t + m sin t, m the depth of p⟂
///   in X's cross-section; >= D for tan(t/2) <= m/D;
/// - X's side at n: writing n' = cos f e + sin f a_X (e ⟂ a_X unit, |f| <= pi/2), the support
///   value is cos f (e·(-p⟂) + m_X(e)) + sin f (a_X·(-p)) + half_X |sin f| >= rho cos f + mu |sin f|,
///   rho the depth of p⟂ in the cross-section (>= D - tolerance required), mu = half_X - |a_X·p|;
///   >= rho for tan(|f|/2) <= mu/rho, and |f| <= t + asin |a_X·n| in the cap of half-angle t about n.
/// The piece of A - B whose support function the cap is proved by: p - B (in_a: p a point of A)
/// or A - p (p a point of B).
struct CapPiece {
  bool in_a = true;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

inline double witness_cap(const Axial& A, const Axial& B, const Shape& sa, const Shape& sb, const AxialDepth& d,
                          double tolerance, CapPiece* piece = nullptr) {
  const Eigen::Vector3d& n = d.normal;
  const double D = d.depth;
  if (!(D > 0)) return -1.0;
  const AxialPairValue v = axial_pair_value(A, B, n);
  // The depth of p⟂ (relative to X's centre, in its centre's cross-section) in X's ellipse: a
  // circle's r - |p⟂|; an ellipse's by point_distance (min(that, half length): no more than it).
  auto room = [](const Axial& X, const Shape& xs, const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - X.a.dot(p) * X.a;
    return X.rx == X.ry ? X.rx - q.norm() : -point_distance(xs, X.c + q);
  };
  double best = 0.0;  // the largest half-angle found
  auto consider = [&](const Axial& X, const Shape& xs, const Eigen::Vector3d& p, bool in_a) {
    if (X.capsule) return;
    const double z = std::abs(X.a.dot(n));
    double cap = 0.0;
    if (z >= 1.0 - 1e-15) {  // flat end
      const double m = room(X, xs, p);
      if (m > 0) cap = 2.0 * std::atan(m / D);
    } else if (z <= 1e-6) {  // side (n's elevation from X's cross-section asin z, taken off the cap)
      const double rho = room(X, xs, p), mu = X.half - std::abs(X.a.dot(p));
      if (rho >= D - tolerance && mu > 0) cap = 2.0 * std::atan(mu / rho) - std::asin(z);
    }
    if (cap > best) {
      best = cap;
      if (piece) *piece = CapPiece{in_a, X.c + p};
    }
  };
  // Two sides at n: a support point is an arbitrary end of its side's segment there; the side
  // lines' crossing, where it is within both segments, is the one the other side's room is about.
  Eigen::Vector3d pa = v.pa, pb = v.pb;
  if (std::abs(A.a.dot(n)) <= 1e-6 && std::abs(B.a.dot(n)) <= 1e-6) {
    const double k = A.a.dot(B.a);
    if (1.0 - k * k > kCrossing * kCrossing) {
      double t, u;
      side_line_crossing(v.ba - v.bb, A.a, B.a, 1.0 - k * k, t, u);
      if (std::abs(t) <= A.half) pa = v.ba + t * A.a;
      if (std::abs(u) <= B.half) pb = v.bb + u * B.a;
    }
  }
  consider(B, sb, pa - B.c, true);
  consider(A, sa, pb - A.c, false);
  return best > 0 ? std::cos(std::min(best, 1.5)) : -1.0;
}

namespace axial_depth_detail {

// The half-angles the curvature caps try, widest first, with their cosines, sines and chords
// (2 sin(theta/2)), computed once (by std::cos and std::sin, as the loops did each time).
struct CapAngle {
  double theta, cosine, sine, chord;
};
inline const std::array<CapAngle, 13>& cap_angles() {
  static const std::array<CapAngle, 13> table = [] {
    constexpr double kThetas[] = {1.5, 1.2, 1.0, 0.8, 0.6, 0.45, 0.33, 0.25, 0.18, 0.13, 0.09, 0.06, 0.04};
    std::array<CapAngle, 13> t{};
    for (std::size_t i = 0; i < t.size(); ++i)
      t[i] = {kThetas[i], std::cos(kThetas[i]), std::sin(kThetas[i]), 2.0 * std::sin(0.5 * kThetas[i])};
    return t;
  }();
  return table;
}

}  // namespace axial_depth_detail

/// A cap of directions about the search's normal n in which two cross-section ellipses, one of
/// each shape through its witness, prove h >= depth - tolerance by their curvature (a rim against
/// a rim or a side, two sides; docs/geometry.md, session 14): returns the cosine of its
/// half-angle (at most 1.5 rad), or -1. For X's ellipse E_X at the witness's height z_X (centre
/// e_X = c_X + z_X a_X, a subset of X), g(n) = n·(e_A - e_B) + m_A(n) + m_B(n) is the support
/// function of E_A - E_B, so g <= h everywhere. Along a great circle n(s) = cos s n + sin s u
/// (u ⟂ n unit), phi(s) = g(n(s)) has phi'' + phi = sum over X of (rx ry)_X² (u·(a_X × n))² /
/// m_X(n(s))³ (the radii of curvature of the ellipses' projections on the circle's plane, >= 0 as
/// a measure where m_X = 0), so with m_X <= M_X = m_X(n) + max(rx, ry)_X 2 sin(theta/2) in the cap
/// of half-angle theta: phi'' + phi >= uᵀPu, P = sum (rx ry)_X² / M_X³ (a_X × n)(a_X × n)ᵀ, and
/// phi(s) >= g* cos s + (G·u) sin s + uᵀPu (1 - cos s) (the Green's function of phi'' + phi is
/// sin(s - t) >= 0 for t <= s <= pi), g* = g(n), G the tangential gradient of g at n. With
/// K = lambda_min(P on the tangent plane) - g* > 0 and sin s <= sqrt(2 (1 - cos s)), the minimum
/// over the cap is at least g* - |G|² / (2K); the widest theta of a fixed list where that is >=
/// depth - tolerance is taken.
inline double curvature_cap(const Axial& A, const Axial& B, const AxialDepth& d, double tolerance) {
  if (A.capsule || B.capsule || !(d.depth > 0)) return -1.0;
  const Eigen::Vector3d& n = d.normal;
  auto centre = [](const Axial& X, const Eigen::Vector3d& w) {
    return Eigen::Vector3d(X.c + std::clamp(X.a.dot(w - X.c), -X.half, X.half) * X.a);
  };
  const Eigen::Vector3d ea = centre(A, d.a), eb = centre(B, d.b);
  Eigen::Vector3d qa, qb;
  const double ma = A.cross_section(n, qa), mb = B.cross_section(n, qb);
  if (!(ma > 0) || !(mb > 0)) return -1.0;
  const double g = n.dot(ea - eb) + ma + mb;
  const Eigen::Vector3d s = (ea + qa / ma) - (eb - qb / mb);
  const double G2 = (s - s.dot(n) * n).squaredNorm();
  const double slack = g - (d.depth - tolerance);  // g* - |G|²/(2K) >= depth - tolerance: |G|² <= 2K slack
  if (!(slack > 0)) return -1.0;
  const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  const Eigen::Vector3d ta = A.a.cross(n), tb = B.a.cross(n);
  const Eigen::Vector2d ua(ta.dot(t1), ta.dot(t2)), ub(tb.dot(t1), tb.dot(t2));
  const double wa = A.rx2 * A.ry2, wb = B.rx2 * B.ry2;
  const double ra = std::max(A.rx, A.ry), rb = std::max(B.rx, B.ry);
  for (const axial_depth_detail::CapAngle& angle : axial_depth_detail::cap_angles()) {
    const double chord = angle.chord;
    const double Ma = ma + ra * chord, Mb = mb + rb * chord;
    const double ca = wa / (Ma * Ma * Ma), cb = wb / (Mb * Mb * Mb);
    const double p00 = ca * ua.x() * ua.x() + cb * ub.x() * ub.x(), p11 = ca * ua.y() * ua.y() + cb * ub.y() * ub.y();
    const double p01 = ca * ua.x() * ua.y() + cb * ub.x() * ub.y();
    const double lambda = 0.5 * (p00 + p11) - std::sqrt(0.25 * (p00 - p11) * (p00 - p11) + p01 * p01);
    const double K = lambda - g;
    if (K > 0 && G2 <= 2.0 * K * slack) return angle.cosine;
  }
  return -1.0;
}

namespace axial_depth_detail {

// The least of a c + k sin s over c = 1 - cos s in [0, C] (C <= 1, sin s = sqrt(c (2 - c))): where
// k >= 0 the function is concave in c, so the least is at an end; else sin s <= sqrt(2 c) bounds
// it by a t² + k sqrt(2) t, t = sqrt(c) in [0, sqrt(C)]. `sine` is sin of the cap's half-angle.
inline double least_on_cap(double a, double k, double C, double sine) {
  if (k >= 0) return std::min(0.0, a * C + k * sine);
  const double t_star = -k / (std::sqrt(2.0) * a);  // where a t² + sqrt(2) k t is least (a > 0)
  if (a > 0 && t_star * t_star <= C) return -k * k / (2.0 * a);
  return a * C + k * std::sqrt(2.0 * C);
}

}  // namespace axial_depth_detail

/// A cap of directions about the search's normal n in which a side at n (of one shape or both)
/// proves h >= depth - tolerance by its kink together with the cross-sections' curvature: the deep
/// rim-side and side-side pairs, where the side lemma's room (witness_cap) and curvature_cap's
/// lambda fall short (docs/geometry.md, session 15). Returns the cosine of its half-angle (at most
/// 1.5 rad), or -1. Along n(s) = cos s n + sin s u (u ⟂ n unit, s in [0, theta]) each term of
/// h = (c_A - c_B)·n + m_A + m_B + half_A |a_A·n| + half_B |a_B·n| is bounded below by one whose
/// phi'' + phi is known: the linear term is itself a sinusoid; a rim's |a·n(s)| >= sign(a·n) a·n(s)
/// (exact at s = 0), a side's (|a·n| ~ 0) |a·n(s)| >= |a·u| sin s - |a·n| cos s (its kink, the
/// slope |a·u| in every direction u); m_X as in curvature_cap (phi'' + phi >= u'P_X u). So with
/// D0 = h(n) less twice the sides' half |a·n|, k(u) = G·u + sum over sides half |a·u| (G the
/// tangential gradient of the smooth terms), c = 1 - cos s:
///   h(n(s)) - D0 >= c (u'Pu - D0) + k(u) sin s,
/// which must be >= depth - tolerance - D0 for every u and s. For one side (axis direction e2 in
/// the tangent plane, e1 = n x e2; x = |u·e2|, y = |u·e1|) k(u) >= (half |e2 part| - |G·e2|) x -
/// |G·e1| and u'Pu >= P11 - (max(0, P11 - P22) + 2 |P12|) x: linear in x, so the least over u is at
/// x = 0 or x = 1, and over s by least_on_cap. For two sides k(u) >= kappa, the least support value
/// of the parallelogram G + half_A [-1, 1] a_A + half_B [-1, 1] a_B at its edges' normals (the
/// origin inside it), with u'Pu >= lambda_min(P); and each side alone as above (the other's term
/// >= 0). The widest theta of a fixed list that passes is taken.
inline double side_kink_cap(const Axial& A, const Axial& B, const AxialDepth& d, double tolerance) {
  using axial_depth_detail::least_on_cap;
  if (A.capsule || B.capsule || !(d.depth > 0)) return -1.0;
  const Eigen::Vector3d& n = d.normal;
  const AxialPairValue v = axial_pair_value(A, B, n);
  if (!(v.ma > 0) || !(v.mb > 0)) return -1.0;
  const double za = A.a.dot(n), zb = B.a.dot(n);
  // A side where taking |a·n| as -|a·n| loses at most 1e-3 of the tolerance.
  const bool side_a = A.half * std::abs(za) <= 5e-4 * tolerance, side_b = B.half * std::abs(zb) <= 5e-4 * tolerance;
  if (!side_a && !side_b) return -1.0;
  const double D0 = v.h - (side_a ? 2.0 * A.half * std::abs(za) : 0.0) - (side_b ? 2.0 * B.half * std::abs(zb) : 0.0);
  const double slack = D0 - (d.depth - tolerance);  // the bound's least must be >= -slack
  if (!(slack > 0)) return -1.0;
  Eigen::Vector3d g = (A.c - B.c) + v.qa / v.ma + v.qb / v.mb;
  if (!side_a) g += (sign_of(za) * A.half) * A.a;
  if (!side_b) g += (sign_of(zb) * B.half) * B.a;
  const Eigen::Vector3d G = g - g.dot(n) * n;
  const Eigen::Vector3d ta = A.a.cross(n), tb = B.a.cross(n);  // the curvature's directions
  const double wa = A.rx2 * A.ry2, wb = B.rx2 * B.ry2;
  const double ra = std::max(A.rx, A.ry), rb = std::max(B.rx, B.ry);
  // One side's frame: e2 along its axis in the tangent plane.
  struct Frame {
    Eigen::Vector3d e1, e2;
    double kx = 0.0, g1 = 0.0;  // k(u) >= kx x - g1
    bool ok = false;
  };
  auto frame = [&](const Axial& X, double zx) {
    Frame f;
    const Eigen::Vector3d s = X.a - zx * n;
    const double len = s.norm();
    if (!(len > 0.5)) return f;
    f.e2 = s / len;
    f.e1 = n.cross(f.e2);
    f.kx = X.half * len - std::abs(G.dot(f.e2));
    f.g1 = std::abs(G.dot(f.e1));
    f.ok = f.kx > 0;
    return f;
  };
  Frame frames[2];
  if (side_a) frames[0] = frame(A, za);
  if (side_b) frames[1] = frame(B, zb);
  double kappa = -1.0;  // two sides: the parallelogram's least support value on the unit circle
  if (side_a && side_b) {
    const Eigen::Vector3d sa = A.a - za * n, sb = B.a - zb * n;
    const Eigen::Vector3d na = n.cross(sa), nb = n.cross(sb);
    const double la = na.norm(), lb = nb.norm();
    if (la > 0.5 && lb > 0.5) {
      const Eigen::Vector3d ua = na / la, ub = nb / lb;
      kappa = std::min(B.half * std::abs(sb.dot(ua)) - std::abs(G.dot(ua)), A.half * std::abs(sa.dot(ub)) - std::abs(G.dot(ub)));
    }
  }
  for (const axial_depth_detail::CapAngle& angle : axial_depth_detail::cap_angles()) {
    const double C = 1.0 - angle.cosine, sine = angle.sine, chord = angle.chord;
    const double Ma = v.ma + ra * chord, Mb = v.mb + rb * chord;
    const double ca = wa / (Ma * Ma * Ma), cb = wb / (Mb * Mb * Mb);
    auto P = [&](const Eigen::Vector3d& e, const Eigen::Vector3d& f) {
      return ca * ta.dot(e) * ta.dot(f) + cb * tb.dot(e) * tb.dot(f);
    };
    for (const Frame& f : frames) {
      if (!f.ok) continue;
      const double p11 = P(f.e1, f.e1), p22 = P(f.e2, f.e2), p12 = P(f.e1, f.e2);
      const double a0 = p11 - D0, a1 = a0 - std::max(0.0, p11 - p22) - 2.0 * std::abs(p12);
      if (least_on_cap(a0, -f.g1, C, sine) >= -slack && least_on_cap(a1, f.kx - f.g1, C, sine) >= -slack)
        return angle.cosine;
    }
    if (kappa > 0) {
      const Eigen::Vector3d e1 = frames[0].ok ? frames[0].e1 : n.unitOrthogonal(), e2 = n.cross(e1);
      const double p11 = P(e1, e1), p22 = P(e2, e2), p12 = P(e1, e2);
      const double lambda = 0.5 * (p11 + p22) - std::sqrt(0.25 * (p11 - p22) * (p11 - p22) + p12 * p12);
      if (least_on_cap(lambda - D0, kappa, C, sine) >= -slack) return angle.cosine;
    }
  }
  return -1.0;
}

/// The depth from a start n0 near the minimiser (EPA's normal at a loose gap: from 1e-2 the search
/// ends at the minimiser on 242 of 243 of the benchmark's overlapping cylinder pairs, 2026-12-14
/// session 12): one search, then the balls' certificate. false when it does not close; then
/// out.witnessed says whether out's depth, normal and witnesses (on the surfaces) are an upper
/// bound the caller may still take with a certificate of its own.
inline bool axial_depth_from(const Axial& A, const Axial& B, const Shape& sa, const Shape& sb, const Eigen::Vector3d& n0,
                             double tolerance, AxialDepth& out) {
  using namespace axial_depth_detail;
  out = AxialDepth{};
  Best best;
  search(A, B, n0, 1e-3 * tolerance, best, out.evaluations);
  return certify(A, B, sa, sb, best, tolerance, out);
}

/// The depth of the overlapping axial pair sa, sb (their models A, B), certified to `tolerance`;
/// false when the certificate does not close (the caller runs EPA). The search starts from the
/// centres' direction and, when that is not certified, from the lowest of the axes' and the two
/// sides' normals.
inline bool axial_depth(const Axial& A, const Axial& B, const Shape& sa, const Shape& sb, double tolerance,
                        AxialDepth& out) {
  using namespace axial_depth_detail;
  out = AxialDepth{};
  const double newton_tolerance = 1e-3 * tolerance;
  Eigen::Vector3d n0 = B.c - A.c;
  n0 = n0.norm() > 1e-12 ? Eigen::Vector3d(n0.normalized()) : Eigen::Vector3d(A.x);
  Best best;
  search(A, B, n0, newton_tolerance, best, out.evaluations);
  if (certify(A, B, sa, sb, best, tolerance, out)) return true;
  // The second start: the lowest of the axes' and the two sides' normals (either sign) other than
  // where the first search ended; the smaller h of the two searches is certified.
  Eigen::Vector3d seeds[6] = {A.a, -A.a, B.a, -B.a, A.a.cross(B.a), -A.a.cross(B.a)};
  double lowest = 1e300;
  Eigen::Vector3d n1 = n0;
  for (Eigen::Vector3d& m : seeds) {
    if (!(m.norm() > kCrossing)) continue;
    m.normalize();
    if (m.dot(best.n) > 0.99) continue;
    const double hm = axial_pair_value(A, B, m).h;
    ++out.evaluations;
    if (hm < lowest) {
      lowest = hm;
      n1 = m;
    }
  }
  if (!(lowest < 1e300)) return false;
  const double before = best.h;
  search(A, B, n1, newton_tolerance, best, out.evaluations);
  return best.h < before && certify(A, B, sa, sb, best, tolerance, out);
}

}  // namespace posture::detail
