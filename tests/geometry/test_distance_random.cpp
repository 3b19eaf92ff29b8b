// Randomised agreement with independent methods (fixed seeds): FCL (test-only oracle) for the
// types it has, alternating projections (a convex solve that uses only point projections, no
// support functions) for elliptical cylinders, and properties (symmetry, witnesses on the
// surfaces, |pa - pb| = |d|) for every pair type.
#include <gtest/gtest.h>

#include "posture/distance.hpp"
#include "posture/support.hpp"
#include "random_shapes.hpp"
#include "side_pairs.hpp"

#ifdef POSTURE_WITH_FCL
#include "posture/fcl_geometry.hpp"
#endif

using namespace posture;
using namespace posture::test;

namespace {

constexpr int kPairsPerType = 1000;

const Kind kAll[] = {Kind::Sphere, Kind::Cylinder, Kind::EllipticalCylinder, Kind::Capsule, Kind::Box, Kind::Convex};

// Independent solve: alternating projections p <- proj_A(proj_B(p)) between two convex sets
// converge to a pair of closest points when the sets are separated.
double alternating_projections(const Shape& a, const Shape& b, Eigen::Vector3d* pa, Eigen::Vector3d* pb) {
  Eigen::Vector3d x = a.pose.translation(), y;
  point_distance(b, x, &y);
  point_distance(a, y, &x);
  double prev = 1e300;
  for (int it = 0; it < 200000; ++it) {
    point_distance(b, x, &y);
    Eigen::Vector3d nx;
    if (point_distance(a, y, &nx) < 0) nx = y;
    const double d = (nx - y).norm();
    x = nx;
    if (prev - d < 1e-15) break;
    prev = d;
  }
  point_distance(b, x, &y);
  if (pa) *pa = x;
  if (pb) *pb = y;
  return (x - y).norm();
}

}  // namespace

TEST(DistanceRandom, PropertiesForEveryConvexPair) {
  for (Kind ka : kAll)
    for (Kind kb : kAll) {
      std::mt19937 rng(1234 + 10 * int(ka) + int(kb));
      int separated = 0, penetrating = 0;
      for (int i = 0; i < 200; ++i) {
        const Shape a = random_shape(rng, ka, 0.6), b = random_shape(rng, kb, 0.6);
        const DistanceResult r = distance(a, b), s = distance(b, a);
        SCOPED_TRACE(std::string(kind_name(ka)) + " vs " + kind_name(kb) + " #" + std::to_string(i));
        EXPECT_NEAR(r.distance, s.distance, 1e-6);
        EXPECT_NEAR((r.point_a - r.point_b).norm(), std::abs(r.distance), 1e-7);
        EXPECT_NEAR(point_distance(a, r.point_a), 0.0, 1e-6);
        EXPECT_NEAR(point_distance(b, r.point_b), 0.0, 1e-6);
        if (r.distance > 0) {
          ++separated;
        } else {
          ++penetrating;
          // Moving b by |d| along the normal (plus a little) separates; less does not.
          Shape moved = b;
          moved.pose.translation() += (-r.distance + 1e-5) * r.normal;
          EXPECT_GT(distance(a, moved).distance, 0.0);
          moved.pose.translation() = b.pose.translation() + (-r.distance * 0.9) * r.normal;
          EXPECT_LT(distance(a, moved).distance, 1e-9);
        }
      }
      EXPECT_GT(separated, 10);
      EXPECT_GT(penetrating, 10);
    }
}

TEST(DistanceRandom, EllipticalCylinderAgainstAlternatingProjections) {
  for (Kind kb : kAll) {
    std::mt19937 rng(99 + int(kb));
    int tested = 0;
    for (int i = 0; tested < kPairsPerType && i < 20 * kPairsPerType; ++i) {
      const Shape a = random_shape(rng, Kind::EllipticalCylinder, 1.0), b = random_shape(rng, kb, 1.0);
      const DistanceResult r = distance(a, b);
      if (r.distance < 0.01) continue;  // alternating projections needs separated sets
      ++tested;
      const double ref = alternating_projections(a, b, nullptr, nullptr);
      ASSERT_NEAR(r.distance, ref, 1e-6) << "elliptical_cylinder vs " << kind_name(kb) << " #" << i;
      EXPECT_LE(r.distance, ref + 1e-9);  // GJK's upper bound is a real distance between points
    }
    EXPECT_EQ(tested, kPairsPerType);
  }
}

TEST(DistanceRandom, PenetrationDepthIsTheShortestSeparatingTranslation) {
  // Independent check of EPA: along any direction u, the translation of b that separates the
  // shapes (found by bisection on GJK's overlap test) is never shorter than the reported depth,
  // and along the reported normal it equals it.
  std::mt19937 rng(2024);
  std::normal_distribution<double> n(0.0, 1.0);
  for (Kind ka : kAll)
    for (Kind kb : kAll) {
      int tested = 0;
      for (int i = 0; tested < 20 && i < 5000; ++i) {
        const Shape a = random_shape(rng, ka, 0.25), b = random_shape(rng, kb, 0.25);
        const DistanceResult r = distance(a, b);
        if (r.distance > -0.01) continue;
        ++tested;
        auto separating = [&](const Eigen::Vector3d& u) { return test::separating(a, b, u, 4.0); };
        SCOPED_TRACE(std::string(kind_name(ka)) + " vs " + kind_name(kb));
        {
          const Eigen::Vector3d w = support_world(a, r.normal) - support_world(b, -r.normal);
          EXPECT_NEAR(separating(r.normal), -r.distance, 1e-6) << "support gap " << w.dot(r.normal) + r.distance;
        }
        for (int k = 0; k < 30; ++k) {
          const Eigen::Vector3d u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
          EXPECT_GE(separating(u), -r.distance - 1e-6);
        }
      }
      EXPECT_EQ(tested, 20);
    }
}

#ifdef POSTURE_WITH_FCL
TEST(DistanceRandom, AgreesWithFclOnSeparatedPairs) {
  const Kind fcl_kinds[] = {Kind::Sphere, Kind::Cylinder, Kind::Capsule, Kind::Box, Kind::Convex};
  for (Kind ka : fcl_kinds)
    for (Kind kb : fcl_kinds) {
      if (int(kb) < int(ka)) continue;
      std::mt19937 rng(555 + 10 * int(ka) + int(kb));
      int tested = 0, worse = 0;
      double max_err = 0;
      for (int i = 0; tested < kPairsPerType && i < 20 * kPairsPerType; ++i) {
        const Shape a = random_shape(rng, ka, 1.0), b = random_shape(rng, kb, 1.0);
        const DistanceResult r = distance(a, b);
        if (r.distance < 0.01) continue;
        ++tested;
        const double f = fcl_distance(a, b, false);
        // FCL's GJK stops at its own tolerance and reports an upper bound; ours is certified.
        // When they differ by more than 1e-6, the alternating-projection solve decides.
        if (std::abs(f - r.distance) > 1e-6) {
          ++worse;
          const double ref = alternating_projections(a, b, nullptr, nullptr);
          EXPECT_NEAR(r.distance, ref, 1e-6) << kind_name(ka) << " vs " << kind_name(kb) << " fcl " << f;
        }
        max_err = std::max(max_err, std::abs(f - r.distance));
      }
      EXPECT_EQ(tested, kPairsPerType);
      RecordProperty(std::string(kind_name(ka)) + "_" + kind_name(kb) + "_fcl_disagreements", worse);
      // FCL must agree within 1e-6 on the vast majority (its own GJK tolerance is looser).
      EXPECT_LT(worse, kPairsPerType / 10) << kind_name(ka) << " vs " << kind_name(kb) << " max diff " << max_err;
    }
}

#endif
