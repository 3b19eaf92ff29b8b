// Narrow phase: closed forms for sphere/capsule pairs and sphere-vs-convex, GJK + EPA for other
// convex pairs, BVH traversal for meshes.
#include "posture/distance.hpp"

#include <cmath>

#include "axial_depth.hpp"
#include "capsule_sandwich.hpp"
#include "epa.hpp"
#include "mesh_bvh.hpp"
#include "mesh_depth.hpp"
#include "posture/support.hpp"
#include "separation_polish.hpp"
#include "straight_sides.hpp"

namespace posture {

namespace {

using detail::ConvexResult;

// World-frame support map of a shape (pose baked in). Cylinders and elliptical cylinders (most
// of GJK's and EPA's calls) are read once: their support is support_local's arithmetic, the same
// values, without the type dispatch per call.
struct WorldSupport {
  const ShapeGeometry* g;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  double rx = 0.0, ry = 0.0, half = 0.0;  // a cylinder's or elliptical cylinder's radii and half length
  bool prism = false;
  WorldSupport(const ShapeGeometry& geom, const Pose& pose) : g(&geom), R(pose.linear()), t(pose.translation()) {
    if (const auto* c = std::get_if<Cylinder>(&geom)) {
      rx = ry = c->radius;
      half = 0.5 * c->length;
      prism = true;
    } else if (const auto* e = std::get_if<EllipticalCylinder>(&geom)) {
      rx = e->radius_x;
      ry = e->radius_y;
      half = 0.5 * e->length;
      prism = true;
    }
  }
  Eigen::Vector3d operator()(const Eigen::Vector3d& d) const {
    const Eigen::Vector3d l = R.transpose() * d;
    if (!prism) return R * support_local(*g, l) + t;
    const Eigen::Vector2d e = ellipse_support(rx, ry, l.x(), l.y());
    return R * Eigen::Vector3d(e.x(), e.y(), l.z() >= 0 ? half : -half) + t;
  }
};

// Sphere and capsule are a core (point / segment along local Z) swept by a radius.
struct Core {
  Eigen::Vector3d p0, p1;
  double radius;
};
bool core_of(const Shape& s, Core& c) {
  if (const auto* sp = std::get_if<Sphere>(&s.geometry)) {
    c.p0 = c.p1 = s.pose.translation();
    c.radius = sp->radius;
    return true;
  }
  if (const auto* cp = std::get_if<Capsule>(&s.geometry)) {
    const Eigen::Vector3d ax = s.pose.linear().col(2) * (0.5 * cp->length);
    c.p0 = s.pose.translation() - ax;
    c.p1 = s.pose.translation() + ax;
    c.radius = cp->radius;
    return true;
  }
  return false;
}

struct SegmentSupport {
  Eigen::Vector3d p0, p1;
  Eigen::Vector3d operator()(const Eigen::Vector3d& d) const { return d.dot(p1 - p0) >= 0 ? p1 : p0; }
};

DistanceResult from_convex(const ConvexResult& r) {
  DistanceResult out;
  out.distance = r.distance;
  out.point_a = r.a;
  out.point_b = r.b;
  out.normal = r.normal;
  out.iterations = r.iterations;
  return out;
}

constexpr double kTouching = 1e-10;  // m: a GJK distance this small may be a missed overlap

// EPA's certified gap for overlapping pairs of axial shapes whose depth the closed-form search
// found but the two balls do not certify: 1e-5 takes 14.3 EPA iterations on overlapping random
// cylinder pairs instead of 22.7 at 1e-9 (1e-7: 18.6, 1e-6: 16.4; 2026-12-14), and the search's
// depth is within ~1e-11 of the exact one where it is taken.
constexpr double kPolishedEpaTolerance = 1e-5;

// EPA's gap before the closed-form depth search from its normal (axial_depth_from): on the
// benchmark's overlapping cylinder pairs 6.9 EPA iterations instead of 15.3 at 1e-5, and the
// search from there ends at the minimiser on 242 of 243 (2026-12-14 session 12).
constexpr double kSearchEpaTolerance = 1e-2;

// The most support points epa_cover adds to EPA's polytope for the certificate of a depth whose
// normal is at a flat end or a side.
constexpr int kCoverPoints = 8;

// GJK's certified gaps at which a separated axial pair's normal is polished
// (separation_polish.hpp), in turn until the polish certifies: at 1e-2, on the benchmark's random
// separated cylinder pairs, 2.9 GJK iterations and 4.6 evaluations of the polish, 99 % certified
// (1e-3: 4.4 and 4.2; 1e-4: 6.0 and 3.8; GJK to 1e-9 takes 14.1). The tighter gaps are for nearly
// touching pairs, where a 1e-2 gap leaves GJK's normal far off.
constexpr double kLooseGaps[] = {1e-2, 1e-4, 1e-6};

// GJK for sa and sb (support maps of `a` and `b`, or with b = nullptr of no known shapes; sa may
// be a's core, `swept` the radius it is swept by). For two axial shapes with the closed forms on
// it stops at each of kLooseGaps, and when the pair is apart the normal is polished: `polished`
// gets the certified answer and true is returned. Otherwise r is GJK's answer at `tolerance` (the
// same iterates as without the early stops).
template <class SA, class SB>
bool gjk_or_polish(const SA& sa, const SB& sb, const Eigen::Vector3d& guess, double tolerance, const DistanceRequest& req,
                   const Shape* a, const Shape* b, double swept, detail::Simplex& simplex, ConvexResult& r,
                   DistanceResult& polished) {
  detail::Axial A, B;
  detail::GjkState state;
  const bool axial = req.closed_forms && a && b && detail::axial_of(*a, A) && detail::axial_of(*b, B);
  auto take = [&](const detail::SeparationPolish& p, int iterations) {
    polished = DistanceResult{};
    polished.distance = p.distance;
    polished.point_a = p.a;
    polished.point_b = p.b;
    polished.normal = (p.b - p.a) / p.distance;
    polished.certified_normal = p.normal;
    polished.iterations = iterations;
    return true;
  };
  auto polish = [&] {
    detail::SeparationPolish p;
    // r.distance is an upper bound: at most `swept`, the shapes overlap.
    if (r.intersecting || !(r.distance > swept + kTouching) || !detail::polish_separation(A, B, r.normal, req.tolerance, p))
      return false;
    return take(p, r.iterations);
  };
  // DistanceRequest::stop_above: a certified lower bound above it ends the measure, the two
  // points given those of the bound (on the shapes or on the capsules about their axes).
  auto stop = [&](double lower, const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, const Eigen::Vector3d& n, int iterations) {
    polished = DistanceResult{};
    polished.distance = lower;
    polished.point_a = pa;
    polished.point_b = pb;
    polished.normal = n;
    polished.iterations = iterations;
    polished.stopped_above = true;
    return true;
  };
  const double above = req.stop_above > 0 ? req.stop_above + swept : 0.0;  // GJK's bound is the core's
  auto stop_gjk = [&] { return stop(r.lower - swept, r.a + swept * r.normal, r.b, r.normal, r.iterations); };
  if (axial && req.stop_above > 0) {  // the capsules about the axes (of the larger semi-axis) hold the shapes
    Eigen::Vector3d pa, pb;
    const double c = segment_segment(A.c - A.half * A.a, A.c + A.half * A.a, B.c - B.half * B.a, B.c + B.half * B.a, &pa, &pb);
    const double ra = std::max(A.rx, A.ry), rb = std::max(B.rx, B.ry);
    if (c - ra - rb > req.stop_above) {
      const Eigen::Vector3d n = (pb - pa) / c;
      return stop(c - ra - rb, pa + ra * n, pb - rb * n, n, 0);
    }
  }
  // First without GJK: the flat ends, then the polish from the axes' closest points' direction
  // (`iterations` then counts the evaluations of h).
  if (detail::SeparationPolish p;
      axial && req.separation_without_gjk && detail::polish_separation_direct(A, B, req.tolerance, p))
    return take(p, std::max(1, p.evaluations));
  if (axial)
    for (const double gap : kLooseGaps) {
      if (!(gap > tolerance)) break;
      r = detail::gjk(sa, sb, guess, gap, req.max_iterations, simplex, &state, above);
      if (r.stopped) return stop_gjk();
      if (!state.resumable) return polish();  // GJK ended for good (see below)
      if (polish()) return true;
    }
  r = detail::gjk(sa, sb, guess, tolerance, req.max_iterations, simplex, &state, above);
  if (r.stopped) return stop_gjk();
  // GJK stalled (a repeated support point or no progress, on nearly touching or nearly parallel
  // sides) is not certified: its normal may be far off, the polish from it may still close.
  return axial && !state.resumable && polish();
}

// `shape_a` and `shape_b` (both or neither): the shapes behind sa and sb, for the polish of an axial pair's depth.
template <class SA, class SB>
DistanceResult convex_pair(const SA& sa, const SB& sb, const Eigen::Vector3d& guess, const DistanceRequest& req,
                           const Shape* shape_a = nullptr, const Shape* shape_b = nullptr) {
  detail::Simplex simplex;
  ConvexResult r;
  if (DistanceResult p; gjk_or_polish(sa, sb, guess, req.tolerance, req, shape_a, shape_b, 0.0, simplex, r, p)) return p;
  // A flat simplex through the origin (e.g. two cylinders with parallel axes, deep in each other)
  // can leave GJK a rounding error from the origin without seeing the overlap: at that distance
  // EPA decides (it reports 0 for shapes that only touch).
  const bool touching = !r.intersecting && r.distance <= kTouching;
  if (!r.intersecting && !touching) return from_convex(r);
  if (!req.signed_distance) {
    DistanceResult out;
    out.distance = 0.0;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (int i = 0; i < simplex.n; ++i) a += simplex.v[i].a;
    out.point_a = out.point_b = a / std::max(1, simplex.n);
    out.iterations = r.iterations;
    return out;
  }
  // Axial pairs (with the closed forms on): EPA to a loose gap, then the closed-form search from
  // its normal, certified by two balls or else by EPA continued to kPolishedEpaTolerance.
  detail::Axial xa, xb;
  const bool axial = req.closed_forms && shape_a && shape_b && detail::axial_of(*shape_a, xa) && detail::axial_of(*shape_b, xb);
  auto depth_result = [&](const detail::AxialDepth& d, int iterations) {
    DistanceResult out;
    out.distance = -d.depth;
    out.point_a = d.a;
    out.point_b = d.b;
    out.normal = d.normal;
    out.iterations = iterations;
    return out;
  };
  // Without EPA where two inscribed balls certify the closed-form Newton's depth (axial_depth.hpp),
  // for a capsule against a cylinder or an elliptical cylinder: 88-90 % of the benchmark's
  // overlapping pairs certified, 3.0 -> 2.1 us per overlapping pair. Two cylinders are certified
  // only 41-51 % of the time from the centres' direction (session 11): they start from EPA's.
  if (detail::AxialDepth d; axial && detail::axial_depth_enabled() && (xa.capsule || xb.capsule) &&
                            detail::axial_depth(xa, xb, *shape_a, *shape_b, req.tolerance, d))
    return depth_result(d, r.iterations);
  const int epa_iterations = std::max(8 * req.max_iterations, 1024);
  ConvexResult e;
  if (axial) {
    detail::EpaState state;
    e = detail::epa(sa, sb, simplex, std::max(req.tolerance, kSearchEpaTolerance), epa_iterations, req.depth_allowance,
                    &state);
    if (!e.within && e.distance < 0) {
      detail::AxialDepth d;
      if (detail::axial_depth_from(xa, xb, *shape_a, *shape_b, e.normal, req.tolerance, d))
        return depth_result(d, r.iterations + e.iterations);
      // Not certified by the balls. A flat end or a side at the search's normal certifies a cap of
      // directions about it (witness_cap), as do two cross-section ellipses through the witnesses
      // by their curvature (curvature_cap; the wider cap is taken), and EPA's polytope the rest
      // once its faces are no nearer than the depth where they leave the cap: EPA's polytope grown
      // where they are (epa_cover, at most kCoverPoints support points), certified to `tolerance`.
      double cos_cap = -1.0;  // the wider of the caps there are (cosines; -1: none)
      if (d.witnessed) {
        const double end_or_side = detail::witness_cap(xa, xb, *shape_a, *shape_b, d, req.tolerance);
        const double curvature = detail::curvature_cap(xa, xb, d, req.tolerance);
        const double kink = detail::side_kink_cap(xa, xb, d, req.tolerance);
        for (const double c : {end_or_side, curvature, kink})
          if (c > 0 && (cos_cap < 0 || c < cos_cap)) cos_cap = c;
      }
      if (cos_cap > 0) {
        int added = 0;
        const bool covered = detail::epa_cover(sa, sb, state, d.depth, req.tolerance, d.normal, cos_cap, kCoverPoints, added);
        e.iterations += added;
        if (covered) return depth_result(d, r.iterations + e.iterations);
      }
      // Else EPA goes on to kPolishedEpaTolerance, and the search's depth is taken when it is no
      // deeper than EPA's upper bound and not below its lower bound.
      e = detail::epa(sa, sb, simplex, std::max(req.tolerance, kPolishedEpaTolerance), epa_iterations,
                      req.depth_allowance, &state);
      if (!e.within && e.distance < 0) {
        if (d.witnessed && d.depth <= detail::axial_pair_value(xa, xb, e.normal).h &&
            d.depth >= -e.distance - req.tolerance)
          return depth_result(d, r.iterations + e.iterations);
        // Otherwise EPA again at `tolerance`, so such a pair gets the general solvers' answer.
        e = detail::epa(sa, sb, simplex, req.tolerance, epa_iterations, req.depth_allowance);
      }
    }
  } else {
    e = detail::epa(sa, sb, simplex, req.tolerance, epa_iterations, req.depth_allowance);
  }
  if (touching && !(e.distance < 0)) return from_convex(r);
  DistanceResult out = from_convex(e);
  out.iterations += r.iterations;
  out.within_allowance = e.within;
  return out;
}

// Core (point/segment) + radius against a convex shape, exact reduction when the core is outside.
DistanceResult swept_vs_convex(const Core& c, const Shape& sa, const Shape& b, const DistanceRequest& req) {
  const WorldSupport sb(b.geometry, b.pose);
  DistanceResult out;
  if (c.p0 == c.p1) {  // point core: closed form
    Eigen::Vector3d q, n;
    const double d = point_distance(b, c.p0, &q, &n);
    if (d > 0 || req.signed_distance) {
      out.distance = d - c.radius;
      out.normal = -n;  // from the sphere towards b (outside), or the way b must move (inside)
      out.point_b = q;
      out.point_a = c.p0 + c.radius * out.normal;  // deepest / nearest point of the sphere
      return out;
    }
    out.distance = 0.0;
    out.point_a = out.point_b = c.p0;
    return out;
  }
  const SegmentSupport core{c.p0, c.p1};
  detail::Simplex simplex;
  ConvexResult r;
  if (DistanceResult p; gjk_or_polish(core, sb, 0.5 * (c.p0 + c.p1) - b.pose.translation(), req.tolerance * 0.5, req,
                                      &sa, &b, c.radius, simplex, r, p))
    return p;
  if (!r.intersecting && r.distance > kTouching) {
    out.distance = r.distance - c.radius;
    out.normal = r.normal;
    out.point_a = r.a + c.radius * r.normal;
    out.point_b = r.b;
    out.iterations = r.iterations;
    return out;
  }
  const WorldSupport full(sa.geometry, sa.pose);
  return convex_pair(full, sb, sa.pose.translation() - b.pose.translation(), req, &sa, &b);
}

DistanceResult swept_pair(const Core& a, const Core& b) {
  DistanceResult out;
  Eigen::Vector3d ca, cb;
  const double d = segment_segment(a.p0, a.p1, b.p0, b.p1, &ca, &cb);
  Eigen::Vector3d n;
  if (d > 1e-12) {
    n = (cb - ca) / d;
  } else {  // cores intersect: the shortest separation is perpendicular to both
    const Eigen::Vector3d u = a.p1 - a.p0, v = b.p1 - b.p0;
    n = u.cross(v);
    if (n.norm() < 1e-12 * std::max(1.0, u.norm() * v.norm())) {
      const Eigen::Vector3d w = u.norm() > v.norm() ? u : v;
      n = w.norm() > 0 ? w.cross(std::abs(w.x()) < 0.6 * w.norm() ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
                       : Eigen::Vector3d::UnitX();
    }
    n.normalize();
  }
  out.distance = d - a.radius - b.radius;
  out.normal = n;
  out.point_a = ca + a.radius * n;
  out.point_b = cb - b.radius * n;
  return out;
}

DistanceResult swap_result(DistanceResult r) {
  std::swap(r.point_a, r.point_b);
  r.normal = -r.normal;
  r.certified_normal = -r.certified_normal;
  return r;
}

DistanceResult mesh_vs(const Shape& m, const Shape& other, const DistanceRequest& req) {
  const auto& mesh = std::get<Mesh>(m.geometry);
  const detail::MeshBvh& bvh = detail::mesh_bvh(mesh.mesh);
  const Pose inv = m.pose.inverse();
  DistanceResult out;
  ConvexResult r;
  bool other_inside = false;
  if (const auto* om = std::get_if<Mesh>(&other.geometry)) {
    const detail::MeshBvh& obvh = detail::mesh_bvh(om->mesh);
    const Pose T = inv * other.pose;
    r = bvh.distance_to_mesh(obvh, T, req.tolerance, req.max_iterations);
    if (!r.intersecting && bvh.closed()) other_inside = bvh.inside(T * om->mesh->vertices[0]);
    if (!r.intersecting && !other_inside && obvh.closed())
      other_inside = obvh.inside(T.inverse() * mesh.mesh->vertices[0]);
  } else {
    const Shape local{other.geometry, inv * other.pose};
    const WorldSupport s(local.geometry, local.pose);
    r = bvh.distance_to_convex(s, world_aabb(local), local.pose.translation(), req.tolerance, req.max_iterations);
    if (!r.intersecting && bvh.closed()) other_inside = bvh.inside(support_world(local, Eigen::Vector3d::UnitX()));
    if (!r.intersecting && !other_inside) {  // the mesh wholly inside the convex shape?
      Eigen::Vector3d dummy;
      other_inside = point_distance(local, mesh.mesh->vertices[0], &dummy) < 0;
    }
  }
  const auto* other_mesh = std::get_if<Mesh>(&other.geometry);
  const bool other_solid = !other_mesh || detail::mesh_bvh(other_mesh->mesh).closed();
  if ((r.intersecting || other_inside) && other_solid && bvh.closed() && req.signed_distance && req.mesh_depth) {
    // With an allowance both searches stop at it; either one deeper is measured in full, and then
    // it is the deeper of the two.
    const double floor = req.depth_allowance;
    detail::MeshDepth d = detail::mesh_penetration_depth(bvh, Shape{other.geometry, inv * other.pose},
                                                         req.mesh_depth_tolerance, req.mesh_depth_max_evaluations, floor);
    out.within_allowance = d.within;
    if (other_mesh) {  // two closed meshes: the deeper of each one's volume in the other
      const detail::MeshDepth e = detail::mesh_penetration_depth(detail::mesh_bvh(other_mesh->mesh),
                                                                 Shape{m.geometry, other.pose.inverse() * m.pose},
                                                                 req.mesh_depth_tolerance, req.mesh_depth_max_evaluations, floor);
      out.within_allowance = d.within && e.within;
      if (e.depth > d.depth) {  // m's deepest point in `other`: witnesses the other way round
        out.distance = -e.depth;
        out.point_a = other.pose * e.deepest;
        out.point_b = other.pose * e.surface;
        out.normal = other.pose.linear() * (e.deepest - e.surface) / e.depth;
        out.iterations = d.evaluations + e.evaluations;
        return out;
      }
      d.evaluations += e.evaluations;
    }
    if (d.depth > 0) {
      out.distance = -d.depth;
      out.point_a = m.pose * d.surface;
      out.point_b = m.pose * d.deepest;
      out.normal = m.pose.linear() * (d.surface - d.deepest) / d.depth;
      out.iterations = d.evaluations;
      return out;
    }
  }
  if (r.intersecting) {
    out.distance = 0.0;
    out.point_a = m.pose * r.a;
    out.point_b = m.pose * r.b;
    out.normal = Eigen::Vector3d::UnitX();
    return out;
  }
  out.distance = other_inside && req.signed_distance ? -r.distance : r.distance;
  out.point_a = m.pose * r.a;
  out.point_b = m.pose * r.b;
  out.normal = m.pose.linear() * r.normal;
  if (out.distance < 0) out.normal = -out.normal;
  out.iterations = r.iterations;
  return out;
}

}  // namespace

double segment_segment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                       const Eigen::Vector3d& q1, Eigen::Vector3d* cp, Eigen::Vector3d* cq) {
  // Ericson, Real-Time Collision Detection, 5.1.9.
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s, t;
  const double eps = 1e-300;
  if (a <= eps && e <= eps) {
    s = t = 0;
  } else if (a <= eps) {
    s = 0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      t = 0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
      if (denom <= 1e-14 * a * e) {  // parallel: take the middle of the overlap for a stable witness
        const double s0 = std::clamp(-c / a, 0.0, 1.0), s1 = std::clamp((b - c) / a, 0.0, 1.0);
        s = 0.5 * (std::min(s0, s1) + std::max(s0, s1));
        t = std::clamp((b * s + f) / e, 0.0, 1.0);
        s = std::clamp((b * t - c) / a, 0.0, 1.0);
      }
    }
  }
  const Eigen::Vector3d x = p0 + s * d1, y = q0 + t * d2;
  if (cp) *cp = x;
  if (cq) *cq = y;
  return (x - y).norm();
}

DistanceResult floor_distance(const Shape& s, double height) {
  DistanceResult r;
  r.point_a = support_world(s, -Eigen::Vector3d::UnitZ());
  r.point_b = Eigen::Vector3d(r.point_a.x(), r.point_a.y(), height);
  r.distance = r.point_a.z() - height;
  r.normal = -Eigen::Vector3d::UnitZ();
  return r;
}

namespace {

DistanceResult unbounded_distance(const Shape& a, const Shape& b, const DistanceRequest& req) {
  Core ca, cb;
  const bool sa = core_of(a, ca), sb = core_of(b, cb);
  if (sa && sb) {
    DistanceResult r = swept_pair(ca, cb);
    if (!req.signed_distance && r.distance < 0) r.distance = 0;
    return r;
  }
  if (DistanceResult r; req.closed_forms && (detail::capsule_sandwich(a, b, req.signed_distance, r) ||
                                             detail::straight_sides(a, b, req.signed_distance, req.tolerance, r)))
    return r;
  const bool ma = std::holds_alternative<Mesh>(a.geometry), mb = std::holds_alternative<Mesh>(b.geometry);
  if (ma) return mesh_vs(a, b, req);
  if (mb) return swap_result(mesh_vs(b, a, req));
  if (sa) return swept_vs_convex(ca, a, b, req);
  if (sb) return swap_result(swept_vs_convex(cb, b, a, req));
  return convex_pair(WorldSupport(a.geometry, a.pose), WorldSupport(b.geometry, b.pose),
                     a.pose.translation() - b.pose.translation(), req, &a, &b);
}

}  // namespace

DistanceResult distance(const Shape& a, const Shape& b, const DistanceRequest& req) {
  DistanceResult r = unbounded_distance(a, b, req);
  if (r.certified_normal.isZero()) r.certified_normal = r.normal;  // set only where it differs
  // Measured in full (closed forms, separated pairs, a depth found deeper or converged below the
  // allowance): within it when the exact distance says so.
  if (req.depth_allowance > 0 && r.distance >= -req.depth_allowance) r.within_allowance = true;
  return r;
}

}  // namespace posture
