// Bounded penetration queries (DistanceRequest::depth_allowance) and allowed obstacle pairs in the
// proximity models (ObstacleAllowance): a pair certified no deeper than its allowance is not
// measured and contributes nothing; a deeper one is measured in full. Cases: a capsule 1 cm and
// 3 cm into a closed cube mesh and into a Box shape (allowance 2.5 cm), the proximity report with
// and without the allowance, and random shapes in meshes and convex obstacles, the bounded answer
// against the full depth.
#include <gtest/gtest.h>

#include <random>

#include "posture/collision_set.hpp"
#include "posture/distance.hpp"
#include "posture/proximity.hpp"
#include "random_shapes.hpp"
#include "test_meshes.hpp"

using namespace posture;
using namespace posture::test;

namespace {

const double kMeshTol = DistanceRequest{}.mesh_depth_tolerance;
constexpr double kAllowance = 0.025;

DistanceRequest request(double allowance) {
  DistanceRequest r;
  r.mesh_depth = true;
  r.depth_allowance = allowance;
  return r;
}

// A 1 m cube, as a closed mesh or as a Box shape, centred at the origin and turned about Z.
Shape cube(bool mesh) {
  const Pose p = make_pose({0, 0, 0}, {0, 0, 0.3});
  if (mesh) return Shape{Mesh{box_mesh(Eigen::Vector3d(1, 1, 1))}, p};
  return Shape{Box{Eigen::Vector3d(1, 1, 1)}, p};
}

// A horizontal forearm-like capsule (radius 4 cm) whose lowest line is `depth` below the top face.
Shape forearm(double depth) { return Shape{Capsule{0.04, 0.3}, make_pose({0.1, 0.05, 0.54 - depth}, {0, M_PI / 2, 0.2})}; }

Scene scene_of(const Shape& obstacle) {
  Scene s;
  s.floor_height.reset();
  s.obstacles.push_back({"cube", obstacle});
  return s;
}

}  // namespace

TEST(DepthAllowance, CapsuleOneCentimetreIntoACubeIsWithinTwoAndAHalf) {
  for (bool mesh : {true, false}) {
    SCOPED_TRACE(mesh ? "mesh" : "box");
    const Shape c = cube(mesh), f = forearm(0.01);
    const DistanceResult full = distance(f, c, request(0.0));
    const DistanceResult bounded = distance(f, c, request(kAllowance));
    EXPECT_NEAR(full.distance, -0.01, mesh ? kMeshTol : 1e-9);
    EXPECT_FALSE(full.within_allowance);  // no allowance asked: never set
    EXPECT_TRUE(bounded.within_allowance);
    EXPECT_GE(bounded.distance, -kAllowance);
    EXPECT_GE(bounded.distance, full.distance - (mesh ? kMeshTol : 1e-9));  // never deeper than the exact depth
    if (mesh) {  // the point of it: the bound is certified with a fraction of the depth's evaluations
      std::printf("1 cm into the cube mesh: full depth %d evaluations, bounded %d\n", full.iterations, bounded.iterations);
      EXPECT_LT(bounded.iterations * 4, full.iterations);
    }
    // Both argument orders agree.
    EXPECT_TRUE(distance(c, f, request(kAllowance)).within_allowance);
  }
}

TEST(DepthAllowance, CapsuleThreeCentimetresIntoACubeIsMeasuredInFull) {
  for (bool mesh : {true, false}) {
    SCOPED_TRACE(mesh ? "mesh" : "box");
    const Shape c = cube(mesh), f = forearm(0.03);
    const DistanceResult bounded = distance(f, c, request(kAllowance));
    const DistanceResult full = distance(f, c, request(0.0));
    EXPECT_FALSE(bounded.within_allowance);
    EXPECT_NEAR(bounded.distance, -0.03, mesh ? kMeshTol : 1e-9);
    EXPECT_NEAR(bounded.distance, full.distance, mesh ? kMeshTol : 1e-9);
    EXPECT_NEAR(bounded.point_a.z(), 0.47, mesh ? kMeshTol : 1e-6);  // the capsule's lowest line
    EXPECT_NEAR(bounded.normal.z(), -1.0, 1e-6);                      // the cube moves down to free it
  }
}

TEST(DepthAllowance, SeparatedPairsAreWithinAndExact) {
  const Shape c = cube(true), f = forearm(-0.02);  // 2 cm above the top face
  const DistanceResult r = distance(f, c, request(kAllowance));
  EXPECT_TRUE(r.within_allowance);
  EXPECT_NEAR(r.distance, 0.02, 1e-9);
}

TEST(DepthAllowance, ProximityModelDropsAPairWithinItsAllowanceAndKeepsADeeperOne) {
  for (bool mesh : {true, false})
    for (const char* method : {"analytic", "sensor"}) {
      SCOPED_TRACE(std::string(mesh ? "mesh " : "box ") + method);
      const Scene scene = scene_of(cube(mesh));
      ProximityOptions o;
      o.mesh_depth = true;
      o.horizon = 0.1;
      for (double depth : {0.01, 0.03}) {
        const std::vector<Shape> body{forearm(depth)};
        auto model = make_proximity_model(method, 0.01, body, {7}, {}, o);
        const ProximityReport plain = model->evaluate(body, &scene);  // a copy: the model reuses its report
        ASSERT_EQ(plain.terms.size(), 1u);
        EXPECT_GT(plain.potential, 0.0);
        model->set_allowances({{7, 0, kAllowance}});  // group 7 (the shape's), obstacle 0
        const ProximityReport& r = model->evaluate(body, &scene);
        if (depth < kAllowance) {
          EXPECT_TRUE(r.terms.empty());
          EXPECT_EQ(r.potential, 0.0);
          EXPECT_TRUE(r.forces.empty());
          EXPECT_EQ(r.min_distance, o.horizon);
          EXPECT_EQ(r.shape_min_distance[0], o.horizon);
          EXPECT_EQ(r.shape_potential[0], 0.0);
        } else {  // deeper than allowed: the same term as without the allowance
          ASSERT_EQ(r.terms.size(), 1u);
          EXPECT_NEAR(r.terms[0].distance, plain.terms[0].distance, 1e-12);
          EXPECT_NEAR(r.potential, plain.potential, 1e-12);
          EXPECT_EQ(r.forces.size(), plain.forces.size());
          EXPECT_NEAR(r.min_distance, plain.min_distance, 1e-12);
          EXPECT_NEAR(r.shape_min_distance[0], plain.terms[0].distance, 1e-12);
          if (std::string(method) == "analytic") {
            EXPECT_NEAR(r.terms[0].distance, -0.03, kMeshTol);
          }
        }
        // An allowance for another group or another obstacle changes nothing.
        model->set_allowances({{8, 0, kAllowance}, {7, 1, kAllowance}});
        const ProximityReport& other = model->evaluate(body, &scene);
        ASSERT_EQ(other.terms.size(), 1u);
        EXPECT_NEAR(other.potential, plain.potential, 1e-12);
      }
    }
}

TEST(DepthAllowance, BothModelsAskTheAllowanceQueryWithTheirMeshDepthOption) {
  // A forearm 3 cm into a cube mesh, allowed 2.5 cm. With mesh depth on, both models find it
  // deeper and keep the term; off, the surfaces only cross (distance 0, within), and both drop the
  // pair: the sensor model too, though its sensors would have measured ~3 cm. A Box obstacle is
  // measured by EPA either way: kept.
  for (bool mesh_depth : {true, false})
    for (bool mesh : {true, false})
      for (const char* method : {"analytic", "sensor"}) {
        SCOPED_TRACE(std::string(mesh_depth ? "mesh depth, " : "no mesh depth, ") + (mesh ? "mesh " : "box ") + method);
        const Scene scene = scene_of(cube(mesh));
        ProximityOptions o;
        o.mesh_depth = mesh_depth;
        o.horizon = 0.1;
        const std::vector<Shape> body{forearm(0.03)};
        auto model = make_proximity_model(method, 0.01, body, {7}, {}, o);
        model->set_allowances({{7, 0, kAllowance}});
        const ProximityReport& r = model->evaluate(body, &scene);
        if (mesh && !mesh_depth) {
          EXPECT_TRUE(r.terms.empty());
          EXPECT_EQ(r.potential, 0.0);
        } else {
          ASSERT_EQ(r.terms.size(), 1u);
          EXPECT_GT(r.potential, 0.0);
          EXPECT_LT(r.terms[0].distance, -kAllowance);
        }
      }
}

TEST(DepthAllowance, CollisionSetLeavesOutAPairWithinItsAllowance) {
  for (bool mesh : {true, false}) {
    SCOPED_TRACE(mesh ? "mesh" : "box");
    const Scene scene = scene_of(cube(mesh));
    for (double depth : {0.01, 0.03}) {
      CollisionSet set({forearm(depth)}, {7}, {});
      set.set_mesh_depth(true);
      EXPECT_NEAR(set.min_clearance(&scene, 0.5), -depth, kMeshTol);
      EXPECT_TRUE(set.in_collision(&scene));
      set.set_allowances({{7, 0, kAllowance}});
      if (depth < kAllowance) {
        EXPECT_EQ(set.min_clearance(&scene, 0.5), 0.5);  // nothing else within the horizon
        EXPECT_FALSE(set.in_collision(&scene));
        EXPECT_TRUE(set.scene_within(scene, 0.1).empty());
      } else {
        EXPECT_NEAR(set.min_clearance(&scene, 0.5), -depth, kMeshTol);
        EXPECT_TRUE(set.in_collision(&scene));
        ASSERT_EQ(set.scene_within(scene, 0.0).size(), 1u);
        EXPECT_NEAR(set.scene_within(scene, 0.0)[0].result.distance, -depth, kMeshTol);
      }
    }
  }
}

// Random shapes of every convex type overlapping closed meshes (a box, an L-shaped prism, a torus)
// and random convex obstacles, with allowances spread round each pair's exact depth: the bounded
// query says "within" exactly when the full depth is no deeper than the allowance (up to the
// solvers' tolerances), never reports deeper than the exact depth when within, and when not within
// gives the full answer.
TEST(DepthAllowance, BoundedQueryAgreesWithTheFullDepthOnRandomPairs) {
  std::mt19937 rng(2026);
  const std::vector<Shape> meshes{
      Shape{Mesh{box_mesh(Eigen::Vector3d(0.8, 0.6, 0.5))}, random_pose(rng, 0.1)},
      Shape{Mesh{l_shape_mesh(0.3, 0.4)}, random_pose(rng, 0.1)},
      Shape{Mesh{torus_mesh(0.4, 0.15, 32, 16)}, random_pose(rng, 0.1)}};
  std::uniform_real_distribution<double> share(0.0, 1.6);
  int within = 0, deeper = 0, full_evaluations = 0, bounded_evaluations = 0;
  for (int i = 0; i < 360; ++i) {
    const Kind k = Kind(i % 6);
    const bool mesh = i % 3 != 2;
    const Shape obstacle = mesh ? meshes[std::size_t(i % 3)] : random_shape(rng, Kind((i / 3) % 6), 0.2);
    const Shape s = random_shape(rng, k, 0.4);
    const DistanceResult full = distance(s, obstacle, request(0.0));
    if (full.distance >= 0) continue;  // only overlapping pairs are interesting
    const double depth = -full.distance, tol = mesh ? 2 * kMeshTol : 1e-7;
    const double allowance = std::max(1e-4, share(rng) * depth);
    if (std::abs(depth - allowance) <= tol) continue;  // undecidable within the tolerances
    SCOPED_TRACE(std::string(kind_name(k)) + " #" + std::to_string(i) + " depth " + std::to_string(depth) +
                 " allowance " + std::to_string(allowance));
    const DistanceResult b = distance(s, obstacle, request(allowance));
    EXPECT_EQ(b.within_allowance, depth < allowance);
    if (b.within_allowance) {
      ++within;
      EXPECT_GE(b.distance, -allowance);
      EXPECT_GE(b.distance, full.distance - tol);
      if (mesh) {
        full_evaluations += full.iterations;
        bounded_evaluations += b.iterations;
      }
    } else {
      ++deeper;
      EXPECT_NEAR(b.distance, full.distance, tol);
      if (mesh) {  // the deepest point need not be unique (a ridge): the witness is one, as deep as reported
        EXPECT_LE(point_distance(s, b.point_a), 1e-9);
        EXPECT_NEAR(-point_distance(obstacle, b.point_a), -b.distance, 1e-9);
        EXPECT_NEAR((b.point_a - b.point_b).norm(), -b.distance, 1e-9);
      } else {
        EXPECT_LE((b.point_a - full.point_a).norm() + (b.point_b - full.point_b).norm(), 1e-5);
      }
    }
  }
  std::printf("random pairs: %d within their allowance, %d deeper; mesh evaluations full %d, bounded %d\n", within,
              deeper, full_evaluations, bounded_evaluations);
  EXPECT_GT(within, 60);
  EXPECT_GT(deeper, 60);
  EXPECT_LT(bounded_evaluations, full_evaluations);
}

// Both proximity models give an allowed pair the same verdict: the exact bounded query's, not the
// sensors' own depth (coarse 4 cm sensors, so that the deepest sensor is often shallower than the
// shape's deepest point and measuring the sensors would keep fewer pairs). Random shapes of every
// type in closed meshes and convex obstacles, allowances spread round each pair's exact depth: a
// term is reported exactly when the full depth exceeds the allowance, by both models.
TEST(DepthAllowance, SensorAndAnalyticModelsGiveTheSameVerdictsOnAllowedPairs) {
  std::mt19937 rng(77);
  const std::vector<Shape> meshes{Shape{Mesh{box_mesh(Eigen::Vector3d(0.8, 0.6, 0.5))}, random_pose(rng, 0.1)},
                                  Shape{Mesh{l_shape_mesh(0.3, 0.4)}, random_pose(rng, 0.1)}};
  std::uniform_real_distribution<double> share(0.0, 1.6);
  ProximityOptions o;
  o.mesh_depth = true;
  o.horizon = 1.0;
  o.include_floor = false;
  int kept = 0, dropped = 0, sensors_alone_differ = 0;
  for (int i = 0; i < 160; ++i) {
    const Kind k = Kind(i % 6);
    const bool mesh = i % 3 != 2;
    Scene scene;
    scene.floor_height.reset();
    scene.obstacles.push_back(
        {"obstacle", mesh ? meshes[std::size_t(i % 2)] : random_shape(rng, Kind((i / 3) % 6), 0.2)});
    const std::vector<Shape> body{random_shape(rng, k, 0.4)};
    const DistanceResult full = distance(body[0], scene.obstacles[0].shape, request(0.0));
    if (full.distance >= 0) continue;
    const double depth = -full.distance, tol = mesh ? 2 * kMeshTol : 1e-7;
    const double allowance = std::max(1e-4, share(rng) * depth);
    if (std::abs(depth - allowance) <= tol) continue;
    SCOPED_TRACE(std::string(kind_name(k)) + " #" + std::to_string(i) + " depth " + std::to_string(depth) +
                 " allowance " + std::to_string(allowance));
    auto analytic = make_proximity_model("analytic", 0, body, {3}, {}, o);
    auto sensor = make_proximity_model("sensor", 0.04, body, {3}, {}, o);
    const ProximityReport plain = sensor->evaluate(body, &scene);  // the sensors' own measure
    ASSERT_EQ(plain.terms.size(), 1u);
    const bool deeper = depth > allowance;
    if ((plain.terms[0].distance < -allowance) != deeper) ++sensors_alone_differ;
    analytic->set_allowances({{3, 0, allowance}});
    sensor->set_allowances({{3, 0, allowance}});
    const bool analytic_term = !analytic->evaluate(body, &scene).terms.empty();
    const ProximityReport& s = sensor->evaluate(body, &scene);
    EXPECT_EQ(analytic_term, deeper);
    EXPECT_EQ(!s.terms.empty(), deeper);
    if (deeper) {  // measured by the sensors, as without the allowance
      ++kept;
      ASSERT_EQ(s.terms.size(), 1u);
      EXPECT_EQ(s.terms[0].distance, plain.terms[0].distance);
      EXPECT_EQ(s.potential, plain.potential);
    } else {
      ++dropped;
    }
  }
  std::printf("allowed random pairs: %d kept, %d dropped by both models; the sensors' own depth would decide %d "
              "differently\n", kept, dropped, sensors_alone_differ);
  EXPECT_GT(kept, 20);
  EXPECT_GT(dropped, 20);
  EXPECT_GT(sensors_alone_differ, 0);  // the case the bounded query changes
}
