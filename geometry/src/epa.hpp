#pragma once
// EPA (penetration depth) on support maps, from a GJK simplex (convex_solver.hpp), and the
// certificate of a depth over EPA's polytope (epa_cover). Internal to geometry.
#include "convex_solver.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace posture::detail {

/// Where an EPA run stopped on its tolerance, so that the next call on the same thread can go on
/// from its polytope to a smaller tolerance (the same iterates as one run to it): valid only if
/// no other EPA with the same support map types ran on the thread in between (`call` checks).
struct EpaState {
  bool resumable = false;
  unsigned long call = 0;
  int iterations = 0;
  std::size_t created = 0;
};

/// EPA's polytope: its vertices (points of A - B) and faces (outward unit normal, distance from
/// the origin, the three faces across its edges), kept per thread and per pair of support map
/// types between calls. A removed face stays in `faces` with alive = false and d = +inf (so the
/// nearest-face scan never takes it) until a new face reuses its slot.
struct EpaFace {
  std::array<int, 3> v;    // vertices, counter-clockwise seen from outside: n ∝ (v1 - v0) × (v2 - v0)
  std::array<int, 3> adj;  // adj[e]: the face across edge (v[e], v[e+1 mod 3]); -1 where a degenerate face was left out
  Eigen::Vector3d n;
  double d;
  bool alive;
};
template <class SA, class SB>
struct EpaPolytope {
  std::vector<SimplexVertex> verts;
  std::vector<EpaFace> faces;
  std::vector<int> free_slots;  // removed faces' slots, reused by the next new faces
  int live = 0;                 // faces alive
  struct Horizon {
    int a, b;      // the edge a -> b of a removed face
    int out, eo;   // the face kept across it (-1: none) and its edge b -> a
    int face;      // the new face (a, b, w), -1 if degenerate
    bool linked;   // its edge (w, a) matched
  };
  std::vector<Horizon> horizon;
  std::vector<std::array<int, 3>> stack;  // the walk: face, next edge, edges left
  std::vector<signed char> in_cap;  // epa_cover's per-vertex cache (-1: not yet known)
  unsigned long calls = 0;
  bool skipped = false;  // a degenerate face was left out: the faces are no longer a closed surface
  static EpaPolytope& of_thread() {
    thread_local EpaPolytope p;
    return p;
  }
};

/// Adds the point w of A - B to the polytope, given a face `start` that sees it (w above its
/// plane by more than 1e-14): the faces that see it go, found by a walk over the faces' adjacency
/// from `start` (the connected set of such faces: all of them on a convex polytope, the set the
/// scan of every face found until 2026-12-15), and the cone from w over the boundary of that set
/// (the horizon, its edges in loop order from the walk) replaces them (`created` counts the new
/// faces). Each face's neighbours are kept: a new face's across the horizon edge is the face kept
/// there, across its two edges at w the new faces on the horizon edges from and to its ends. So
/// the faces stay a closed surface (chain boundary 0), as with the scan; a degenerate new face is
/// left out (`skipped`, its neighbours' edges then face -1).
template <class P>
void epa_expand(P& poly, const SimplexVertex& w, std::size_t& created, int start) {
  auto& verts = poly.verts;
  auto& faces = poly.faces;
  auto& horizon = poly.horizon;
  auto& stack = poly.stack;
  const int wi = int(verts.size());
  verts.push_back(w);
  auto sees = [&](const EpaFace& g) { return g.n.dot(w.w) - g.d > 1e-14; };
  if (!sees(faces[std::size_t(start)])) return;
  auto remove = [&](int f) {
    EpaFace& g = faces[std::size_t(f)];
    g.alive = false;
    g.d = std::numeric_limits<double>::infinity();
    poly.free_slots.push_back(f);
    --poly.live;
  };
  horizon.clear();
  stack.clear();
  remove(start);
  stack.push_back({start, 0, 3});
  while (!stack.empty()) {
    std::array<int, 3>& top = stack.back();
    if (top[2] == 0) {
      stack.pop_back();
      continue;
    }
    const int f = top[0], e = top[1];
    top[1] = e == 2 ? 0 : e + 1;
    --top[2];
    const EpaFace& g = faces[std::size_t(f)];
    const int a = g.v[std::size_t(e)], b = g.v[e == 2 ? 0 : std::size_t(e) + 1], nb = g.adj[std::size_t(e)];
    if (nb < 0) {
      horizon.push_back({a, b, -1, -1, -1, false});
      continue;
    }
    const EpaFace& h = faces[std::size_t(nb)];
    if (!h.alive) continue;  // removed in this step: an inner edge of the removed set
    const int eh = h.v[0] == b ? 0 : h.v[1] == b ? 1 : 2;  // h's edge b -> a
    if (sees(h)) {
      remove(nb);
      stack.push_back({nb, eh == 2 ? 0 : eh + 1, 2});  // on from a, the edges a -> c -> b
    } else {
      horizon.push_back({a, b, nb, eh, -1, false});
    }
  }
  for (auto& t : horizon) {
    const Eigen::Vector3d& va = verts[std::size_t(t.a)].w;
    Eigen::Vector3d n = (verts[std::size_t(t.b)].w - va).cross(w.w - va);
    const double nn = n.norm();
    if (nn < 1e-300) {
      poly.skipped = true;
      if (t.out >= 0) faces[std::size_t(t.out)].adj[std::size_t(t.eo)] = -1;
      continue;
    }
    n /= nn;
    if (poly.free_slots.empty()) {
      t.face = int(faces.size());
      faces.emplace_back();
    } else {
      t.face = poly.free_slots.back();
      poly.free_slots.pop_back();
    }
    EpaFace& f = faces[std::size_t(t.face)];
    f.v = {t.a, t.b, wi};
    f.adj = {t.out, -1, -1};
    f.n = n;
    f.d = n.dot(va);
    f.alive = true;
    if (t.out >= 0) faces[std::size_t(t.out)].adj[std::size_t(t.eo)] = t.face;
    ++poly.live;
    ++created;
  }
  // The new faces' edges at w: (b, w) of the face on a -> b meets (w, b) of the face on the
  // horizon edge b -> c, the next one in the walk's loop order (else searched: a horizon through
  // a vertex twice).
  const std::size_t H = horizon.size();
  for (std::size_t t = 0; t < H; ++t) {
    const int b = horizon[t].b;
    std::size_t u = t + 1 == H ? 0 : t + 1;
    if (horizon[u].a != b || horizon[u].linked) {
      u = H;
      for (std::size_t k = 0; k < H; ++k)
        if (horizon[k].a == b && !horizon[k].linked) {
          u = k;
          break;
        }
    }
    const int ft = horizon[t].face;
    if (u == H) {  // no partner: a hole left by a degenerate face
      if (ft >= 0) faces[std::size_t(ft)].adj[1] = -1;
      continue;
    }
    horizon[u].linked = true;
    const int fu = horizon[u].face;
    if (ft >= 0) faces[std::size_t(ft)].adj[1] = fu;
    if (fu >= 0) faces[std::size_t(fu)].adj[2] = ft;
  }
}

/// EPA from a GJK simplex (any size) for intersecting shapes: depth and witnesses. With
/// stop_below > 0 it stops as soon as the depth is certified <= stop_below (a support plane of the
/// Minkowski difference that close to the origin: the depth is at most its distance), with
/// `within` set and distance = minus the nearest face's distance (a lower bound on the depth).
/// The polytope (EpaPolytope, buffers reused by the thread's next call) keeps each face's
/// neighbours, so an iteration scans the faces once, for the nearest, and walks from it to the
/// faces the new point sees (epa_expand); removed faces' slots are reused.
/// With `state`: a resumable state from the thread's last EPA call (same shapes, `s` unused) is
/// continued (max_it counts the earlier iterations too, the result's iterations are the total),
/// and the state is updated.
template <class SA, class SB>
ConvexResult epa(const SA& sa, const SB& sb, Simplex s, double tol, int max_it, double stop_below = 0.0,
                 EpaState* state = nullptr) {
  ConvexResult r;
  r.intersecting = true;
  using Face = EpaFace;
  EpaPolytope<SA, SB>& poly = EpaPolytope<SA, SB>::of_thread();
  std::vector<SimplexVertex>& verts = poly.verts;
  std::vector<Face>& faces = poly.faces;
  unsigned long& calls = poly.calls;
  int it = 0;
  std::size_t created = 0;  // every face ever made, swapped-out ones too: the stop rule
  const bool resume = state && state->resumable && state->call == calls;
  if (state) state->resumable = false;
  if (resume) {
    it = state->iterations;
    created = state->created;
  } else {
    ++calls;
    verts.clear();
    faces.clear();
    poly.free_slots.clear();
    poly.live = 0;
    poly.skipped = false;
    for (int i = 0; i < s.n; ++i) verts.push_back(s.v[i]);
    static const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(),
                                            Eigen::Vector3d::UnitY(),  -Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
    if (verts.empty()) verts.push_back(support_md(sa, sb, Eigen::Vector3d::UnitX()));
    if (verts.size() == 1) {
      for (const auto& d : axes) {
        SimplexVertex w = support_md(sa, sb, d);
        if ((w.w - verts[0].w).squaredNorm() > 1e-20) {
          verts.push_back(w);
          break;
        }
      }
    }
    if (verts.size() == 2) {
      const Eigen::Vector3d d = (verts[1].w - verts[0].w).normalized();
      Eigen::Vector3d p = d.cross(std::abs(d.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).normalized();
      for (int k = 0; k < 6 && verts.size() == 2; ++k) {
        SimplexVertex w = support_md(sa, sb, p);
        if ((w.w - verts[0].w).cross(d).norm() > 1e-10) verts.push_back(w);
        p = Eigen::AngleAxisd(M_PI / 3, d) * p;
      }
    }
    if (verts.size() == 3) {
      const Eigen::Vector3d n = (verts[1].w - verts[0].w).cross(verts[2].w - verts[0].w);
      SimplexVertex w = support_md(sa, sb, n);
      if (std::abs(n.normalized().dot(w.w - verts[0].w)) < 1e-10) w = support_md(sa, sb, -n);
      verts.push_back(w);
    }
    if (verts.size() < 4) {
      r.distance = 0.0;
      r.a = verts[0].a;
      r.b = verts[0].b;
      return r;
    }
    const Eigen::Vector3d centroid = 0.25 * (verts[0].w + verts[1].w + verts[2].w + verts[3].w);
    auto make_face = [&](int i, int j, int k) {
      Face f{{i, j, k}, {-1, -1, -1}, (verts[j].w - verts[i].w).cross(verts[k].w - verts[i].w), 0.0, true};
      double nn = f.n.norm();
      if (nn < 1e-300) {
        f.n = Eigen::Vector3d::UnitX();
        f.d = 1e300;
        return f;
      }
      f.n /= nn;
      if (f.n.dot(verts[i].w - centroid) < 0) {
        std::swap(f.v[1], f.v[2]);
        f.n = -f.n;
      }
      f.d = f.n.dot(verts[i].w);
      return f;
    };
    for (const auto& [i, j, k] : {std::array<int, 3>{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}) {
      const Face f = make_face(i, j, k);
      if (f.d < 1e300) faces.push_back(f);  // a degenerate face is left out
      else poly.skipped = true;
    }
    // The neighbours: the face with the reverse of each edge (-1 where a degenerate one is out).
    for (EpaFace& f : faces)
      for (std::size_t e = 0; e < 3; ++e) {
        const int a = f.v[e], b = f.v[(e + 1) % 3];
        for (std::size_t g = 0; g < faces.size() && f.adj[e] < 0; ++g)
          for (std::size_t k = 0; k < 3; ++k)
            if (faces[g].v[k] == b && faces[g].v[(k + 1) % 3] == a) f.adj[e] = int(g);
      }
    poly.live = int(faces.size());
    created = faces.size();
  }
  Face F{};
  for (; it < max_it && poly.live > 0; ++it) {
    std::size_t best = 0;  // the nearest face (removed ones are at +inf), the first of equals
    double nearest = faces[0].d;
    for (std::size_t f = 1; f < faces.size(); ++f)
      if (faces[f].d < nearest) {
        nearest = faces[f].d;
        best = f;
      }
    F = faces[best];
    SimplexVertex w = support_md(sa, sb, F.n);
    const double sd = F.n.dot(w.w);
    if (sd - F.d <= tol) {
      if (state) *state = EpaState{true, calls, it, created};
      break;
    }
    if (sd <= stop_below) {
      r.within = true;
      break;
    }
    epa_expand(poly, w, created, int(best));
    // A polytope gone bad (rounding) could make faces by the thousand: stop at 20 000 made, as
    // the dead-face and the scanning versions did.
    if (poly.live == 0 || created > 20000) break;
  }
  r.iterations = it;
  if (poly.live == 0) {
    r.distance = 0.0;
    return r;
  }
  const Eigen::Vector3d p = F.d * F.n;
  const std::size_t i0 = std::size_t(F.v[0]), i1 = std::size_t(F.v[1]), i2 = std::size_t(F.v[2]);
  const Eigen::Vector3d& A = verts[i0].w;
  const Eigen::Vector3d& B = verts[i1].w;
  const Eigen::Vector3d& C = verts[i2].w;
  const Eigen::Vector3d v0 = B - A, v1 = C - A, v2 = p - A;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  double bv = 0, bw = 0;
  if (std::abs(den) > 1e-300) {
    bv = (d11 * d20 - d01 * d21) / den;
    bw = (d00 * d21 - d01 * d20) / den;
  }
  const double bu = 1.0 - bv - bw;
  r.a = bu * verts[i0].a + bv * verts[i1].a + bw * verts[i2].a;
  r.b = bu * verts[i0].b + bv * verts[i1].b + bw * verts[i2].b;
  r.distance = -std::max(F.d, 0.0);
  r.normal = F.n;
  return r;
}

/// Whether vertex v's direction is in the cap {n : n·axis >= cos_cap |n|} (cached in poly.in_cap).
template <class P>
bool vertex_in_cap(P& poly, int v, const Eigen::Vector3d& axis, double cos_cap) {
  if (std::size_t(v) >= poly.in_cap.size()) poly.in_cap.resize(poly.verts.size(), -1);
  signed char& c = poly.in_cap[std::size_t(v)];
  if (c < 0) {
    const Eigen::Vector3d& w = poly.verts[std::size_t(v)].w;
    c = axis.dot(w) >= cos_cap * w.norm();
  }
  return c == 1;
}

/// Whether face f's part of the sphere has h >= D - tol, where the cap {n : n·axis >= cos_cap}
/// (half-angle cap_angle = acos cos_cap) is certified by other means: f is at least D - tol from
/// the origin; or its three vertices' directions lie in the cap (so does its spherical triangle:
/// a cap narrower than a hemisphere is convex); or (since 2026-12-15) the directions where its
/// plane's bound falls short, {n : n_f·n > d_f / (D - tol)} (a cap about n_f of half-angle
/// acos(d_f / (D - tol))), lie in the cap: elsewhere in f's cone the ray t n meets f at
/// t = d_f / (n_f·n) >= D - tol. Angles by acos carry ~1e-8 rad of rounding: 1e-7 rad is added.
template <class P>
bool face_certified(P& poly, const EpaFace& f, double D, double tol, const Eigen::Vector3d& axis, double cos_cap,
                    double cap_angle) {
  if (f.d >= D - tol) return true;
  if (vertex_in_cap(poly, f.v[0], axis, cos_cap) && vertex_in_cap(poly, f.v[1], axis, cos_cap) &&
      vertex_in_cap(poly, f.v[2], axis, cos_cap))
    return true;
  const double short_angle = std::acos(std::min(1.0, f.d / (D - tol)));
  return std::acos(std::clamp(f.n.dot(axis), -1.0, 1.0)) + short_angle + 1e-7 <= cap_angle;
}

/// A lower bound D - tol on the depth from the polytope of the thread's last EPA call on these
/// support map types (valid while `state` is resumable: no other such call in between), where a
/// cap of directions is certified by other means: true when every face is `face_certified`
/// (cos_cap > 0: a cap narrower than a hemisphere; D - tol > 0). Proof (docs/geometry.md,
/// sessions 13 and 14): the faces are a closed surface (EPA's expansion replaces the faces that
/// see the new point by the cone from it over their boundary, so the faces' chain keeps boundary
/// 0, unless a degenerate face was left out: then false), each seen positively from the origin
/// (d_f > 0), so their radial cones cover the sphere; for a unit n in face f's cone the ray t n
/// meets f at t = d_f / (n_f·n) >= d_f, a point of A - B, so h(n) >= t.
template <class SA, class SB>
bool epa_covers(const EpaState& state, double D, double tol, const Eigen::Vector3d& axis, double cos_cap) {
  EpaPolytope<SA, SB>& poly = EpaPolytope<SA, SB>::of_thread();
  if (!state.resumable || state.call != poly.calls || poly.skipped || poly.live == 0 || !(cos_cap > 0) ||
      !(D - tol > 0))
    return false;
  poly.in_cap.assign(poly.verts.size(), -1);
  const double cap_angle = std::acos(std::min(1.0, cos_cap));
  for (const EpaFace& f : poly.faces) {
    if (!f.alive) continue;
    if (!(f.d > 0)) return false;
    if (!face_certified(poly, f, D, tol, axis, cos_cap, cap_angle)) return false;
  }
  return true;
}

/// epa_covers' certificate, grown: EPA's polytope (the thread's last call on these types, `state`
/// resumable) is expanded at the nearest face that is not `face_certified`, by the support point
/// along its normal, until epa_covers holds (true) or a support
/// value below D - tol shows a direction with h < D - tol, or `max_new` points were added (false).
/// `state` stays resumable: EPA may go on from the grown polytope (its vertices are support points
/// as EPA's are, only not the same iterates as one run).
template <class SA, class SB>
bool epa_cover(const SA& sa, const SB& sb, EpaState& state, double D, double tol, const Eigen::Vector3d& axis,
               double cos_cap, int max_new, int& added) {
  EpaPolytope<SA, SB>& poly = EpaPolytope<SA, SB>::of_thread();
  added = 0;
  if (!state.resumable || state.call != poly.calls || !(cos_cap > 0) || !(D - tol > 0)) return false;
  poly.in_cap.assign(poly.verts.size(), -1);
  const double cap_angle = std::acos(std::min(1.0, cos_cap));
  for (;;) {
    if (poly.skipped) return false;
    int open = -1;
    bool positive = true;
    for (std::size_t k = 0; k < poly.faces.size(); ++k) {
      const EpaFace& f = poly.faces[k];
      if (!f.alive) continue;
      positive = positive && f.d > 0;
      if ((open < 0 || f.d < poly.faces[std::size_t(open)].d) && !face_certified(poly, f, D, tol, axis, cos_cap, cap_angle))
        open = int(k);
    }
    if (!positive || poly.live == 0) return false;
    if (open < 0) return true;  // the certificate of epa_covers holds
    if (added == max_new || state.created > 20000) return false;
    const Eigen::Vector3d n = poly.faces[std::size_t(open)].n;
    const double d = poly.faces[std::size_t(open)].d;
    const SimplexVertex w = support_md(sa, sb, n);
    const double sd = n.dot(w.w);
    if (sd < D - tol || !(sd - d > 1e-13)) return false;
    epa_expand(poly, w, state.created, open);
    ++added;
  }
}

}  // namespace posture::detail
