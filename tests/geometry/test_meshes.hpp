#pragma once
// Closed, non-convex (and one open) triangle meshes generated for the geometry tests, with sizes
// that make analytic answers easy: a box, an L-shaped prism, a torus, and an open box.
#include <cmath>
#include <memory>

#include "posture/shapes.hpp"

namespace posture::test {

/// Closed box mesh [-sx/2, sx/2] x [-sy/2, sy/2] x [-sz/2, sz/2], 12 outward triangles. With
/// `open_top`, the two +Z triangles are left out (an open mesh).
inline std::shared_ptr<const TriangleMesh> box_mesh(const Eigen::Vector3d& size, bool open_top = false) {
  auto m = std::make_shared<TriangleMesh>();
  m->source = open_top ? "open box" : "box";
  for (int c = 0; c < 8; ++c)
    m->vertices.emplace_back((c & 1 ? 0.5 : -0.5) * size.x(), (c & 2 ? 0.5 : -0.5) * size.y(), (c & 4 ? 0.5 : -0.5) * size.z());
  // Quads (outward, counter-clockwise seen from outside): -X, +X, -Y, +Y, -Z, +Z.
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (int q = 0; q < 6; ++q) {
    if (open_top && q == 5) continue;
    m->triangles.push_back({quads[q][0], quads[q][1], quads[q][2]});
    m->triangles.push_back({quads[q][0], quads[q][2], quads[q][3]});
  }
  return m;
}

/// Closed L-shaped prism: the polygon (0,0) (2a,0) (2a,a) (a,a) (a,2a) (0,2a) extruded over z in
/// [0, h]. Its reflex (inner) corner edge runs along z at (a, a).
inline std::shared_ptr<const TriangleMesh> l_shape_mesh(double a, double h) {
  auto m = std::make_shared<TriangleMesh>();
  m->source = "L-shape";
  const double xy[6][2] = {{0, 0}, {2 * a, 0}, {2 * a, a}, {a, a}, {a, 2 * a}, {0, 2 * a}};
  for (int k = 0; k < 6; ++k) m->vertices.emplace_back(xy[k][0], xy[k][1], 0.0);  // bottom 0..5
  for (int k = 0; k < 6; ++k) m->vertices.emplace_back(xy[k][0], xy[k][1], h);    // top 6..11
  for (int k = 1; k < 5; ++k) {  // fan from vertex 0 (it sees every other vertex)
    m->triangles.push_back({0, k + 1, k});      // bottom, facing -Z
    m->triangles.push_back({6, 6 + k, 6 + k + 1});  // top, facing +Z
  }
  for (int k = 0; k < 6; ++k) {
    const int n = (k + 1) % 6;
    m->triangles.push_back({k, n, 6 + n});
    m->triangles.push_back({k, 6 + n, 6 + k});
  }
  return m;
}

/// Closed torus about the Z axis: tube centre radius R, tube radius r, nu x nv quads.
inline std::shared_ptr<const TriangleMesh> torus_mesh(double R, double r, int nu, int nv) {
  auto m = std::make_shared<TriangleMesh>();
  m->source = "torus";
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      m->vertices.emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m->triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m->triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

}  // namespace posture::test
