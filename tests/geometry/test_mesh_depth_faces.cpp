// Mesh depth's search with convex planar faces (planar_faces.hpp) as cell bounds and an early
// ascent from each improved best point, against the search before them (the nearest triangle
// alone, the ascent only at the end): the faces found on box and L-shaped meshes and the chair,
// then random shapes of every type in the chair, a box mesh and an L-shaped prism (and bounded
// queries), where both searches must give the same certified depth, the new one with fewer
// distance-field evaluations, and the thigh on and through the chair seat.
#include <gtest/gtest.h>

#include <random>

#include "../../geometry/src/mesh_bvh.hpp"
#include "../../geometry/src/mesh_depth.hpp"
#include "../../geometry/src/planar_faces.hpp"
#include "posture/distance.hpp"
#include "posture/mesh_io.hpp"
#include "posture/support.hpp"
#include "random_shapes.hpp"
#include "test_meshes.hpp"

using namespace posture;
using namespace posture::test;

namespace {

std::shared_ptr<const TriangleMesh> chair() { return load_mesh(std::string(POSTURE_DATA_DIR) + "/meshes/chair.obj"); }

// Every triangle is in exactly one face, the face its index names; the triangles of a face lie in
// one plane.
void expect_faces_planar(const TriangleMesh& m, const detail::PlanarFaces& faces) {
  ASSERT_EQ(faces.face_of.size(), m.triangles.size());
  auto V = [&](int t, int k) { return m.vertices[std::size_t(m.triangles[std::size_t(t)][std::size_t(k)])]; };
  std::vector<int> seen(m.triangles.size(), 0);
  for (std::size_t f = 0; f < faces.faces.size(); ++f)
    for (int u : faces.faces[f]) {
      ++seen[std::size_t(u)];
      EXPECT_EQ(faces.face_of[std::size_t(u)], int(f));
    }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    EXPECT_EQ(seen[t], 1);
    const std::span<const int> face = faces.of(int(t));
    EXPECT_NE(std::find(face.begin(), face.end(), int(t)), face.end());
    const Eigen::Vector3d n = (V(int(t), 1) - V(int(t), 0)).cross(V(int(t), 2) - V(int(t), 0)).normalized();
    for (int u : face)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(n.dot(V(u, k) - V(int(t), 0)), 0.0, 1e-12);
  }
}

}  // namespace

TEST(MeshDepthFaces, BoxFacesAreRectanglesAndLCapsAreLeftAsTriangles) {
  const auto box = box_mesh(Eigen::Vector3d(0.8, 0.6, 0.5));
  const auto faces = detail::convex_planar_faces(*box);
  expect_faces_planar(*box, faces);
  EXPECT_EQ(faces.faces.size(), 6u);  // 12 triangles, six rectangles
  for (const auto& f : faces.faces) EXPECT_EQ(f.size(), 2u);
  // The L-shaped prism: its side walls are rectangles; its two L-shaped caps are not convex, so
  // their triangles stay alone (the distance to an L is not convex).
  const auto l = l_shape_mesh(0.3, 0.4);
  const auto lf = detail::convex_planar_faces(*l);
  expect_faces_planar(*l, lf);
  int alone = 0, paired = 0;
  for (std::size_t t = 0; t < l->triangles.size(); ++t) (lf.of(int(t)).size() == 1 ? alone : paired) += 1;
  EXPECT_GT(alone, 0);
  EXPECT_GT(paired, 0);
  const auto c = chair();
  const auto cf = detail::convex_planar_faces(*c);
  expect_faces_planar(*c, cf);
  std::size_t grouped = 0;
  for (std::size_t t = 0; t < c->triangles.size(); ++t) grouped += cf.of(int(t)).size() > 1;
  EXPECT_GT(grouped, c->triangles.size() / 2);
}

TEST(MeshDepthFaces, SameDepthAsTheTriangleBoundOnRandomShapesWithFewerEvaluations) {
  std::mt19937 rng(4242);
  const double tol = DistanceRequest{}.mesh_depth_tolerance;
  const std::vector<std::shared_ptr<const TriangleMesh>> meshes{chair(), box_mesh(Eigen::Vector3d(0.8, 0.6, 0.5)),
                                                                l_shape_mesh(0.3, 0.4)};
  long faces_evals = 0, triangle_evals = 0;
  int compared = 0, bounded = 0;
  for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
    const detail::MeshBvh& bvh = detail::mesh_bvh(meshes[mi]);
    const Aabb box = bvh.nodes()[0].box;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 90; ++i) {
      Shape s = random_shape(rng, Kind(i % 6), 1.0);
      s.pose.translation() = box.min + (box.max - box.min).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      const detail::MeshDepth a = detail::mesh_penetration_depth(bvh, s, tol, 20000, 0.0, false);
      const detail::MeshDepth b = detail::mesh_penetration_depth(bvh, s, tol, 20000, 0.0, true);
      if (b.evaluations >= 20000 || a.evaluations >= 20000) continue;  // uncertified: nothing to compare
      SCOPED_TRACE("mesh " + std::to_string(mi) + " " + kind_name(Kind(i % 6)) + " #" + std::to_string(i));
      ++compared;
      faces_evals += a.evaluations;
      triangle_evals += b.evaluations;
      // Both certified within tol of the exact depth, and each bound above the other's point.
      EXPECT_NEAR(a.depth, b.depth, tol);
      EXPECT_GE(a.bound + 1e-12, b.depth);
      EXPECT_GE(b.bound + 1e-12, a.depth);
      EXPECT_LE(a.bound - a.depth, tol + 1e-12);
      if (b.depth > 0) {  // a bounded query below and above the depth: the same verdicts
        ++bounded;
        for (double share : {0.5, 1.5}) {
          const double floor = share * b.depth;
          if (std::abs(floor - b.depth) <= 2 * tol) continue;
          EXPECT_EQ(detail::mesh_penetration_depth(bvh, s, tol, 20000, floor, false).within,
                    detail::mesh_penetration_depth(bvh, s, tol, 20000, floor, true).within);
        }
      }
    }
  }
  std::printf("%d random shapes in 3 meshes (%d penetrating): %ld evaluations, %ld with the previous "
              "search\n", compared, bounded, faces_evals, triangle_evals);
  EXPECT_GT(compared, 200);
  EXPECT_GT(bounded, 100);
  EXPECT_LT(faces_evals, triangle_evals);
}

TEST(MeshDepthFaces, ThighOnAndThroughTheChairSeatNeedsAQuarterOfTheEvaluations) {
  // A thigh-sized capsule (r 6 cm) over the seat slab (0.41 <= z <= 0.45), its axis at 0.49 (its
  // bottom line on the slab's middle plane) and at 0.43 (lying through it): 0.02 deep, along a
  // line and over a flat ridge that the cells must cover.
  const auto mesh = chair();  // alive as long as its cached BVH is used
  const detail::MeshBvh& bvh = detail::mesh_bvh(mesh);
  for (double z : {0.49, 0.43}) {
    SCOPED_TRACE(z);
    Pose p = Pose::Identity();
    p.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    p.translation() = Eigen::Vector3d(0.03, 0.02, z);
    const Shape thigh{Capsule{0.06, 0.3}, p};
    const detail::MeshDepth a = detail::mesh_penetration_depth(bvh, thigh, 1e-4, 20000, 0.0, false);
    const detail::MeshDepth b = detail::mesh_penetration_depth(bvh, thigh, 1e-4, 20000, 0.0, true);
    EXPECT_NEAR(a.depth, 0.02, 1e-9);
    EXPECT_NEAR(b.depth, 0.02, 1e-9);
    std::printf("thigh axis at z %.2f: %d evaluations, %d with the previous search\n", z, a.evaluations, b.evaluations);
    EXPECT_LT(3 * a.evaluations, b.evaluations);
  }
}
