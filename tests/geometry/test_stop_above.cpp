// DistanceRequest::stop_above ("apart by more than this?"): a pair certified apart by more than
// the bound is not measured further and reports a lower bound, never above the exact distance and
// always above the bound; every other pair gets the answer it gets without it. Random pairs of
// every convex type, near and moved apart.
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "random_shapes.hpp"

using namespace posture;
using namespace posture::test;

TEST(StopAbove, LowerBoundAboveTheBoundAndNeverAboveTheExactDistance) {
  const Kind kinds[] = {Kind::Sphere, Kind::Cylinder, Kind::EllipticalCylinder, Kind::Capsule, Kind::Box, Kind::Convex};
  const double bounds[] = {0.02, 0.2, 0.6};
  int stopped = 0, measured = 0;
  long stopped_iterations = 0, full_iterations = 0;
  for (Kind ka : kinds)
    for (Kind kb : kinds) {
      std::mt19937 rng(7100 + 10 * int(ka) + int(kb));
      std::uniform_real_distribution<double> shift(0.0, 1.5);
      for (int i = 0; i < 150; ++i) {
        const Shape a = random_shape(rng, ka, 0.6);
        Shape b = random_shape(rng, kb, 0.6);
        b.pose.translation().x() += shift(rng);
        const DistanceResult exact = distance(a, b);
        for (const double bound : bounds) {
          SCOPED_TRACE(std::string(kind_name(ka)) + " vs " + kind_name(kb) + " pair " + std::to_string(i) + " bound " +
                       std::to_string(bound));
          DistanceRequest req;
          req.stop_above = bound;
          const DistanceResult r = distance(a, b, req);
          if (r.stopped_above) {
            ++stopped;
            stopped_iterations += r.iterations;
            full_iterations += exact.iterations;
            EXPECT_GT(r.distance, bound);
            EXPECT_LE(r.distance, exact.distance + 1e-9);
          } else {
            ++measured;
            EXPECT_EQ(r.distance, exact.distance);
            EXPECT_EQ(r.point_a, exact.point_a);
            EXPECT_EQ(r.point_b, exact.point_b);
          }
        }
      }
    }
  // Measured 2026-12-15: 6 250 of the 16 200 queries stopped, with 0.83 solver iterations (the
  // capsules' bound answers most axial pairs with none) where the full measure took 6.2.
  EXPECT_GT(stopped, 3000);
  EXPECT_GT(measured, 3000);
  EXPECT_LT(2 * stopped_iterations, full_iterations);
  RecordProperty("stopped", stopped);
  RecordProperty("measured", measured);
  RecordProperty("stopped_iterations", int(stopped_iterations));
  RecordProperty("full_iterations", int(full_iterations));
}

TEST(StopAbove, OffByDefaultAndNeverForOverlappingPairs) {
  EXPECT_EQ(DistanceRequest{}.stop_above, 0.0);
  const Shape a{Cylinder{0.2, 1.0}, Pose::Identity()};
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(0.3, 0, 0);
  const Shape b{Box{Eigen::Vector3d(0.3, 0.3, 0.3)}, p};  // 5 cm deep in the cylinder
  DistanceRequest req;
  req.stop_above = 1e-6;
  const DistanceResult r = distance(a, b, req);
  EXPECT_FALSE(r.stopped_above);
  EXPECT_NEAR(r.distance, -0.05, 1e-9);
  EXPECT_FALSE(distance(a, b).stopped_above);
}
