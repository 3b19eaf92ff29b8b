// The mesh_depth option reaches the users: CollisionSet (set_mesh_depth) and the proximity
// models (ProximityOptions::mesh_depth). A capsule "forearm" crosses the top of a closed 1 m cube
// mesh, its lowest line 3 cm below the top face: depth 0.03 with the option, 0 (crossing) without.
#include <gtest/gtest.h>

#include "posture/collision_set.hpp"
#include "posture/proximity.hpp"
#include "test_meshes.hpp"

using namespace posture;
using namespace posture::test;

namespace {

Scene cube_scene() {
  Scene s;
  s.floor_height.reset();
  s.obstacles.push_back({"cube", Shape{Mesh{box_mesh(Eigen::Vector3d(1, 1, 1))}, make_pose({0, 0, 0}, {0, 0, 0.3})}});
  return s;
}

// Horizontal capsule of radius 0.04 whose axis is 0.01 above the top face (z = 0.5).
std::vector<Shape> forearm() {
  return {Shape{Capsule{0.04, 0.3}, make_pose({0.1, 0.05, 0.51}, {0, M_PI / 2, 0.2})}};
}

}  // namespace

TEST(MeshDepthOption, CollisionSetReportsTheDepthWhenAsked) {
  const Scene scene = cube_scene();
  CollisionSet set(forearm(), {0}, {});
  EXPECT_FALSE(set.distance_request().mesh_depth);  // the library default stays off
  EXPECT_NEAR(set.min_clearance(&scene, 0.5), 0.0, 1e-12);
  EXPECT_TRUE(set.in_collision(&scene));
  set.set_mesh_depth(true);
  EXPECT_NEAR(set.min_clearance(&scene, 0.5), -0.03, 1e-4);
  const auto& within = set.scene_within(scene, 0.0);
  ASSERT_EQ(within.size(), 1u);
  EXPECT_NEAR(within[0].result.distance, -0.03, 1e-4);
  EXPECT_NEAR(within[0].result.point_a.z(), 0.47, 1e-4);  // the capsule's lowest line
  EXPECT_TRUE(set.in_collision(&scene));
}

TEST(MeshDepthOption, AnalyticProximityFeelsTheDepthSquared) {
  const Scene scene = cube_scene();
  for (bool on : {false, true}) {
    ProximityOptions o;
    o.mesh_depth = on;
    AnalyticProximity model(forearm(), {0}, {}, o);
    const ProximityReport& r = model.evaluate(forearm(), &scene);
    ASSERT_EQ(r.terms.size(), 1u);
    if (!on) {
      EXPECT_NEAR(r.terms[0].distance, 0.0, 1e-12);
      EXPECT_EQ(r.potential, 0.0);
      continue;
    }
    EXPECT_NEAR(r.terms[0].distance, -0.03, 1e-4);
    EXPECT_NEAR(r.potential, 0.03 * 0.03, 1e-5);  // P = depth² at the deepest point
    ASSERT_EQ(r.forces.size(), 1u);
    EXPECT_NEAR(r.forces[0].point.z(), 0.47, 1e-4);
    EXPECT_NEAR(r.forces[0].force.z(), 2 * 0.03, 1e-3);  // pushed up, out of the cube
  }
}
