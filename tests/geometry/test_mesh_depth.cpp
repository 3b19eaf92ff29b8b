// Penetration depth against closed non-convex meshes: the depth of the shape's deepest point below
// the mesh surface. Analytic cases (a sphere in a box-shaped mesh, a capsule in an L-shaped
// prism, a sphere in the shipped chair's seat), an independent check on random spheres (CGAL's
// AABB tree evaluates the depth at the witness and at sampled points of the sphere), and open
// meshes, which have no inside and never report a negative distance.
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

const double kTol = DistanceRequest{}.mesh_depth_tolerance;

DistanceRequest with_depth() {
  DistanceRequest r;
  r.mesh_depth = true;
  return r;
}

Pose at(const Eigen::Vector3d& t) {
  Pose p = Pose::Identity();
  p.translation() = t;
  return p;
}

Shape capsule_between(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r) {
  Pose p = at(0.5 * (p0 + p1));
  p.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (p1 - p0).normalized()).toRotationMatrix();
  return Shape{Capsule{r, (p1 - p0).norm()}, p};
}

// Checks distance(mesh, s) = -depth within the certified tolerance, both argument orders, and the
// witnesses: point_b in s, point_a on the mesh surface, |pa - pb| = depth, normal from pb to pa.
void expect_depth(const Shape& mesh, const Shape& s, double depth, const std::string& what) {
  SCOPED_TRACE(what);
  const DistanceResult r = distance(mesh, s, with_depth()), q = distance(s, mesh, with_depth());
  EXPECT_NEAR(r.distance, -depth, kTol);
  EXPECT_NEAR(q.distance, r.distance, 1e-12);
  EXPECT_LE(point_distance(s, r.point_b), 1e-9);
  EXPECT_NEAR(std::abs(point_distance(mesh, r.point_a)), 0.0, 1e-9);
  EXPECT_NEAR((r.point_a - r.point_b).norm(), -r.distance, 1e-9);
  EXPECT_NEAR((r.point_b + (-r.distance) * r.normal - r.point_a).norm(), 0.0, 1e-9);
  std::printf("%-40s depth %.9f (exact %.9f), %d evaluations\n", what.c_str(), -r.distance, depth, r.iterations);
}

}  // namespace

TEST(MeshDepth, SphereInBoxShapedMesh) {
  std::mt19937 rng(31);
  const Pose P = random_pose(rng, 1.0);  // the whole configuration, placed anywhere
  const Shape box{Mesh{box_mesh(Eigen::Vector3d(1, 1, 1))}, P};
  // Near the +X face: the deepest point is the sphere's far side, 0.2 + 0.1 below the face.
  expect_depth(box, Shape{Sphere{0.1}, P * at({0.3, 0, 0})}, 0.3, "sphere near a face");
  // At the centre: the deepest point of the sphere is the box's centre, 0.5 deep.
  expect_depth(box, Shape{Sphere{0.2}, P * at({0, 0, 0})}, 0.5, "sphere at the centre");
  // Straddling the face: 0.05 of the sphere is under it.
  expect_depth(box, Shape{Sphere{0.1}, P * at({0.55, 0, 0})}, 0.05, "sphere across a face");
  // Near an edge, 0.1 from two faces: the deepest point balances both, 0.1 + 0.05/sqrt(2) deep.
  expect_depth(box, Shape{Sphere{0.05}, P * at({0.4, 0.4, 0})}, 0.1 + 0.05 / std::sqrt(2.0), "sphere near an edge");
  // Where the deepest point is on the sphere's surface the box shape's EPA depth is the same.
  const Shape solid{Box{Eigen::Vector3d(1, 1, 1)}, P};
  EXPECT_NEAR(distance(solid, Shape{Sphere{0.1}, P * at({0.3, 0, 0})}).distance, -0.3, 1e-9);
  EXPECT_NEAR(distance(solid, Shape{Sphere{0.1}, P * at({0.55, 0, 0})}).distance, -0.05, 1e-9);
}

TEST(MeshDepth, CapsuleInLShapedMesh) {
  // L: (0,0) (0.6,0) (0.6,0.3) (0.3,0.3) (0.3,0.6) (0,0.6), z in [0, 0.25]; reflex edge at (0.3, 0.3).
  std::mt19937 rng(32);
  const Pose P = random_pose(rng, 1.0);
  const Shape L{Mesh{l_shape_mesh(0.3, 0.25)}, P};
  // Lying along an arm: the axis is the deepest, limited by the half thickness 0.125 (a flat ridge).
  expect_depth(L, capsule_between(P * Eigen::Vector3d(0.35, 0.15, 0.125), P * Eigen::Vector3d(0.5, 0.15, 0.125), 0.05),
               0.125, "capsule along an arm");
  // Through the end wall x = 0.6: the cap's tip at x = 0.5 is 0.1 deep.
  expect_depth(L, capsule_between(P * Eigen::Vector3d(0.55, 0.15, 0.125), P * Eigen::Vector3d(0.7, 0.15, 0.125), 0.05),
               0.1, "capsule through the end wall");
  // Upright in the notch, 0.03 from both inner walls: 0.02 of it is under each wall (the corner
  // region adds nothing deeper). The shortest separating translation would be shorter (0.0076,
  // diagonally past the reflex edge): this depth is the deepest point, not a translation.
  expect_depth(L, capsule_between(P * Eigen::Vector3d(0.33, 0.33, 0.05), P * Eigen::Vector3d(0.33, 0.33, 0.2), 0.05), 0.02,
               "capsule in the inner corner");
  // Wholly inside an arm, 0.07 from the nearest wall: its deepest points reach the mid-plane,
  // 0.125 deep (the old lower bound, the distance to the surface, was 0.07).
  const Shape inner = capsule_between(P * Eigen::Vector3d(0.1, 0.35, 0.125), P * Eigen::Vector3d(0.1, 0.5, 0.125), 0.03);
  expect_depth(L, inner, 0.125, "capsule inside an arm");
}

TEST(MeshDepth, SphereInTheChairSeat) {
  // The shipped chair's seat is a slab 0.41 <= z <= 0.45: a sphere pressed into it from above is
  // as deep as the slab's middle, 0.02, once its lowest point passes z = 0.43.
  const Shape chair{Mesh{load_mesh(std::string(POSTURE_DATA_DIR) + "/meshes/chair.obj")}, Pose::Identity()};
  expect_depth(chair, Shape{Sphere{0.05}, at({0.0, 0.0, 0.47})}, 0.02, "sphere through the seat");
  expect_depth(chair, Shape{Sphere{0.05}, at({0.0, 0.0, 0.49})}, 0.01, "sphere on the seat");
}

TEST(MeshDepth, RandomSpheresAgainstCgalAndSamples) {
  // Independent checks with CGAL's AABB tree and Side_of_triangle_mesh as the depth function:
  // the witness is in the sphere and as deep as reported, and no sampled point of the sphere is
  // deeper than the reported depth plus the tolerance. Also depth >= depth of the centre.
  std::mt19937 rng(33);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<std::shared_ptr<const TriangleMesh>> meshes = {torus_mesh(0.4, 0.12, 24, 12), l_shape_mesh(0.3, 0.25),
                                                                  load_mesh(std::string(POSTURE_DATA_DIR) + "/meshes/chair.obj")};
  for (const auto& mesh : meshes) {
    SCOPED_TRACE(mesh->source);
    const Shape m{Mesh{mesh}, random_pose(rng, 0.5)};
    const cgal::MeshReference ref(*mesh, m.pose);
    auto depth_at = [&](const Eigen::Vector3d& x) { return ref.inside(x) ? ref.point_distance(x) : -ref.point_distance(x); };
    const Aabb box = world_aabb(m);
    int tested = 0;
    for (int i = 0; tested < 60 && i < 5000; ++i) {
      const Eigen::Vector3d c = box.min + (box.max - box.min).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      const Shape s{Sphere{0.02 + 0.1 * u(rng)}, at(c)};
      const DistanceResult r = distance(m, s, with_depth());
      if (r.distance >= 0) continue;
      ++tested;
      EXPECT_LE((r.point_b - c).norm(), 0.0 + std::get<Sphere>(s.geometry).radius + 1e-9);
      EXPECT_NEAR(depth_at(r.point_b), -r.distance, 1e-9);
      EXPECT_GE(-r.distance, depth_at(c) - 1e-9);
      double sampled = 0;
      for (int k = 0; k < 400; ++k) {
        const Eigen::Vector3d d = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
        sampled = std::max(sampled, depth_at(c + std::cbrt(u(rng)) * std::get<Sphere>(s.geometry).radius * d));
      }
      EXPECT_LE(sampled, -r.distance + kTol) << "#" << i;
    }
    EXPECT_EQ(tested, 60);
  }
}

TEST(MeshDepth, OpenMeshHasNoInside) {
  // A box with its top left open: no inside, so crossing its bottom gives 0, and a sphere in it
  // is at its distance from the walls (positive), never a penetration.
  const Shape open{Mesh{box_mesh(Eigen::Vector3d(1, 1, 1), true)}, Pose::Identity()};
  const Shape closed{Mesh{box_mesh(Eigen::Vector3d(1, 1, 1))}, Pose::Identity()};
  const Shape across{Sphere{0.1}, at({0, 0, -0.5})};
  EXPECT_EQ(distance(open, across, with_depth()).distance, 0.0);
  EXPECT_NEAR(distance(closed, across, with_depth()).distance, -0.1, kTol);
  const Shape in{Sphere{0.1}, at({0.1, 0, -0.2})};
  EXPECT_NEAR(distance(open, in, with_depth()).distance, 0.2, 1e-9);
  EXPECT_NEAR(distance(closed, in, with_depth()).distance, -0.4, kTol);
  // Without mesh_depth (the default) crossing reports 0 and a shape inside its surface distance.
  EXPECT_EQ(distance(closed, across).distance, 0.0);
  EXPECT_NEAR(distance(closed, in).distance, -0.2, 1e-9);
  EXPECT_GT(point_distance(open, Eigen::Vector3d(0, 0, 0)), 0.0);
}

// Two closed meshes: the depth is the deeper of each one's deepest volume point in the other.
void expect_mesh_mesh_depth(const Shape& a, const Shape& b, double depth, const std::string& what) {
  SCOPED_TRACE(what);
  const DistanceResult r = distance(a, b, with_depth()), q = distance(b, a, with_depth());
  EXPECT_NEAR(r.distance, -depth, kTol);
  EXPECT_NEAR(q.distance, r.distance, 1e-12);
  // One witness is inside (or on) both meshes, the other on a surface, |pa - pb| = depth, and
  // moving b by the depth along the normal takes point_b to point_a.
  EXPECT_NEAR((r.point_a - r.point_b).norm(), -r.distance, 1e-9);
  EXPECT_NEAR((r.point_b + (-r.distance) * r.normal - r.point_a).norm(), 0.0, 1e-9);
  const bool a_surface = std::abs(point_distance(a, r.point_a)) < 1e-9, b_surface = std::abs(point_distance(b, r.point_b)) < 1e-9;
  EXPECT_TRUE(a_surface || b_surface);
  EXPECT_LE(point_distance(a, r.point_a), 1e-9);
  EXPECT_LE(point_distance(b, r.point_b), 1e-9);
  // Without mesh_depth the old report: 0 when the surfaces cross.
  DistanceRequest plain;
  EXPECT_GE(distance(a, b, plain).distance, -depth - 1e-9);
  std::printf("%-40s depth %.9f (exact %.9f), %d evaluations\n", what.c_str(), -r.distance, depth, r.iterations);
}

TEST(MeshDepth, TwoBoxMeshesOverlapByAKnownAmount) {
  std::mt19937 rng(57);
  const Pose P = random_pose(rng, 1.0);
  const Shape big{Mesh{box_mesh(Eigen::Vector3d(1, 1, 1))}, P};
  const auto small = box_mesh(Eigen::Vector3d(0.4, 0.4, 0.4));
  // Overlapping faces by 0.1 and by 0.15 along X: the depth is the overlap, both ways round.
  expect_mesh_mesh_depth(big, Shape{Mesh{small}, P * at({0.6, 0, 0})}, 0.1, "boxes overlapping by 0.1");
  expect_mesh_mesh_depth(big, Shape{Mesh{small}, P * at({0.55, 0.05, 0})}, 0.15, "boxes overlapping by 0.15");
  // A 0.2 cube wholly inside, 0.1 from a face: its far face is 0.3 deep.
  expect_mesh_mesh_depth(big, Shape{Mesh{box_mesh(Eigen::Vector3d(0.2, 0.2, 0.2))}, P * at({0.3, 0, 0})}, 0.3,
                         "cube inside a cube");
  // Apart: the surface distance, as before.
  EXPECT_NEAR(distance(big, Shape{Mesh{small}, P * at({0.8, 0, 0})}, with_depth()).distance, 0.1, 1e-9);
}

TEST(MeshDepth, LThroughABoxMesh) {
  std::mt19937 rng(58);
  const Pose P = random_pose(rng, 1.0);
  const Shape L{Mesh{l_shape_mesh(0.3, 0.25)}, P};
  // The end of the L's arm (x in [0.5, 0.6]) inside a 0.4 box: 0.1 deep both ways round.
  expect_mesh_mesh_depth(L, Shape{Mesh{box_mesh(Eigen::Vector3d(0.4, 0.4, 0.4))}, P * at({0.7, 0.15, 0.125})}, 0.1,
                         "L's arm end in a box");
  // A thin plate (5 cm) through the arm: the arm's points in it are as deep as the arm's half
  // height 0.125 (the plate's own half thickness, 0.025, is the other way round).
  expect_mesh_mesh_depth(L, Shape{Mesh{box_mesh(Eigen::Vector3d(0.05, 2, 2))}, P * at({0.45, 0, 0})}, 0.125,
                         "plate through the L's arm");
}
