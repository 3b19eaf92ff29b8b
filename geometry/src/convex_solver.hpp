#pragma once
// GJK (distance with a certified duality gap) on support maps; EPA (penetration depth) is epa.hpp.
// Internal to geometry. Support maps are callables Eigen::Vector3d(const Eigen::Vector3d& dir)
// returning a world point of the shape maximising dir·x.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace posture::detail {

struct ConvexResult {
  double distance = 0.0;  // >= 0 from GJK, < 0 from EPA
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // from a to b
  bool intersecting = false;
  int iterations = 0;
  bool within = false;  // EPA with stop_below: a support plane within stop_below was found
  bool stopped = false;  // GJK with stop_above: its certified lower bound `lower` exceeded it
  double lower = 0.0;
};

struct SimplexVertex {
  Eigen::Vector3d w, a, b;  // w = a - b
};

struct Simplex {
  std::array<SimplexVertex, 4> v;
  std::array<double, 4> lambda{};
  int n = 0;
};

// Closest point of the simplex to the origin; reduces the simplex to the supporting subset and sets
// barycentric weights. Returns false if the origin is inside a full tetrahedron.
bool reduce_simplex(Simplex& s, Eigen::Vector3d& closest);

/// Closest point of triangle ABC to point P, with barycentric weights.
Eigen::Vector3d closest_point_triangle(const Eigen::Vector3d& P, const Eigen::Vector3d& A, const Eigen::Vector3d& B,
                                       const Eigen::Vector3d& C, double& la, double& lb, double& lc);

template <class SA, class SB>
inline SimplexVertex support_md(const SA& sa, const SB& sb, const Eigen::Vector3d& d) {
  SimplexVertex v;
  v.a = sa(d);
  v.b = sb(-d);
  v.w = v.a - v.b;
  return v;
}

/// Where a GJK run stopped, so that a later call can go on from there (the same iterates as one
/// run to the smaller tolerance): its point v of A - B, the smallest |v| seen and the iterations
/// done. `resumable` is false unless it stopped on the duality gap (a duplicate support point or
/// no progress ends GJK for good, as does an intersection).
struct GjkState {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  double best = 0.0;
  int iterations = 0;
  bool resumable = false;
};

/// GJK distance. `guess` is a point of A - B (e.g. centre difference). Stops when the duality
/// gap |v| - (v·w)/|v| <= tol. On intersection returns intersecting = true with the final simplex.
/// With `state`: a resumable state (from an earlier call on the same simplex) is continued
/// (`guess` unused, max_it counts the earlier iterations too, and the result's iterations are the
/// total), and the state is updated. With stop_above > 0 it also stops once its certified lower
/// bound (v·w)/|v| exceeds stop_above: stopped = true, `lower` that bound (distance, a and b are
/// then where it was, an upper bound; not resumable).
template <class SA, class SB>
ConvexResult gjk(const SA& sa, const SB& sb, Eigen::Vector3d guess, double tol, int max_it, Simplex& s,
                 GjkState* state = nullptr, double stop_above = 0.0) {
  ConvexResult r;
  Eigen::Vector3d v;
  double best;
  int it = 0;
  if (state && state->resumable) {
    v = state->v;
    best = state->best;
    it = state->iterations;
  } else {
    if (guess.squaredNorm() < 1e-24) guess = Eigen::Vector3d(1e-6, 0, 0);
    s.n = 0;
    v = guess;
    best = v.norm();
  }
  if (state) state->resumable = false;
  const double eps2 = 1e-26;
  for (; it < max_it; ++it) {
    SimplexVertex w = support_md(sa, sb, -v);
    const double vv = v.squaredNorm();
    const double vw = v.dot(w.w);
    if (s.n > 0) {
      const double vn = std::sqrt(vv);
      if (vn - vw / vn <= tol) {  // certified: lower bound vw/|v| within tol of |v|
        if (state) *state = GjkState{v, best, it, true};
        break;
      }
      if (stop_above > 0 && vw / vn > stop_above) {
        r.stopped = true;
        r.lower = vw / vn;
        break;
      }
      bool dup = false;
      for (int i = 0; i < s.n; ++i) dup = dup || (s.v[i].w - w.w).squaredNorm() < 1e-28;
      if (dup) break;
    }
    s.v[s.n] = w;
    s.lambda[s.n] = 0.0;
    ++s.n;
    Eigen::Vector3d c;
    if (!reduce_simplex(s, c)) {  // origin inside the tetrahedron
      r.intersecting = true;
      r.iterations = it + 1;
      return r;
    }
    const double cn = c.norm();
    if (cn * cn < eps2) {
      r.intersecting = true;
      r.iterations = it + 1;
      return r;
    }
    if (s.n > 1 && cn >= best * (1.0 - 1e-15) && cn <= best) { v = c; break; }  // no progress
    best = std::min(best, cn);
    v = c;
  }
  r.iterations = it;
  r.a.setZero();
  r.b.setZero();
  for (int i = 0; i < s.n; ++i) {
    r.a += s.lambda[i] * s.v[i].a;
    r.b += s.lambda[i] * s.v[i].b;
  }
  r.distance = v.norm();
  r.normal = -v / r.distance;
  return r;
}

}  // namespace posture::detail
