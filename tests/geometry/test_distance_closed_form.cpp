// Closed-form distance cases for each pair type, penetration depths, symmetry.
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "posture/mesh_io.hpp"
#include "posture/support.hpp"

using namespace posture;

namespace {
Shape at(ShapeGeometry g, Eigen::Vector3d xyz, Eigen::Vector3d rpy = Eigen::Vector3d::Zero()) {
  return Shape{std::move(g), make_pose(xyz, rpy)};
}
void expect_consistent(const Shape& a, const Shape& b, const DistanceResult& r, double tol = 1e-7) {
  EXPECT_NEAR((r.point_a - r.point_b).norm(), std::abs(r.distance), tol);
  EXPECT_NEAR(std::abs(point_distance(a, r.point_a)), 0.0, tol) << "witness a not on a's surface";
  EXPECT_NEAR(std::abs(point_distance(b, r.point_b)), 0.0, tol) << "witness b not on b's surface";
  EXPECT_NEAR(r.normal.norm(), 1.0, 1e-9);
  if (r.distance > 1e-9) {
    EXPECT_LT((r.normal - (r.point_b - r.point_a) / r.distance).norm(), 1e-6);
  }
  const DistanceResult s = distance(b, a);
  EXPECT_NEAR(s.distance, r.distance, tol) << "not symmetric";
}
}  // namespace

TEST(DistanceClosedForm, SphereSphere) {
  Shape a = at(Sphere{0.3}, {0, 0, 0}), b = at(Sphere{0.2}, {1, 0, 0});
  auto r = distance(a, b);
  EXPECT_NEAR(r.distance, 0.5, 1e-12);
  EXPECT_TRUE(r.point_a.isApprox(Eigen::Vector3d(0.3, 0, 0)));
  expect_consistent(a, b, r);
  b.pose.translation() = Eigen::Vector3d(0.4, 0, 0);
  EXPECT_NEAR(distance(a, b).distance, -0.1, 1e-12);
}

TEST(DistanceClosedForm, CapsuleCapsuleParallelAndCrossing) {
  Shape a = at(Capsule{0.1, 1.0}, {0, 0, 0}), b = at(Capsule{0.05, 1.0}, {0.5, 0, 0.3});
  auto r = distance(a, b);
  EXPECT_NEAR(r.distance, 0.35, 1e-12);
  expect_consistent(a, b, r);
  // Crossing at right angles, 0.4 apart along Y.
  b = at(Capsule{0.05, 1.0}, {0, 0.4, 0}, {0, M_PI / 2, 0});
  r = distance(a, b);
  EXPECT_NEAR(r.distance, 0.25, 1e-12);
  EXPECT_NEAR(std::abs(r.normal.y()), 1.0, 1e-12);
  // Crossing cores: depth = sum of radii.
  b = at(Capsule{0.05, 1.0}, {0, 0, 0}, {0, M_PI / 2, 0});
  EXPECT_NEAR(distance(a, b).distance, -0.15, 1e-12);
}

TEST(DistanceClosedForm, CylinderCylinderParallelAndCrossing) {
  Shape a = at(Cylinder{0.2, 1.0}, {0, 0, 0}), b = at(Cylinder{0.1, 0.5}, {0.6, 0, 0.1});
  auto r = distance(a, b);
  EXPECT_NEAR(r.distance, 0.3, 1e-9);
  expect_consistent(a, b, r);
  // Crossing: b along X, above a's top cap by 0.25 (its radius 0.1): gap 0.15.
  b = at(Cylinder{0.1, 2.0}, {0, 0, 0.5 + 0.25}, {0, M_PI / 2, 0});
  r = distance(a, b);
  EXPECT_NEAR(r.distance, 0.15, 1e-9);
  expect_consistent(a, b, r);
  // Crossing side by side (b along X at y = 0.5): gap 0.5 - 0.2 - 0.1.
  b = at(Cylinder{0.1, 2.0}, {0, 0.5, 0}, {0, M_PI / 2, 0});
  r = distance(a, b);
  EXPECT_NEAR(r.distance, 0.2, 1e-9);
  // Rim to rim: two coaxial-normal cylinders end to end with an offset: corner distance.
  b = at(Cylinder{0.2, 1.0}, {0.6, 0, 1.3});
  r = distance(a, b);
  EXPECT_NEAR(r.distance, std::hypot(0.2, 0.3), 1e-9);
  expect_consistent(a, b, r);
}

TEST(DistanceClosedForm, SphereBoxCornerEdgeFace) {
  Shape box = at(Box{Eigen::Vector3d(1, 2, 3)}, {0, 0, 0});
  Shape s = at(Sphere{0.1}, {0.5 + 0.3, 1.0 + 0.4, 1.5 + 1.2});  // beyond the corner
  auto r = distance(s, box);
  EXPECT_NEAR(r.distance, std::sqrt(0.09 + 0.16 + 1.44) - 0.1, 1e-12);
  EXPECT_TRUE(r.point_b.isApprox(Eigen::Vector3d(0.5, 1.0, 1.5), 1e-12));
  expect_consistent(s, box, r);
  s.pose.translation() = Eigen::Vector3d(0.5 + 0.3, 1.0 + 0.4, 0.2);  // beyond an edge
  EXPECT_NEAR(distance(s, box).distance, 0.5 - 0.1, 1e-12);
  s.pose.translation() = Eigen::Vector3d(0.55, 0.2, 0.2);  // overlapping a face by 0.05
  EXPECT_NEAR(distance(s, box).distance, -0.05, 1e-12);
  s.pose.translation() = Eigen::Vector3d(0.4, 0.2, 0.2);  // centre inside, 0.1 below the face
  EXPECT_NEAR(distance(s, box).distance, -0.2, 1e-12);
}

TEST(DistanceClosedForm, BoxBoxEdgeEdgeAndFaces) {
  // a rotated 45° about Y: its top is an edge along Y at z = sqrt(2)/2; b rotated 45° about X: its
  // bottom is an edge along X at z_c - sqrt(2)/2. The edges cross: distance z_c - sqrt(2).
  Shape a = at(Box{Eigen::Vector3d(1, 1, 1)}, {0, 0, 0}, {0, M_PI / 4, 0});
  Shape b = at(Box{Eigen::Vector3d(1, 1, 1)}, {0.1, -0.05, 2.0}, {M_PI / 4, 0, 0});
  auto r = distance(a, b);
  EXPECT_NEAR(r.distance, 2.0 - std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(std::abs(r.normal.z()), 1.0, 1e-9);
  expect_consistent(a, b, r);
  // Edge against face: b rotated 45° about Z presents a face to a's vertical edge.
  a = at(Box{Eigen::Vector3d(1, 1, 1)}, {0, 0, 0});
  b = at(Box{Eigen::Vector3d(1, 1, 1)}, {1.5, 1.5, 0}, {0, 0, M_PI / 4});
  r = distance(a, b);
  EXPECT_NEAR(r.distance, 1.5 * std::sqrt(2.0) - std::sqrt(0.5) - 0.5, 1e-9);
  expect_consistent(a, b, r);
  // Face-face overlap of 0.1 along X.
  b = at(Box{Eigen::Vector3d(1, 1, 1)}, {0.9, 0.3, -0.2});
  r = distance(a, b);
  EXPECT_NEAR(r.distance, -0.1, 1e-9);
  EXPECT_NEAR(r.normal.x(), 1.0, 1e-9);
  EXPECT_NEAR((r.point_a - r.point_b).norm(), 0.1, 1e-9);
}

TEST(DistanceClosedForm, EllipticalCylinderAgainstPlaneLikeBoxes) {
  // Semi-axes 0.3 (X), 0.1 (Y), length 1 along Z; big thin boxes as planes.
  Shape e = at(EllipticalCylinder{0.3, 0.1, 1.0}, {0, 0, 0});
  Shape plane = at(Box{Eigen::Vector3d(10, 10, 0.01)}, {0, 0, 0});
  // Plane y = 0.5 tilted by angle t about Z: support of the ellipse in direction n = (−sin t, cos t)
  // is sqrt(a² sin² t + b² cos² t).
  for (double t : {0.0, 0.3, 0.7, 1.2}) {
    const Eigen::Vector3d n(-std::sin(t), std::cos(t), 0);
    Shape p{Box{Eigen::Vector3d(10, 0.01, 10)}, Pose::Identity()};
    p.pose.linear() = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.pose.translation() = (0.5 + 0.005) * n;
    const double h = std::sqrt(0.09 * std::sin(t) * std::sin(t) + 0.01 * std::cos(t) * std::cos(t));
    auto r = distance(e, p);
    EXPECT_NEAR(r.distance, 0.5 - h, 1e-8) << "t=" << t;
    expect_consistent(e, p, r, 1e-7);
    p.pose.translation() = (h - 0.02 + 0.005) * n;  // 2 cm into the side
    EXPECT_NEAR(distance(e, p).distance, -0.02, 1e-7) << "t=" << t;
  }
  // Plane above the top cap, tilted about X: support of the cap rim.
  plane.pose = make_pose({0, 0, 0.9}, {0.0, 0.0, 0.0});
  EXPECT_NEAR(distance(e, plane).distance, 0.9 - 0.005 - 0.5, 1e-9);
}

TEST(DistanceClosedForm, PointDistances) {
  Shape e = at(EllipticalCylinder{0.3, 0.1, 1.0}, {0, 0, 0});
  EXPECT_NEAR(point_distance(e, {0.5, 0, 0}), 0.2, 1e-12);
  EXPECT_NEAR(point_distance(e, {0, 0.5, 0}), 0.4, 1e-12);
  EXPECT_NEAR(point_distance(e, {0, 0, 0}), -0.1, 1e-12);
  EXPECT_NEAR(point_distance(e, {0, 0, 0.8}), 0.3, 1e-12);
  EXPECT_NEAR(point_distance(e, {0.6, 0, 0.9}), 0.5, 1e-12);
  // Against a dense sampling of the ellipse boundary.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.0);
    double best = 1e9;
    for (int k = 0; k < 200000; ++k) {
      const double t = 2 * M_PI * k / 200000;
      best = std::min(best, std::hypot(p.x() - 0.3 * std::cos(t), p.y() - 0.1 * std::sin(t)));
    }
    const double d = point_distance(e, p);
    EXPECT_NEAR(std::abs(d), best, 2e-6) << p.transpose();
    EXPECT_LE(std::abs(d), best + 1e-12);  // the exact solve is never worse than sampling
  }
  Shape c = at(Cylinder{0.2, 1.0}, {0, 0, 0});
  EXPECT_NEAR(point_distance(c, {0.5, 0, 0.7}), std::hypot(0.3, 0.2), 1e-12);
}

TEST(DistanceClosedForm, FloorDistanceIsLowestPoint) {
  Shape c = at(Cylinder{0.1, 1.0}, {0, 0, 1.0}, {M_PI / 4, 0, 0});
  const auto r = floor_distance(c, 0.0);
  EXPECT_NEAR(r.distance, 1.0 - 0.5 * std::cos(M_PI / 4) - 0.1 * std::sin(M_PI / 4), 1e-12);
}

TEST(DistanceClosedForm, ConvexPolyhedronTetrahedra) {
  auto hull = convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  Shape t = at(ConvexPolyhedron{hull}, {0, 0, 0});
  Shape s = at(Sphere{0.1}, {1, 1, 1});
  // Distance from (1,1,1) to the face x+y+z=1 is 2/sqrt(3).
  auto r = distance(t, s);
  EXPECT_NEAR(r.distance, 2 / std::sqrt(3.0) - 0.1, 1e-9);
  expect_consistent(t, s, r);
  Shape u = at(ConvexPolyhedron{hull}, {-1.5, 0.2, 0.2});
  r = distance(t, u);
  EXPECT_NEAR(r.distance, 0.5, 1e-9);
}

TEST(DistanceClosedForm, MeshCube) {
  // A closed cube mesh vs a sphere; inside detection.
  auto cube = std::make_shared<TriangleMesh>();
  for (int i = 0; i < 8; ++i) cube->vertices.emplace_back(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
  cube->triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                     {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  Shape m = at(Mesh{cube}, {0, 0, 0});
  Shape s = at(Sphere{0.1}, {1.0, 0.2, 0.1});
  auto r = distance(m, s);
  EXPECT_NEAR(r.distance, 0.4, 1e-9);
  expect_consistent(m, s, r);
  EXPECT_NEAR(point_distance(m, {0.2, 0.1, 0.0}), -0.3, 1e-12);  // inside the closed mesh
  // With mesh_depth, penetration is the depth of the sphere's deepest point under the surface
  // (see test_mesh_depth); without (the default), minus the surface distance / 0 when crossing.
  DistanceRequest depth;
  depth.mesh_depth = true;
  s.pose.translation() = Eigen::Vector3d(0.1, 0, 0);  // wholly inside: its deepest point is the centre
  EXPECT_NEAR(distance(m, s, depth).distance, -0.5, depth.mesh_depth_tolerance);
  EXPECT_NEAR(distance(m, s).distance, -0.3, 1e-9);
  s.pose.translation() = Eigen::Vector3d(0.5, 0, 0);  // surfaces cross: the point at x = 0.4 is deepest
  EXPECT_NEAR(distance(m, s, depth).distance, -0.1, depth.mesh_depth_tolerance);
  EXPECT_NEAR(distance(m, s).distance, 0.0, 1e-12);
}
