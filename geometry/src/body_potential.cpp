// Maximum of an obstacle's point potential over a body shape (see body_potential.hpp).
#include "posture/body_potential.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "aabb_clip.hpp"
#include "posture/distance.hpp"
#include "posture/potential.hpp"
#include "posture/support.hpp"

namespace posture {

namespace {

// The obstacle's potential written as P = D(u)² - ρ² with its gauge m = ρ/D (local frame).
struct Gauge {
  enum class Kind { Box, Convex, Axial } kind = Kind::Box;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  // box half extents; axial: (a, b, half length)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector4d> planes;  // convex: (n, h_f), n unit, h_f = offset from the centre
  double d_min = 0.0, d_max = 0.0;      // smallest / largest distance from r0 to the surface
  double df_max = 0.0, ddf_max = 0.0;   // axial: bounds of |f'|, |f''| for f(θ) = D(θ)²

  // Second-order bound over the ball of radius h around x (local), given gap(g) >= max of
  // g·(y - x) over the body ∩ the ball (g local): P <= max(0, Q(x) + gap(∇Q) + K h²/2) with Q a smooth piece of the potential that is >= P on the ball and K >= the largest
  // eigenvalue of its Hessian there. Boxes, polyhedra: Q = h_f² ρ²/s² - ρ² for the face f active
  // at x (s = n_f·x > 0 on the ball: since m >= s/h_f, P <= Q). Elliptical cylinders:
  // Q = f(θ) - ρ², whose Hessian is at most (|f''| + |f'|)/ρ² - 2. Infinity where no such piece.
  template <class Gap>
  double smooth_bound(const Eigen::Vector3d& x_in, double h, const Gap& gap) const {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d x = x_in - centre;
    double q, k;
    Eigen::Vector3d g;
    if (kind == Kind::Axial) {
      const double n2 = x.x() * x.x() + x.y() * x.y(), rho = std::sqrt(n2), rho_lo = rho - h;
      if (rho_lo <= 0.0) return inf;
      const double a2 = half.x() * half.x(), b2 = half.y() * half.y();
      const double gg = x.x() * x.x() / a2 + x.y() * x.y() / b2;
      q = n2 / gg - n2;
      const Eigen::Vector2d dn(2 * x.x(), 2 * x.y()), dg(2 * x.x() / a2, 2 * x.y() / b2);
      const Eigen::Vector2d g2 = (dn * gg - n2 * dg) / (gg * gg) - dn;
      g = Eigen::Vector3d(g2.x(), g2.y(), 0.0);
      k = (ddf_max + df_max) / (rho_lo * rho_lo) - 2.0;
    } else {
      Eigen::Vector3d n;
      double hf;
      if (kind == Kind::Box) {
        int i;
        x.cwiseAbs().cwiseQuotient(half).maxCoeff(&i);
        n = Eigen::Vector3d::Zero();
        n[i] = x[i] >= 0 ? 1.0 : -1.0;
        hf = half[i];
      } else {
        double best = -inf;
        n = Eigen::Vector3d::UnitX();
        hf = 1.0;
        for (const auto& p : planes)
          if (p.head<3>().dot(x) / p[3] > best) {
            best = p.head<3>().dot(x) / p[3];
            n = p.head<3>();
            hf = p[3];
          }
      }
      const double sc = n.dot(x), s_lo = sc - h;
      if (s_lo <= 0.0) return inf;
      const double r2 = x.squaredNorm(), rho_hi = std::sqrt(r2) + h, h2 = hf * hf;
      q = h2 * r2 / (sc * sc) - r2;
      g = h2 * (2.0 * x / (sc * sc) - 2.0 * r2 * n / (sc * sc * sc)) - 2.0 * x;
      k = h2 * (2.0 / (s_lo * s_lo) + 4.0 * std::max(0.0, rho_hi - s_lo) / (s_lo * s_lo * s_lo) +
                6.0 * rho_hi * rho_hi / (s_lo * s_lo * s_lo * s_lo)) - 2.0;
    }
    const double lin = gap(g);
    return std::max(0.0, q + lin + 0.5 * std::max(0.0, k) * h * h);
  }

  // Upper bound of P over the ball of radius h around the local point x: P = D² - ρ² with
  // D = ρ/m <= ρ_max/m_min and D <= D_max; m_min from each term of the gauge (a max of linear
  // functions for boxes and polyhedra, of |x|/a, |y|/b for ellipses) at its smallest in the ball.
  double bound(const Eigen::Vector3d& x_in, double h) const {
    const Eigen::Vector3d x = x_in - centre;
    double rho, m_lo = 0.0;
    switch (kind) {
      case Kind::Box:
        rho = x.norm();
        m_lo = (x.cwiseAbs().array() - h).cwiseMax(0.0).cwiseQuotient(half.array()).maxCoeff();
        break;
      case Kind::Convex:
        rho = x.norm();
        for (const auto& p : planes) m_lo = std::max(m_lo, (p.head<3>().dot(x) - h) / p[3]);
        break;
      case Kind::Axial:
      default: {
        if (std::abs(x.z()) - h > half.z()) return 0.0;  // past a flat end
        rho = std::hypot(x.x(), x.y());
        const double u = std::max(0.0, std::abs(x.x()) - h) / half.x(), v = std::max(0.0, std::abs(x.y()) - h) / half.y();
        m_lo = std::sqrt(u * u + v * v);
        break;
      }
    }
    m_lo = std::max(m_lo, (rho - h) / d_max);  // m = ρ/D >= ρ/D_max
    if (m_lo >= 1.0) return 0.0;  // the whole ball is outside the obstacle
    const double rho_lo = std::max(0.0, rho - h), rho_hi = rho + h;
    const double d_up = m_lo > 0.0 ? std::min(d_max, rho_hi / m_lo) : d_max;
    return std::max(0.0, d_up * d_up - rho_lo * rho_lo);
  }
};

Gauge gauge_of(const ShapeGeometry& g) {
  Gauge out;
  if (const auto* b = std::get_if<Box>(&g)) {
    out.kind = Gauge::Kind::Box;
    out.half = 0.5 * b->size;
    out.d_min = out.half.minCoeff();
    out.d_max = out.half.norm();
  } else if (const auto* c = std::get_if<ConvexPolyhedron>(&g)) {
    out.kind = Gauge::Kind::Convex;
    const TriangleMesh& mesh = *c->hull;
    for (const auto& v : mesh.vertices) out.centre += v;
    out.centre /= double(mesh.vertices.size());
    out.d_min = 1e300;
    for (const auto& t : mesh.triangles) {  // the same planes as point_potential's gauge
      const Eigen::Vector3d& A = mesh.vertices[std::size_t(t[0])];
      Eigen::Vector3d n = (mesh.vertices[std::size_t(t[1])] - A).cross(mesh.vertices[std::size_t(t[2])] - A);
      const double len = n.norm();
      if (len < 1e-300) continue;
      n /= len;
      const double hf = n.dot(A - out.centre);
      if (hf <= 1e-15) continue;
      out.planes.emplace_back(n.x(), n.y(), n.z(), hf);
      out.d_min = std::min(out.d_min, hf);
    }
    for (const auto& v : mesh.vertices) out.d_max = std::max(out.d_max, (v - out.centre).norm());
  } else if (const auto* e = std::get_if<EllipticalCylinder>(&g)) {
    out.kind = Gauge::Kind::Axial;
    out.half = Eigen::Vector3d(e->radius_x, e->radius_y, 0.5 * e->length);
    out.d_min = std::min(e->radius_x, e->radius_y);
    out.d_max = std::max(e->radius_x, e->radius_y);
    // f = a²b²/(b² + (a² - b²) sin²θ): |f'| <= a²b²Δ/m², |f''| <= a²b²(2Δ²/m³ + 2Δ/m²), with
    // Δ = |a² - b²| and m = min(a², b²) the smallest denominator.
    const double a2 = e->radius_x * e->radius_x, b2 = e->radius_y * e->radius_y;
    const double delta = std::abs(a2 - b2), m = std::min(a2, b2);
    out.df_max = a2 * b2 * delta / (m * m);
    out.ddf_max = a2 * b2 * (2 * delta * delta / (m * m * m) + 2 * delta / (m * m));
  } else if (const auto* cy = std::get_if<Cylinder>(&g)) {
    out.kind = Gauge::Kind::Axial;
    out.half = Eigen::Vector3d(cy->radius, cy->radius, 0.5 * cy->length);
    out.d_min = out.d_max = cy->radius;
  }
  return out;
}

BodyPotential at_point(const Shape& obstacle, const Eigen::Vector3d& x) {
  BodyPotential out;
  const PotentialValue p = point_potential(obstacle, x);
  out.value = out.upper_bound = p.value;
  out.point = x;
  out.gradient = p.gradient;
  return out;
}

// The obstacle's axis (cylinders) or core (capsule) as a zero-radius capsule.
Shape core_of(const Shape& obstacle, double length) { return Shape{Capsule{0.0, length}, obstacle.pose}; }

// The point of the segment [p0, p1] deepest in the body (the body meets the segment): the signed
// distance to a convex body is convex along the segment, so a ternary search finds its minimum.
Eigen::Vector3d segment_point_in(const Shape& body, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
    const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
    if (point_distance(body, p0 + a * (p1 - p0)) < point_distance(body, p0 + b * (p1 - p0)))
      hi = b;
    else
      lo = a;
  }
  return p0 + 0.5 * (lo + hi) * (p1 - p0);
}

// Exact: P = R² - d², d = distance from the core segment (or centre) to the body.
BodyPotential swept_obstacle(const Shape& body, const Shape& obstacle, double radius, double length) {
  BodyPotential out;
  const Eigen::Vector3d ax = obstacle.pose.linear().col(2) * (0.5 * length);
  const Eigen::Vector3d p0 = obstacle.pose.translation() - ax, p1 = obstacle.pose.translation() + ax;
  DistanceRequest req;
  req.signed_distance = false;
  const DistanceResult d = distance(core_of(obstacle, length), body, req);
  if (d.distance >= radius) return out;
  if (d.distance <= 0.0) {  // the core meets the body: P = R² there, its maximum
    out.value = out.upper_bound = radius * radius;
    out.point = length > 0 ? segment_point_in(body, p0, p1) : p0;
    return out;
  }
  return at_point(obstacle, d.point_b);
}

BodyPotential branch_and_bound(const Shape& body, const Shape& obstacle, const Gauge& gauge,
                               const BodyPotentialRequest& req, BodyPotential best) {
  const Pose inv = obstacle.pose.inverse();
  int& evals = best.evaluations;
  auto consider = [&](const Eigen::Vector3d& x) {
    ++evals;
    const PotentialValue p = point_potential(obstacle, x);
    if (p.value > best.value) {
      best.value = p.value;
      best.point = x;
      best.gradient = p.gradient;
      return true;
    }
    return false;
  };
  Aabb box = world_aabb(body);
  if (!detail::clip_to(box, world_aabb(obstacle))) return best;

  struct Cell {
    Eigen::Vector3d c, e;
    double ub;
    bool operator<(const Cell& o) const { return ub < o.ub; }
  };
  std::priority_queue<Cell> heap;
  const double tol = req.tolerance;
  const bool convex_body = is_convex(body.geometry);
  auto push = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& e) {
    const double h = e.norm();
    Eigen::Vector3d p, n;
    const double ds = point_distance(body, c, &p, &n);
    if (ds > h) return;  // the cell misses the body
    // Wholly inside the body: not where the maximum is. Along the ray from any inner point
    // towards the obstacle's centre or axis (which the body does not hold), P grows, and the ray
    // leaves the body through its surface (covered by other cells) before reaching it.
    if (ds < -h) return;
    const Eigen::Vector3d local = inv * c;
    // max of g·u over |u| <= h, c + u in the body: at most |g| h, at most the support gap, and,
    // for a convex body, at most its max over the ball ∩ the half-space of the body's tangent plane
    // at the point nearest to c (n·u <= e, e = -ds).
    auto gap = [&](const Eigen::Vector3d& g_local) {
      const Eigen::Vector3d g = obstacle.pose.linear() * g_local;
      const double gn = g.norm();
      double m = std::min(gn * h, g.dot(support_world(body, g) - c));
      if (convex_body && gn > 0) {
        const double gamma = std::clamp(n.dot(g) / gn, -1.0, 1.0), e = std::clamp(-ds, -h, h);
        if (h * gamma > e) m = std::min(m, gn * (e * gamma + std::sqrt(std::max(0.0, h * h - e * e) * (1 - gamma * gamma))));
      }
      return m;
    };
    const double ub = std::min(gauge.bound(local, h), gauge.smooth_bound(local, h, gap));
    if (ub <= best.value + tol) return;
    consider(ds <= 0 ? c : p);
    heap.push({c, e, ub});
  };
  push(box.center(), 0.5 * (box.max - box.min));
  while (!heap.empty() && heap.top().ub > best.value + tol && evals < req.max_evaluations) {
    const Cell cell = heap.top();
    heap.pop();
    int axis;
    cell.e.maxCoeff(&axis);
    Eigen::Vector3d e = cell.e, d = Eigen::Vector3d::Zero();
    e[axis] *= 0.5;
    d[axis] = e[axis];
    push(cell.c - d, e);
    push(cell.c + d, e);
  }
  // Local polish: projected ascent along the gradient from the best point.
  if (best.value > 0) {
    double t = 1e-3 * (box.max - box.min).norm();
    for (int it = 0; it < 80 && t > 1e-13; ++it) {
      if (best.gradient.norm() < 1e-300) break;
      Eigen::Vector3d y = best.point + t * best.gradient.normalized(), p;
      if (point_distance(body, y, &p) > 0) y = p;
      t *= consider(y) ? 1.5 : 0.5;
    }
  }
  double ub = heap.empty() ? best.value + tol : std::max(heap.top().ub, best.value + tol);
  best.upper_bound = std::max(ub, best.value);
  return best;
}

}  // namespace

BodyPotential body_potential(const Shape& body, const Shape& obstacle, const BodyPotentialRequest& req) {
  if (const auto* s = std::get_if<Sphere>(&obstacle.geometry)) return swept_obstacle(body, obstacle, s->radius, 0.0);
  if (const auto* c = std::get_if<Capsule>(&obstacle.geometry)) return swept_obstacle(body, obstacle, c->radius, c->length);
  if (std::holds_alternative<Mesh>(obstacle.geometry)) {
    DistanceRequest dr;
    dr.mesh_depth = true;
    dr.mesh_depth_tolerance = req.mesh_depth_tolerance;
    const DistanceResult d = distance(body, obstacle, dr);
    if (d.distance >= 0) return {};
    BodyPotential out = at_point(obstacle, d.point_a);  // the body's deepest point
    const double depth = -d.distance, ub = depth + req.mesh_depth_tolerance;
    out.value = std::max(out.value, depth * depth);
    out.upper_bound = ub * ub;
    out.evaluations = d.iterations;
    return out;
  }
  // Quick reject: no overlap, no potential.
  DistanceRequest quick;
  quick.signed_distance = false;
  if (distance(body, obstacle, quick).distance > 0) return {};
  const Gauge gauge = gauge_of(obstacle.geometry);
  BodyPotential start;
  if (gauge.kind == Gauge::Kind::Axial) {
    const double length = 2.0 * gauge.half.z();
    DistanceRequest dr;
    dr.signed_distance = false;
    const DistanceResult d = distance(core_of(obstacle, length), body, dr);
    if (d.distance <= 0.0) {  // the body meets the axis between the ends: the supremum D_max²
      const Eigen::Vector3d ax = obstacle.pose.linear().col(2) * gauge.half.z();
      BodyPotential out;
      out.value = out.upper_bound = gauge.d_max * gauge.d_max;
      out.point = segment_point_in(body, obstacle.pose.translation() - ax, obstacle.pose.translation() + ax);
      return out;
    }
    const Eigen::Vector3d local = obstacle.pose.inverse() * d.point_b;
    const bool circular = gauge.d_min == gauge.d_max;
    // Circular section and the nearest body point between the ends: exact (see the header).
    if (circular && std::abs(local.z()) < gauge.half.z()) return at_point(obstacle, d.point_b);
    start = at_point(obstacle, d.point_b);
  } else {
    const Eigen::Vector3d c = obstacle.pose * gauge.centre;
    Eigen::Vector3d q;
    if (point_distance(body, c, &q) <= 0.0) {  // the body holds the centre: the supremum D_max²
      BodyPotential out;
      out.value = out.upper_bound = gauge.d_max * gauge.d_max;
      out.point = c;
      return out;
    }
    start = at_point(obstacle, q);
  }
  start.upper_bound = 0.0;
  return branch_and_bound(body, obstacle, gauge, req, start);
}

}  // namespace posture
