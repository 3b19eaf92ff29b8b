// Maximum of an obstacle's point potential over a body shape (see body_potential.hpp).
#include "posture/body_potential.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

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

  // Upper bound of P over the ball of radius h around the local point x.
  double bound(const Eigen::Vector3d& x_in, double h) const {
    const Eigen::Vector3d x = x_in - centre;
    double rho, m;
    switch (kind) {
      case Kind::Box:
        rho = x.norm();
        m = x.cwiseAbs().cwiseQuotient(half).maxCoeff();
        break;
      case Kind::Convex:
        rho = x.norm();
        m = 0.0;
        for (const auto& p : planes) m = std::max(m, p.head<3>().dot(x) / p[3]);
        break;
      case Kind::Axial:
      default:
        if (std::abs(x.z()) - h > half.z()) return 0.0;  // past a flat end
        rho = std::hypot(x.x(), x.y());
        m = std::sqrt(x.x() * x.x() / (half.x() * half.x()) + x.y() * x.y() / (half.y() * half.y()));
        break;
    }
    const double m_lo = m - h / d_min;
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

// The point of the segment [p0, p1] deepest in the body (the body meets the segment).
Eigen::Vector3d segment_point_in(const Shape& body, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  Eigen::Vector3d best = 0.5 * (p0 + p1);
  double best_d = 1e300;
  for (int k = 0; k <= 32; ++k) {
    const Eigen::Vector3d x = p0 + (p1 - p0) * (k / 32.0);
    const double d = point_distance(body, x);
    if (d < best_d) {
      best_d = d;
      best = x;
    }
  }
  return best;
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
  const Aabb ob = world_aabb(obstacle);
  box.min = box.min.cwiseMax(ob.min);
  box.max = box.max.cwiseMin(ob.max);
  if ((box.min.array() > box.max.array()).any()) return best;

  struct Cell {
    Eigen::Vector3d c, e;
    double ub;
    bool operator<(const Cell& o) const { return ub < o.ub; }
  };
  std::priority_queue<Cell> heap;
  const double tol = req.tolerance;
  auto push = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& e) {
    const double h = e.norm();
    Eigen::Vector3d p;
    const double ds = point_distance(body, c, &p);
    if (ds > h) return;  // the cell misses the body
    const double ub = gauge.bound(inv * c, h);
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
