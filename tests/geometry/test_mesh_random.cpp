// Every convex shape type against non-convex meshes (the shipped chair, a torus, an L-shaped
// prism; randomly placed), separated, against a brute force over the mesh's triangles that
// shares nothing with our BVH + GJK: CGAL's AABB tree for spheres (point) and capsules
// (segment), CGAL's exact Polytope_distance_d per triangle for boxes and convex polyhedra, and
// alternating projections per triangle for cylinders and elliptical cylinders.
#include <gtest/gtest.h>

#include <random>

#include "posture/cgal_reference.hpp"
#include "posture/distance.hpp"
#include "posture/mesh_io.hpp"
#include "posture/support.hpp"
#include "random_shapes.hpp"
#include "test_meshes.hpp"

using namespace posture;
using namespace posture::test;

namespace {

// Closest point of triangle ABC to p: the plane projection if it falls inside, else the nearest
// of the three edges (written independently of the library's Voronoi-region version).
Eigen::Vector3d project_on_triangle(const Eigen::Vector3d& p, const std::array<Eigen::Vector3d, 3>& t) {
  const Eigen::Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
  const Eigen::Vector3d x = p - n.dot(p - t[0]) * n;
  bool in = true;
  for (int k = 0; k < 3; ++k) in = in && (t[(k + 1) % 3] - t[k]).cross(x - t[k]).dot(n) >= 0;
  if (in) return x;
  Eigen::Vector3d best = t[0];
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d a = t[k], e = t[(k + 1) % 3] - a;
    const Eigen::Vector3d y = a + std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0) * e;
    if ((y - p).squaredNorm() < (best - p).squaredNorm()) best = y;
  }
  return best;
}

// Distance between a convex shape and a triangle by alternating projections (separated sets).
double alternating_projections(const Shape& s, const std::array<Eigen::Vector3d, 3>& t) {
  Eigen::Vector3d x = s.pose.translation(), y = project_on_triangle(x, t);
  double prev = 1e300;
  for (int it = 0; it < 200000; ++it) {
    point_distance(s, y, &x);
    y = project_on_triangle(x, t);
    const double d = (x - y).norm();
    if (prev - d < 1e-15) break;
    prev = d;
  }
  return (x - y).norm();
}

std::vector<std::array<Eigen::Vector3d, 3>> candidates(const cgal::MeshReference& ref, const Shape& s, double ub) {
  const Aabb b = world_aabb(s).inflated(ub);
  std::vector<std::array<Eigen::Vector3d, 3>> out;
  for (int t : ref.triangles_in_box(b.min, b.max)) out.push_back(ref.triangle(t));
  return out;
}

// Brute-force distance from the convex shape s to the mesh surface (s outside the mesh).
double brute_force(const cgal::MeshReference& ref, const Shape& s) {
  if (const auto* sp = std::get_if<Sphere>(&s.geometry)) return ref.point_distance(s.pose.translation()) - sp->radius;
  if (const auto* c = std::get_if<Capsule>(&s.geometry)) {
    const Eigen::Vector3d ax = s.pose.linear().col(2) * (0.5 * c->length);
    return ref.segment_distance(s.pose.translation() - ax, s.pose.translation() + ax) - c->radius;
  }
  // Any point of the shape gives an upper bound; triangles within it are the candidates.
  const double ub = ref.point_distance(support_world(s, Eigen::Vector3d::UnitX()));
  double best = ub;
  const bool polytope = std::holds_alternative<Box>(s.geometry) || std::holds_alternative<ConvexPolyhedron>(s.geometry);
  const std::vector<Eigen::Vector3d> verts = polytope ? cgal::polytope_vertices(s) : std::vector<Eigen::Vector3d>{};
  for (const auto& t : candidates(ref, s, ub))
    best = std::min(best, polytope ? cgal::polytope_distance(verts, {t[0], t[1], t[2]}).distance : alternating_projections(s, t));
  return best;
}

}  // namespace

TEST(MeshRandom, ConvexShapesAgainstNonConvexMeshes) {
  const std::vector<std::pair<std::string, std::shared_ptr<const TriangleMesh>>> meshes = {
      {"chair", load_mesh(std::string(POSTURE_DATA_DIR) + "/meshes/chair.obj")},
      {"torus", torus_mesh(0.4, 0.12, 24, 12)},
      {"L", l_shape_mesh(0.3, 0.25)}};
  const Kind kinds[] = {Kind::Sphere, Kind::Capsule, Kind::Box, Kind::Convex, Kind::Cylinder, Kind::EllipticalCylinder};
  for (const auto& [name, mesh] : meshes)
    for (Kind k : kinds) {
      SCOPED_TRACE(name + " vs " + kind_name(k));
      std::mt19937 rng(9100 + 10 * int(k) + int(name.size()));
      const Shape m{Mesh{mesh}, random_pose(rng, 0.5)};
      const cgal::MeshReference ref(*mesh, m.pose);
      const Aabb box = world_aabb(m);
      const bool iterative = k == Kind::Cylinder || k == Kind::EllipticalCylinder;
      const bool polytope = k == Kind::Box || k == Kind::Convex;
      const int wanted = iterative ? 50 : polytope ? 100 : 300;
      const double tol = iterative ? 1e-6 : 2e-9;  // alternating projections converge to ~1e-7
      std::uniform_real_distribution<double> u(0.0, 1.0);
      int tested = 0;
      double max_err = 0;
      for (int i = 0; tested < wanted && i < 50 * wanted; ++i) {
        Shape s{random_geometry(rng, k), random_pose(rng, 1.0)};
        const Eigen::Vector3d lo = box.min.array() - 0.3, hi = box.max.array() + 0.3;
        s.pose.translation() = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
        const DistanceResult r = distance(m, s);
        if (r.distance < 1e-3 || ref.inside(support_world(s, Eigen::Vector3d::UnitX()))) continue;
        ++tested;
        const double ref_d = brute_force(ref, s);
        ASSERT_NEAR(r.distance, ref_d, tol) << "#" << i;
        max_err = std::max(max_err, std::abs(r.distance - ref_d));
        EXPECT_LT(ref.point_distance(r.point_a), 1e-9);
        EXPECT_LT(std::abs(point_distance(s, r.point_b)), 1e-7);
        EXPECT_NEAR((r.point_a - r.point_b).norm(), r.distance, 1e-9);
      }
      EXPECT_EQ(tested, wanted);
      std::printf("%s vs %s: %d separated pairs, max |d - brute force| %.2e\n", name.c_str(), kind_name(k), tested, max_err);
    }
}
