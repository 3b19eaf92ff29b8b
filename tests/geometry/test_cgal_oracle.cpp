// CGAL as the oracle (fixed seeds, >= 1000 cases each):
// - box and convex-polyhedron pairs against CGAL::Polytope_distance_d in exact arithmetic
//   (distance and witnesses), and overlapping pairs against the depth read off CGAL's hull of the
//   Minkowski difference;
// - point, segment and triangle queries against non-convex meshes (the shipped chair, a generated
//   torus and L-shaped prism, each randomly placed) against CGAL's AABB tree.
//
// Tolerances: CGAL's polytope distance is exact for the double inputs; ours is GJK stopped by a
// certified duality gap of 1e-9 m, so the two must agree within 1e-9 plus double rounding of the
// GJK arithmetic (a few 1e-15 on metre-sized inputs): we allow 2e-9. Mesh queries: CGAL's AABB
// tree (Epick) and our BVH both compute in double; the GJK per triangle has the same 1e-9 gap.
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

constexpr int kCases = 1000;
constexpr double kGjkTol = 2e-9;

// Support value of conv(points) in direction n.
double support_value(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& n) {
  double s = -1e300;
  for (const auto& p : pts) s = std::max(s, p.dot(n));
  return s;
}

}  // namespace

TEST(CgalOracle, PolytopePairsAgainstPolytopeDistance) {
  const std::pair<Kind, Kind> kinds[] = {{Kind::Box, Kind::Box}, {Kind::Box, Kind::Convex}, {Kind::Convex, Kind::Convex}};
  for (const auto& [ka, kb] : kinds) {
    SCOPED_TRACE(std::string(kind_name(ka)) + " vs " + kind_name(kb));
    std::mt19937 rng(7100 + 10 * int(ka) + int(kb));
    int separated = 0, overlapping = 0;
    double max_err = 0, max_depth_err = 0;
    for (int i = 0; (separated < kCases || overlapping < kCases / 4) && i < 20 * kCases; ++i) {
      const Shape a = random_shape(rng, ka, 0.5), b = random_shape(rng, kb, 0.5);
      const auto va = cgal::polytope_vertices(a), vb = cgal::polytope_vertices(b);
      const cgal::ReferenceResult ref = cgal::polytope_distance(va, vb);
      const DistanceResult r = distance(a, b);
      if (ref.distance > 1e-7) {
        if (separated >= kCases) continue;
        ++separated;
        ASSERT_NEAR(r.distance, ref.distance, kGjkTol) << "#" << i;
        max_err = std::max(max_err, std::abs(r.distance - ref.distance));
        // Our witnesses: in the polytopes (exact CGAL distance of a point to a hull is 0) and at
        // the reported distance from the other polytope.
        EXPECT_LT(cgal::polytope_distance({r.point_a}, va).distance, kGjkTol);
        EXPECT_LT(cgal::polytope_distance({r.point_b}, vb).distance, kGjkTol);
        EXPECT_NEAR(cgal::polytope_distance({r.point_a}, vb).distance, ref.distance, kGjkTol);
        EXPECT_NEAR((r.point_a - r.point_b).norm(), ref.distance, kGjkTol);
        // CGAL's realizing points are a closest pair too.
        EXPECT_NEAR((ref.point_a - ref.point_b).norm(), ref.distance, 1e-12);
      } else if (ref.distance == 0.0) {
        if (overlapping >= kCases / 4) continue;
        ++overlapping;
        Eigen::Vector3d n;
        const double depth = cgal::polytope_penetration_depth(va, vb, &n);
        ASSERT_LT(r.distance, 1e-9) << "#" << i;
        ASSERT_NEAR(-r.distance, depth, 1e-8) << "#" << i;
        max_depth_err = std::max(max_depth_err, std::abs(r.distance + depth));
        // Along our normal, b must move exactly the depth: the Minkowski support h_A(n) + h_B(-n).
        EXPECT_NEAR(support_value(va, r.normal) + support_value(vb, -r.normal), depth, 1e-8);
      }
    }
    EXPECT_EQ(separated, kCases);
    EXPECT_EQ(overlapping, kCases / 4);
    RecordProperty(std::string(kind_name(ka)) + "_" + kind_name(kb) + "_max_error", std::to_string(max_err));
    std::printf("%s-%s: max |d - d_cgal| %.2e (separated), %.2e (depth)\n", kind_name(ka), kind_name(kb), max_err,
                max_depth_err);
  }
}

namespace {

struct TestMesh {
  std::string name;
  std::shared_ptr<const TriangleMesh> mesh;
};

std::vector<TestMesh> non_convex_meshes() {
  return {{"chair", load_mesh(std::string(POSTURE_DATA_DIR) + "/meshes/chair.obj")},
          {"torus", torus_mesh(0.4, 0.12, 24, 12)},
          {"L", l_shape_mesh(0.3, 0.25)}};
}

// A random query point around the mesh's box (grown by `margin`).
Eigen::Vector3d around(std::mt19937& rng, const Aabb& box, double margin) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d lo = box.min.array() - margin, hi = box.max.array() + margin;
  return lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
}

}  // namespace

TEST(CgalOracle, PointsAgainstAabbTree) {
  for (const auto& tm : non_convex_meshes()) {
    SCOPED_TRACE(tm.name);
    std::mt19937 rng(8200 + int(tm.name.size()));
    const Shape m{Mesh{tm.mesh}, random_pose(rng, 1.0)};
    const cgal::MeshReference ref(*tm.mesh, m.pose);
    ASSERT_TRUE(ref.closed());
    const Aabb box = world_aabb(m);
    int inside = 0;
    for (int i = 0; i < kCases; ++i) {
      const Eigen::Vector3d p = around(rng, box, 0.2);
      Eigen::Vector3d q, cq;
      const double d = point_distance(m, p, &q);
      const double dr = ref.point_distance(p, &cq);
      ASSERT_NEAR(std::abs(d), dr, 1e-12) << "#" << i;
      // Our closest point is on the surface and at that distance (it may differ from CGAL's on a tie).
      EXPECT_LT(ref.point_distance(q), 1e-12);
      EXPECT_NEAR((q - p).norm(), dr, 1e-12);
      ASSERT_EQ(d < 0, ref.inside(p)) << "#" << i << " distance " << d;
      inside += d < 0;
    }
    EXPECT_GT(inside, 5);  // the chair is mostly air: 1% of its box is inside
  }
}

TEST(CgalOracle, SegmentsAndTrianglesAgainstAabbTree) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (const auto& tm : non_convex_meshes()) {
    SCOPED_TRACE(tm.name);
    std::mt19937 rng(8300 + int(tm.name.size()));
    const Shape m{Mesh{tm.mesh}, random_pose(rng, 1.0)};
    const cgal::MeshReference ref(*tm.mesh, m.pose);
    const Aabb box = world_aabb(m);
    int seg_tested = 0, tri_tested = 0, crossing = 0;
    for (int i = 0; i < kCases; ++i) {
      // A segment as a capsule of radius 0.
      const Eigen::Vector3d p0 = around(rng, box, 0.2);
      const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const double len = std::uniform_real_distribution<double>(0.02, 0.4)(rng);
      const Eigen::Vector3d p1 = p0 + len * dir;
      Pose sp = Pose::Identity();
      sp.translation() = 0.5 * (p0 + p1);
      sp.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir).toRotationMatrix();
      const Shape seg{Capsule{0.0, len}, sp};
      const double dr = ref.segment_distance(p0, p1);
      const DistanceResult r = distance(m, seg);
      if (dr > 1e-9 && !ref.inside(p0)) {
        ++seg_tested;
        ASSERT_NEAR(r.distance, dr, kGjkTol) << "segment #" << i;
        EXPECT_LT(ref.point_distance(r.point_a), 1e-9);
        EXPECT_NEAR((r.point_a - r.point_b).norm(), dr, kGjkTol);
      } else if (dr == 0.0) {
        ++crossing;
        EXPECT_LE(r.distance, 0.0) << "segment #" << i << " crosses the surface";
      }
      // A triangle, as a one-triangle (open) mesh: the mesh-mesh path.
      const Eigen::Vector3d t0 = around(rng, box, 0.2);
      auto tri = std::make_shared<TriangleMesh>();
      tri->vertices = {Eigen::Vector3d::Zero(), 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng)),
                       0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng))};
      tri->triangles = {{0, 1, 2}};
      Pose tp = Pose::Identity();
      tp.translation() = t0;
      const Shape ts{Mesh{tri}, tp};
      const double tr = ref.triangle_distance(tp * tri->vertices[0], tp * tri->vertices[1], tp * tri->vertices[2]);
      const DistanceResult rt = distance(ts, m);
      if (tr > 1e-9 && !ref.inside(t0)) {
        ++tri_tested;
        ASSERT_NEAR(rt.distance, tr, kGjkTol) << "triangle #" << i;
        EXPECT_LT(ref.point_distance(rt.point_b), 1e-9);
        EXPECT_NEAR((rt.point_a - rt.point_b).norm(), tr, kGjkTol);
      } else if (tr == 0.0) {
        EXPECT_LE(rt.distance, 0.0) << "triangle #" << i << " crosses the surface";
      }
    }
    EXPECT_GT(seg_tested, kCases / 2);
    EXPECT_GT(tri_tested, kCases / 3);
    EXPECT_GT(crossing, 10);
  }
}
