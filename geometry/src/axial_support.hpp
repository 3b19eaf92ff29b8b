#pragma once
// The support function of A - B for two axial shapes (cylinder, elliptical cylinder, capsule) in
// closed form, with its gradient and Hessian. Internal to geometry.
//
// An axial shape with centre c, unit axis a, half length `half` and cross-section matrix Q
// (rx² x xᵀ + ry² y yᵀ for a cylinder's ellipse, radii along its local X and Y; r² I for a
// capsule, whose ball sweeps its core) has h(n) = c·n + m(n) + half |a·n|, m(n) = sqrt(nᵀ Q n).
// For the pair, h(n) = h_A(n) + h_B(-n) = (c_A - c_B)·n + m_A(n) + m_B(n) + half_A |a·n| +
// half_B |b·n| (m is even). Away from its kinks (a·n = 0: a side, whose support set is a segment;
// m = 0: a flat end, a disc) the gradient is the support point s_A(n) - s_B(-n) and the Hessian
// is Σ (Q - q qᵀ / m²) / m with q = Q n; h is positively homogeneous (g·n = h, H n = 0).
#include <Eigen/Core>
#include <cmath>

#include "posture/shapes.hpp"

namespace posture::detail {

struct Axial {
  Eigen::Vector3d c, x, y, a;  // world centre, local X, Y and the axis
  double rx = 0.0, ry = 0.0;   // radii along x and y (a cylinder's and a capsule's: both the radius)
  double rx2 = 0.0, ry2 = 0.0, half = 0.0;
  bool capsule = false;  // Q = rx2 I, round ends (no flat end)

  /// q = Q n; returns m(n) = sqrt(nᵀ Q n).
  double cross_section(const Eigen::Vector3d& n, Eigen::Vector3d& q) const {
    if (capsule) {
      q = rx2 * n;
      return std::sqrt(rx2 * n.squaredNorm());
    }
    const double px = x.dot(n), py = y.dot(n);
    q = (rx2 * px) * x + (ry2 * py) * y;
    return std::sqrt(rx2 * px * px + ry2 * py * py);
  }
  /// uᵀ Q v.
  double form(const Eigen::Vector3d& u, const Eigen::Vector3d& v) const {
    if (capsule) return rx2 * u.dot(v);
    return rx2 * x.dot(u) * x.dot(v) + ry2 * y.dot(u) * y.dot(v);
  }
};

/// The axial model of a cylinder, elliptical cylinder or capsule; false for other shapes (the
/// one reading of these shapes for the polishes and the side-contact closed forms).
inline bool axial_of(const Shape& s, Axial& out) {
  if (const auto* c = std::get_if<Cylinder>(&s.geometry)) {
    out.rx = out.ry = c->radius;
    out.half = 0.5 * c->length;
    out.capsule = false;
  } else if (const auto* e = std::get_if<EllipticalCylinder>(&s.geometry)) {
    out.rx = e->radius_x;
    out.ry = e->radius_y;
    out.half = 0.5 * e->length;
    out.capsule = false;
  } else if (const auto* p = std::get_if<Capsule>(&s.geometry)) {
    out.rx = out.ry = p->radius;
    out.half = 0.5 * p->length;
    out.capsule = true;
  } else {
    return false;
  }
  out.rx2 = out.rx * out.rx;
  out.ry2 = out.ry * out.ry;
  out.c = s.pose.translation();
  out.x = s.pose.linear().col(0);
  out.y = s.pose.linear().col(1);
  out.a = s.pose.linear().col(2);
  return true;
}

inline double sign_of(double v) { return v >= 0 ? 1.0 : -1.0; }

/// h(n) of the pair and the support points pa = s_A(n), pb = s_B(-n) (ends by the signs of a·n
/// and b·n), so that pa - pb is the gradient off the kinks; ba and bb are where the side lines
/// in n (along each axis: every point of them within the segment is on the side) cross the
/// centre's cross-section.
struct AxialPairValue {
  double h = 0.0;
  Eigen::Vector3d pa, pb, qa, qb, ba, bb;
  double ma = 0.0, mb = 0.0;
};

inline AxialPairValue axial_pair_value(const Axial& A, const Axial& B, const Eigen::Vector3d& n) {
  AxialPairValue v;
  v.ma = A.cross_section(n, v.qa);
  v.mb = B.cross_section(n, v.qb);
  const double za = A.a.dot(n), zb = B.a.dot(n);
  v.ba = v.ma > 1e-300 ? Eigen::Vector3d(A.c + v.qa / v.ma) : A.c;
  v.bb = v.mb > 1e-300 ? Eigen::Vector3d(B.c - v.qb / v.mb) : B.c;
  v.pa = v.ba + (sign_of(za) * A.half) * A.a;
  v.pb = v.bb - (sign_of(zb) * B.half) * B.a;
  v.h = (A.c - B.c).dot(n) + v.ma + v.mb + A.half * std::abs(za) + B.half * std::abs(zb);
  return v;
}

/// uᵀ H v for the smooth part of h at the point v was evaluated at (cross-sections only: the
/// end terms are linear off the kinks).
inline double axial_pair_hessian(const Axial& A, const Axial& B, const AxialPairValue& v, const Eigen::Vector3d& t,
                                 const Eigen::Vector3d& s) {
  double H = 0.0;
  if (v.ma > 1e-300) H += (A.form(t, s) - v.qa.dot(t) * v.qa.dot(s) / (v.ma * v.ma)) / v.ma;
  if (v.mb > 1e-300) H += (B.form(t, s) - v.qb.dot(t) * v.qb.dot(s) / (v.mb * v.mb)) / v.mb;
  return H;
}

}  // namespace posture::detail
