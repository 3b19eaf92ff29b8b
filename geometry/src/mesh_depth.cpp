// Penetration depth in a closed mesh by Lipschitz branch and bound (see mesh_depth.hpp).
//
// f(x) = +dist(x, surface) inside the mesh, -dist outside, is 1-Lipschitz, so over a box cell with
// centre c and half-diagonal h, f <= f(c) + h; also f <= dist(., T) for any triangle T. Cells are
// halved, best upper bound first, across the direction in which f changes; a cell is dropped when
// it misses the shape (signed distance from c to the shape > h) or cannot beat the best value by
// more than the tolerance. Candidate points are cell centres inside the shape and, for centres
// outside it, their projection on the shape.
#include "mesh_depth.hpp"

#include <queue>
#include <span>

#include "aabb_clip.hpp"
#include "posture/distance.hpp"
#include "posture/support.hpp"

namespace posture::detail {

MeshDepth mesh_penetration_depth(const MeshBvh& bvh, const Shape& s, double tolerance, int max_evaluations,
                                 double floor, bool previous_search) {
  MeshDepth out;
  double best = 0.0;  // no point of the shape below the surface yet
  // Cells bounded by this are done: within the tolerance of the best point, or under the floor.
  auto threshold = [&] { return std::max(best + tolerance, floor); };
  auto f = [&](const Eigen::Vector3d& x, Eigen::Vector3d* q) {
    ++out.evaluations;
    const double d = bvh.closest_point(x, q, nullptr);
    return bvh.inside(x) ? d : -d;
  };
  auto consider = [&](const Eigen::Vector3d& x) {
    Eigen::Vector3d q;
    const double v = f(x, &q);
    if (v > best) {
      best = v;
      out.deepest = x;
      out.surface = q;
    }
    return v;
  };
  Aabb box = world_aabb(s);
  if (!clip_to(box, bvh.nodes()[0].box)) return out;

  struct Cell {
    Eigen::Vector3d c, e;
    double ub;
    int axis;  // the axis to split next
    bool operator<(const Cell& o) const { return ub < o.ub; }
  };
  std::priority_queue<Cell> heap;
  auto push = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& e) {
    const double h = e.norm();
    Eigen::Vector3d p;
    const double ds = point_distance(s, c, &p);
    if (ds > h) return;  // the cell misses the shape
    Eigen::Vector3d q;
    int tri = -1;
    ++out.evaluations;
    const double dc = bvh.closest_point(c, &q, &tri);
    const double fc = bvh.inside(c) ? dc : -dc;
    if (ds <= 0) {
      if (fc > best) {
        best = fc;
        out.deepest = c;
        out.surface = q;
      }
    } else if (fc + ds > best) {  // f(p) <= f(c) + |p - c|: evaluate only if it can improve
      consider(p);
    }
    // Upper bounds of f over the cell: Lipschitz, and f(y) <= dist(y, P) for the convex planar
    // face P holding the triangle nearest to c (that triangle alone if its face is not convex), a
    // convex function of y, so its maximum over the box is at a corner. The whole face, not the
    // one triangle: across a rectangle's diagonal a corner is far from either triangle but not
    // from the rectangle (a thigh through the chair seat: 233 evaluations instead of 1097).
    double ub = fc + h;
    if (tri >= 0) {
      const std::span<const int> face =
          previous_search ? std::span<const int>(&tri, 1) : bvh.planar_face(tri);
      double corner = 0;
      for (int k = 0; k < 8 && corner < ub; ++k) {
        const Eigen::Vector3d y = c + Eigen::Vector3d(k & 1 ? e.x() : -e.x(), k & 2 ? e.y() : -e.y(), k & 4 ? e.z() : -e.z());
        double to_face = 1e300, la, lb, lc;
        for (int t : face)
          to_face = std::min(to_face, (closest_point_triangle(y, bvh.vertex(t, 0), bvh.vertex(t, 1), bvh.vertex(t, 2),
                                                              la, lb, lc) - y).norm());
        corner = std::max(corner, to_face);
      }
      ub = std::min(ub, corner);
    }
    if (ub <= threshold()) return;
    // Split across the gradient first (a flat ridge of f needs thin cells, not small ones).
    const Eigen::Vector3d g = dc > 0 ? Eigen::Vector3d((c - q).cwiseAbs() / dc) : Eigen::Vector3d::Ones();
    int axis = 0;
    (g.array() + 0.25).cwiseProduct(e.array()).maxCoeff(&axis);
    heap.push({c, e, ub, axis});
  };
  // Projected ascent along the gradient (away from the nearest surface point), from the best point.
  auto ascend = [&](int steps) {
    Eigen::Vector3d x = out.deepest;
    double t = std::max(10 * tolerance, 1e-3 * box.max.cwiseMax(-box.min).norm());
    for (int it = 0; it < steps && t > 1e-13; ++it) {
      const Eigen::Vector3d g = (x - out.surface).normalized();
      Eigen::Vector3d y = x + t * g, p;
      if (point_distance(s, y, &p) > 0) y = p;
      if (consider(y) > 0 && out.deepest == y) {
        x = y;
        t *= 1.5;
      } else {
        t *= 0.5;
      }
    }
  };
  double ascended_from = 0.0;
  push(box.center(), 0.5 * (box.max - box.min));
  while (!heap.empty() && heap.top().ub > threshold() && out.evaluations < max_evaluations) {
    const Cell cell = heap.top();
    heap.pop();
    Eigen::Vector3d e = cell.e, d = Eigen::Vector3d::Zero();
    e[cell.axis] *= 0.5;
    d[cell.axis] = e[cell.axis];
    push(cell.c - d, e);
    push(cell.c + d, e);
    // Each time the best point gains more than the tolerance (and is deeper than the floor), a
    // short ascent from it: the best value then reaches the top of its ridge at once and prunes
    // every cell bounded by it, instead of waiting for a cell centre to land there (a capsule
    // 1 cm into a cube mesh: 57 evaluations instead of 3379 with the face bound alone).
    if (!previous_search && best > ascended_from + tolerance && best > floor) {
      ascend(20);
      ascended_from = best;
    }
  }
  out.bound = heap.empty() ? threshold() : std::max(heap.top().ub, threshold());
  out.within = floor > 0 && best <= floor;

  // Local refinement: projected ascent from the best point.
  if (best > 0 && !out.within) ascend(80);
  out.depth = best;
  out.bound = std::max(out.bound, best);
  return out;
}

}  // namespace posture::detail
