#pragma once
// Newton minimisation of a support function h on the unit sphere of directions, and on a great
// circle of it: the loop of the separation polish and the depth search (separation_polish.hpp,
// axial_depth.hpp: closed-form h of two axial shapes); until 2026-12-14 session 12 also of a depth
// polish on general support maps (its LDLT solve and minimum-gain options went with it in session
// 13). Internal to geometry.
//
// A model says how h, its gradient and second derivatives are had:
//   using Point = ...;                          // one evaluation of h at a direction
//   Point eval(const Eigen::Vector3d& n);       // counts its evaluations
//   double value(const Point&) const;           // h(n)
//   Eigen::Vector3d gradient(const Point&) const;  // the support point (∇h off the kinks)
//   bool converged(double gt2, const Point&) const;  // |tangential gradient|² small enough
//   Eigen::Matrix2d hessian(const Point&, const Eigen::Vector3d& n, const Eigen::Vector3d& t1,
//                           const Eigen::Vector3d& t2);  // Riemannian Hessian in (t1, t2)
//   double curvature(const Point&, double t, const Eigen::Vector3d& u, const Eigen::Vector3d& w,
//                    const Eigen::Vector3d& dn);  // d²h/dt² at cos t u + sin t w
//   bool leave(const Eigen::Vector3d& n);     // optional: end the sphere's search at n
// and the options the loop's constants (the two polishes were tuned apart; their answers are
// kept as they were). Steps are Newton's (or a gradient step where the Hessian is not positive
// definite), shortened by 1/4 up to 4 times until h decreases; a step that does not decrease h
// ends the search.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace posture::detail::sphere_newton {

struct Options {
  int sphere_iterations = 10;
  int circle_iterations = 10;
  double max_step = 0.0;        // rad, 0: unbounded
  double circle_fallback = 1e-2;  // rad: the circle's step where its curvature is not positive
};

/// Newton on the sphere from n (where the model's point v was evaluated); n and v end at the
/// last accepted direction.
template <class Model>
void on_sphere(Model& model, Eigen::Vector3d& n, typename Model::Point& v, const Options& o) {
  for (int it = 0; it < o.sphere_iterations; ++it) {
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1), g = model.gradient(v);
    const Eigen::Vector2d gt(t1.dot(g), t2.dot(g));
    if (model.converged(gt.squaredNorm(), v)) break;
    const Eigen::Matrix2d H = model.hessian(v, n, t1, t2);
    const double det = H.determinant(), tr = H.trace();
    Eigen::Vector2d step;
    if (det > 1e-12 * tr * tr && tr > 0)
      step = -Eigen::Vector2d(H(1, 1) * gt.x() - H(0, 1) * gt.y(), H(0, 0) * gt.y() - H(1, 0) * gt.x()) / det;
    else
      step = -gt / std::max(1e-3, std::abs(tr));
    if (o.max_step > 0 && step.norm() > o.max_step) step *= o.max_step / step.norm();
    bool improved = false;
    for (int k = 0; k < 4; ++k, step *= 0.25) {
      const Eigen::Vector3d m = (n + step.x() * t1 + step.y() * t2).normalized();
      typename Model::Point vm = model.eval(m);
      const double fn = model.value(v), fm = model.value(vm);
      if (fm < fn) {
        improved = true;
        n = m;
        v = vm;
        break;
      }
    }
    if (!improved) break;
    // A model may end the search where it wants another one (e.g. near a kink of h).
    if constexpr (requires { model.leave(n); })
      if (model.leave(n)) break;
  }
}

/// Newton on the great circle perpendicular to the unit `axis`, from the projection of n0 on it;
/// false (n and v untouched) when n0 is within 1e-6 of the axis. Else n, v: the last accepted
/// direction of the circle and its evaluation.
template <class Model>
bool on_circle(Model& model, const Eigen::Vector3d& axis, const Eigen::Vector3d& n0, Eigen::Vector3d& n,
               typename Model::Point& v, const Options& o) {
  const Eigen::Vector3d p = n0 - axis.dot(n0) * axis;
  if (p.norm() < 1e-6) return false;
  const Eigen::Vector3d u = p.normalized(), w = axis.cross(u);
  double t = 0.0;
  n = u;
  v = model.eval(n);
  for (int it = 0; it < o.circle_iterations; ++it) {
    const Eigen::Vector3d dn = -std::sin(t) * u + std::cos(t) * w;
    const double f1 = dn.dot(model.gradient(v));
    if (model.converged(f1 * f1, v)) break;
    const double f2 = model.curvature(v, t, u, w, dn);
    double step = f2 > 0 ? -f1 / f2 : -std::copysign(o.circle_fallback, f1);
    if (o.max_step > 0) step = std::clamp(step, -o.max_step, o.max_step);
    bool improved = false;
    for (int k = 0; k < 4; ++k, step *= 0.25) {
      const Eigen::Vector3d m = std::cos(t + step) * u + std::sin(t + step) * w;
      typename Model::Point vm = model.eval(m);
      const double fn = model.value(v), fm = model.value(vm);
      if (fm < fn) {
        improved = true;
        t += step;
        n = m;
        v = vm;
        break;
      }
    }
    if (!improved) break;
  }
  return true;
}

/// on_circle with each step s from n taken as (n + s dn) / sqrt(1 + s²), dn = axis x n (an angle
/// of atan s: the same step to second order) instead of cos s n + sin s dn: no sine or cosine per
/// evaluation (the separation polish without GJK; on_circle keeps the depth search's iterates).
template <class Model>
bool on_circle_retracted(Model& model, const Eigen::Vector3d& axis, const Eigen::Vector3d& n0, Eigen::Vector3d& n,
                         typename Model::Point& v, const Options& o) {
  const Eigen::Vector3d p = n0 - axis.dot(n0) * axis;
  if (p.norm() < 1e-6) return false;
  n = p.normalized();
  v = model.eval(n);
  Eigen::Vector3d dn = axis.cross(n);
  for (int it = 0; it < o.circle_iterations; ++it) {
    const double f1 = dn.dot(model.gradient(v));
    if (model.converged(f1 * f1, v)) break;
    const double f2 = model.curvature(v, 0.0, n, dn, dn);
    double step = f2 > 0 ? -f1 / f2 : -std::copysign(o.circle_fallback, f1);
    if (o.max_step > 0) step = std::clamp(step, -o.max_step, o.max_step);
    bool improved = false;
    for (int k = 0; k < 4; ++k, step *= 0.25) {
      const Eigen::Vector3d m = (n + step * dn) / std::sqrt(1.0 + step * step);
      typename Model::Point vm = model.eval(m);
      if (model.value(vm) < model.value(v)) {
        improved = true;
        n = m;
        v = vm;
        dn = axis.cross(n);
        break;
      }
    }
    if (!improved) break;
  }
  return true;
}

}  // namespace posture::detail::sphere_newton
