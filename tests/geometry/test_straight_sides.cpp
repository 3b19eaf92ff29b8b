// Elliptical cylinder side-to-side contacts (straight_sides: the side lines' crossing, exact when
// apart, certified by two balls when overlapping) against the general solvers (closed_forms =
// false) and against bisection on the overlap test. Pairs drawn with the side lines crossing at a
// given depth, axes from 1e-5 rad to crossing, crossing points a hair from the ends.
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "side_pairs.hpp"

using namespace posture;
using namespace posture::test;

TEST(StraightSides, AgreesWithTheGeneralSolversOnTenThousandFastPairs) {
  std::mt19937 rng(4242);
  int fast = 0, fast_overlapping = 0, general_wrong = 0;
  for (int i = 0; i < 24000; ++i) {
    const Case c = elliptical_side_case(rng, i % 4 == 3);
    const DistanceResult r = distance(c.a, c.b);
    if (r.iterations != 0) continue;  // GJK/EPA answered: the preconditions or the certificate failed
    ++fast;
    if (r.distance < 0) ++fast_overlapping;
    SCOPED_TRACE("case " + std::to_string(i));
    const DistanceResult g = distance(c.a, c.b, general()), s = distance(c.b, c.a);
    // The other order: the same closed form, or (a certificate closing on one side of its 1e-9
    // only) GJK/EPA, which on these nearly flat contacts can stop short of their 1e-9 (seen: 4e-9).
    if (s.iterations == 0) {
      EXPECT_NEAR(s.distance, r.distance, 1e-12);
      EXPECT_NEAR((s.normal + r.normal).norm(), 0.0, 1e-9);
    } else {
      EXPECT_NEAR(s.distance, r.distance, 1e-8);
    }
    if (std::abs(r.distance - g.distance) > 2e-9) {  // the oracle decides (GJK/EPA near contact)
      ++general_wrong;
      if (r.distance < 0) {
        ASSERT_NEAR(separating(c.a, c.b, r.normal), -r.distance, 1e-6) << "general " << g.distance;
      } else {
        ASSERT_GT(g.distance, r.distance - 2e-9);  // ours is realised by two surface points
      }
    }
    expect_consistent_answer(c, r);
  }
  EXPECT_GE(fast, 10000);
  EXPECT_GT(fast_overlapping, 2000);
  EXPECT_LT(general_wrong, fast / 100);
  RecordProperty("fast", fast);
  RecordProperty("fast_overlapping", fast_overlapping);
  RecordProperty("general_wrong", general_wrong);
}

TEST(StraightSides, DepthIsTheShortestSeparatingTranslation) {
  std::mt19937 rng(777);
  expect_depth_is_shortest_translation(rng, [&](int) { return elliptical_side_case(rng, false); });
}

TEST(StraightSides, CrossingEllipticalBeamsInClosedForm) {
  // Two beams of radii 0.2 and 0.1, one along Z, one along X with its axis 0.15 away along Y:
  // their narrow (0.1) sides face each other along Y, 0.1 + 0.1 - 0.15 = 0.05 deep; with the axes
  // 0.3 apart they are 0.1 apart.
  const Shape a{EllipticalCylinder{0.2, 0.1, 1.0}, Pose::Identity()};
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();  // axis along X, local X along -Z
  p.translation() = Eigen::Vector3d(0, 0.15, 0.1);
  const DistanceResult r = distance(a, Shape{EllipticalCylinder{0.2, 0.1, 1.0}, p});
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NEAR(r.distance, -0.05, 1e-12);
  EXPECT_NEAR(r.normal.y(), 1.0, 1e-12);
  p.translation().y() = 0.3;
  const DistanceResult s = distance(a, Shape{EllipticalCylinder{0.2, 0.1, 1.0}, p});
  EXPECT_EQ(s.iterations, 0);
  EXPECT_NEAR(s.distance, 0.1, 1e-12);
  EXPECT_NEAR(s.point_a.y(), 0.1, 1e-12);
}
