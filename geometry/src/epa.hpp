#pragma once
// EPA (penetration depth) on support maps, from a GJK simplex (convex_solver.hpp), and the
// certificate of a depth over EPA's polytope (epa_cover). Internal to geometry.
#include "convex_solver.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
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

/// EPA from a GJK simplex (any size) for intersecting shapes: depth and witnesses. With
/// stop_below > 0 it stops as soon as the depth is certified <= stop_below (a support plane of the
/// Minkowski difference that close to the origin: the depth is at most its distance), with
/// `within` set and distance = minus the nearest face's distance (a lower bound on the depth).
/// Only live faces are kept (a face seen from the new vertex is swapped out), in buffers reused by
/// the thread's next call: the scans per iteration are over the polytope's current faces.
/// With `state`: a resumable state from the thread's last EPA call (same shapes, `s` unused) is
/// continued (max_it counts the earlier iterations too, the result's iterations are the total),
/// and the state is updated.
/// EPA's polytope: its vertices (points of A - B) and live faces (outward unit normal, distance
/// from the origin), kept per thread and per pair of support map types between calls.
struct EpaFace {
  int i, j, k;
  Eigen::Vector3d n;
  double d;
};
template <class SA, class SB>
struct EpaPolytope {
  std::vector<SimplexVertex> verts;
  std::vector<EpaFace> faces;
  std::vector<std::pair<int, int>> edges;
  std::vector<signed char> in_cap;  // epa_cover's per-vertex cache (-1: not yet known)
  unsigned long calls = 0;
  bool skipped = false;  // a degenerate face was left out: the faces are no longer a closed surface
  static EpaPolytope& of_thread() {
    thread_local EpaPolytope p;
    return p;
  }
};

/// Adds the point w of A - B to the polytope: the faces that see it go, the horizon's edges make
/// new faces with it (`created` counts them).
template <class P>
void epa_expand(P& poly, const SimplexVertex& w, std::size_t& created) {
  auto& verts = poly.verts;
  auto& faces = poly.faces;
  auto& edges = poly.edges;
  const int wi = int(verts.size());
  verts.push_back(w);
  edges.clear();
  auto add_edge = [&](int a, int b) {
    for (std::size_t e = 0; e < edges.size(); ++e)
      if (edges[e].first == b && edges[e].second == a) {
        edges[e] = edges.back();
        edges.pop_back();
        return;
      }
    edges.emplace_back(a, b);
  };
  for (std::size_t f = 0; f < faces.size();) {
    const EpaFace& g = faces[f];
    if (g.n.dot(w.w) - g.d > 1e-14) {  // w above the face's plane
      add_edge(g.i, g.j);
      add_edge(g.j, g.k);
      add_edge(g.k, g.i);
      faces[f] = faces.back();
      faces.pop_back();
    } else {
      ++f;
    }
  }
  for (const auto& e : edges) {
    EpaFace f{e.first, e.second, wi, Eigen::Vector3d::Zero(), 0.0};
    f.n = (verts[std::size_t(f.j)].w - verts[std::size_t(f.i)].w).cross(verts[std::size_t(f.k)].w - verts[std::size_t(f.i)].w);
    const double nn = f.n.norm();
    if (nn < 1e-300) {
      poly.skipped = true;
      continue;
    }
    f.n /= nn;
    f.d = f.n.dot(verts[std::size_t(f.i)].w);
    faces.push_back(f);
    ++created;
  }
}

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
      Face f{i, j, k, (verts[j].w - verts[i].w).cross(verts[k].w - verts[i].w), 0.0};
      double nn = f.n.norm();
      if (nn < 1e-300) {
        f.n = Eigen::Vector3d::UnitX();
        f.d = 1e300;
        return f;
      }
      f.n /= nn;
      if (f.n.dot(verts[i].w - centroid) < 0) {
        std::swap(f.j, f.k);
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
    created = faces.size();
  }
  Face F{};
  for (; it < max_it && !faces.empty(); ++it) {
    std::size_t best = 0;
    for (std::size_t f = 1; f < faces.size(); ++f)
      if (faces[f].d < faces[best].d) best = f;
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
    epa_expand(poly, w, created);
    // A polytope gone bad (rounding: a horizon that is not a loop) makes faces by the thousand;
    // stop at 20 000 made, as the dead-face version did, or the face and edge scans explode.
    if (faces.empty() || created > 20000) break;
  }
  r.iterations = it;
  if (faces.empty()) {
    r.distance = 0.0;
    return r;
  }
  const Eigen::Vector3d p = F.d * F.n;
  const Eigen::Vector3d& A = verts[std::size_t(F.i)].w;
  const Eigen::Vector3d& B = verts[std::size_t(F.j)].w;
  const Eigen::Vector3d& C = verts[std::size_t(F.k)].w;
  const Eigen::Vector3d v0 = B - A, v1 = C - A, v2 = p - A;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  double bv = 0, bw = 0;
  if (std::abs(den) > 1e-300) {
    bv = (d11 * d20 - d01 * d21) / den;
    bw = (d00 * d21 - d01 * d20) / den;
  }
  const double bu = 1.0 - bv - bw;
  r.a = bu * verts[std::size_t(F.i)].a + bv * verts[std::size_t(F.j)].a + bw * verts[std::size_t(F.k)].a;
  r.b = bu * verts[std::size_t(F.i)].b + bv * verts[std::size_t(F.j)].b + bw * verts[std::size_t(F.k)].b;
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

/// A lower bound D - tol on the depth from the polytope of the thread's last EPA call on these
/// support map types (valid while `state` is resumable: no other such call in between), where a
/// cap of directions is certified by other means: true when every face is at least D - tol from
/// the origin or its three vertices' directions lie in the cap {n : n·axis >= cos_cap |n|} (a cap
/// narrower than a hemisphere). Proof (docs/geometry.md, session 13): the faces are a closed
/// surface (EPA's expansion replaces the faces that see the new point by the cone from it over
/// their boundary, so the faces' chain keeps boundary 0, unless a degenerate face was left out:
/// then false), each seen positively from the origin (d_f > 0), so their radial cones cover the
/// sphere; for a unit n in face f's cone the ray t n meets f at t = d_f / (n_f·n) >= d_f, a point
/// of A - B, so h(n) >= d_f; and a spherical triangle whose corners are in the cap is in it (the
/// cap is convex).
template <class SA, class SB>
bool epa_covers(const EpaState& state, double D, double tol, const Eigen::Vector3d& axis, double cos_cap) {
  EpaPolytope<SA, SB>& poly = EpaPolytope<SA, SB>::of_thread();
  if (!state.resumable || state.call != poly.calls || poly.skipped || poly.faces.empty() || !(cos_cap > 0)) return false;
  poly.in_cap.assign(poly.verts.size(), -1);
  auto in_cap = [&](int v) { return vertex_in_cap(poly, v, axis, cos_cap); };
  for (const EpaFace& f : poly.faces) {
    if (!(f.d > 0)) return false;
    if (f.d < D - tol && !(in_cap(f.i) && in_cap(f.j) && in_cap(f.k))) return false;
  }
  return true;
}

/// epa_covers' certificate, grown: EPA's polytope (the thread's last call on these types, `state`
/// resumable) is expanded at the nearest face that is neither D - tol from the origin nor inside
/// the cap, by the support point along its normal, until epa_covers holds (true) or a support
/// value below D - tol shows a direction with h < D - tol, or `max_new` points were added (false).
/// `state` stays resumable: EPA may go on from the grown polytope (its vertices are support points
/// as EPA's are, only not the same iterates as one run).
template <class SA, class SB>
bool epa_cover(const SA& sa, const SB& sb, EpaState& state, double D, double tol, const Eigen::Vector3d& axis,
               double cos_cap, int max_new, int& added) {
  EpaPolytope<SA, SB>& poly = EpaPolytope<SA, SB>::of_thread();
  added = 0;
  if (!state.resumable || state.call != poly.calls || !(cos_cap > 0)) return false;
  poly.in_cap.assign(poly.verts.size(), -1);
  auto in_cap = [&](int v) { return vertex_in_cap(poly, v, axis, cos_cap); };
  for (;;) {
    if (poly.skipped) return false;
    const EpaFace* open = nullptr;
    bool positive = true;
    for (const EpaFace& f : poly.faces) {
      positive = positive && f.d > 0;
      if (f.d < D - tol && (!open || f.d < open->d) && !(in_cap(f.i) && in_cap(f.j) && in_cap(f.k))) open = &f;
    }
    if (!positive || poly.faces.empty()) return false;
    if (!open) return true;  // the certificate of epa_covers holds
    if (added == max_new || state.created > 20000) return false;
    const Eigen::Vector3d n = open->n;
    const double d = open->d;
    const SimplexVertex w = support_md(sa, sb, n);
    const double sd = n.dot(w.w);
    if (sd < D - tol || !(sd - d > 1e-13)) return false;
    epa_expand(poly, w, state.created);
    ++added;
  }
}

}  // namespace posture::detail
