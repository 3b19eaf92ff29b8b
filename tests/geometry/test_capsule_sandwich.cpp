// The cylinder side-contact closed form (capsule_sandwich) against the general solvers (GJK/EPA
// with DistanceRequest::closed_forms = false) and against oracles that share nothing with either:
// FCL for separated pairs, bisection on the overlap test for the depth. Pairs are drawn with
// their axes' common perpendicular given, so most meet side to side, with near-degenerate cases:
// nearly parallel axes and closest points within a hair of a rim (or of the inner capsule's end).
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "side_pairs.hpp"

using namespace posture;
using namespace posture::test;

TEST(CapsuleSandwich, AgreesWithTheGeneralSolversOnTenThousandFastPairs) {
  std::mt19937 rng(314159);
  int fast = 0, fast_overlapping = 0, fast_separated = 0, general_wrong = 0;
  double max_diff = 0, max_wrong_sine = 0;
  for (int i = 0; i < 30000; ++i) {
    const bool capsule = i % 3 == 2;
    const Case c = side_case(rng, capsule);
    const DistanceResult r = distance(c.a, c.b), g = distance(c.a, c.b, general());
    const DistanceResult s = distance(c.b, c.a);  // the other order (capsule first for capsules)
    SCOPED_TRACE("case " + std::to_string(i));
    if (r.iterations != 0) continue;  // GJK/EPA answered: the preconditions failed
    ++fast;
    (r.distance < 0 ? fast_overlapping : fast_separated)++;
    // The general solvers are certified within 1e-9, the closed form exact: rounding plus 1e-9.
    // Except where EPA fails on a flat start (parallel axes, found by this test): there the
    // bisection oracle decides, and it must be the closed form that is right.
    if (std::abs(r.distance - g.distance) > 2e-9) {
      ++general_wrong;
      const double sine = c.a.pose.linear().col(2).cross(c.b.pose.linear().col(2)).norm();
      max_wrong_sine = std::max(max_wrong_sine, sine);
      if (r.distance < 0) {
        ASSERT_NEAR(separating(c.a, c.b, r.normal), -r.distance, 1e-6) << "general " << g.distance << " sin " << sine;
      } else {
#ifdef POSTURE_WITH_FCL
        ASSERT_NEAR(fcl_distance(c.a, c.b), r.distance, 1e-6) << "general " << g.distance << " sin " << sine;
#endif
      }
    } else {
      max_diff = std::max(max_diff, std::abs(r.distance - g.distance));
    }
    EXPECT_EQ(s.iterations, 0);
    EXPECT_NEAR(s.distance, r.distance, 1e-12);
    EXPECT_NEAR((s.normal + r.normal).norm(), 0.0, 1e-9);
    expect_consistent_answer(c, r);
  }
  // Most of these pairs meet side to side; the rest (a rim, a cap, a hair past an end, parallel
  // axes through each other) went to GJK/EPA and agreed too.
  EXPECT_GE(fast, 10000);
  EXPECT_GT(fast_overlapping, 1500);
  EXPECT_GT(fast_separated, 5000);
  EXPECT_LT(general_wrong, fast / 50);
  RecordProperty("fast", fast);
  RecordProperty("general_wrong", general_wrong);
  RecordProperty("general_wrong_max_sine_x1e6", int(max_wrong_sine * 1e6));
  RecordProperty("max_diff_nm", int(max_diff * 1e9 * 1000));
}

TEST(CapsuleSandwich, DepthIsTheShortestSeparatingTranslation) {
  // Independent of both solvers' depth: bisection on the overlap test. Along the normal it takes
  // exactly the depth to separate, along any other direction at least that.
  std::mt19937 rng(2718);
  expect_depth_is_shortest_translation(rng, [&](int i) { return side_case(rng, i % 2 == 1); });
}

TEST(CapsuleSandwich, ClosedFormsOfCrossingAndParallelCylinders) {
  // Two unit-length cylinders of radius 0.1 crossing at right angles, axes 0.15 apart: depth 0.05
  // along the common perpendicular; parallel at 0.3: 0.1 apart; a capsule of radius 0.05 lying
  // across a cylinder's middle 0.12 from its axis: depth 0.03.
  const Shape a{Cylinder{0.1, 1.0}, Pose::Identity()};
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(0.15, 0, 0.1);
  const DistanceResult r = distance(a, Shape{Cylinder{0.1, 1.0}, p});
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NEAR(r.distance, -0.05, 1e-15);
  EXPECT_NEAR(r.normal.x(), 1.0, 1e-15);
  EXPECT_NEAR(r.point_a.x(), 0.1, 1e-15);
  EXPECT_NEAR(r.point_a.z(), 0.1, 1e-15);
  Pose q = Pose::Identity();
  q.translation() = Eigen::Vector3d(0, 0.3, 0.2);
  const DistanceResult s = distance(a, Shape{Cylinder{0.1, 1.0}, q});
  EXPECT_EQ(s.iterations, 0);
  EXPECT_NEAR(s.distance, 0.1, 1e-15);
  EXPECT_NEAR(s.normal.y(), 1.0, 1e-15);
  Pose across = p;
  across.translation() = Eigen::Vector3d(0.12, 0, 0);
  const DistanceResult t = distance(Shape{Capsule{0.05, 2.0}, across}, a);
  EXPECT_EQ(t.iterations, 0);
  EXPECT_NEAR(t.distance, -0.03, 1e-15);
  EXPECT_NEAR(t.normal.x(), -1.0, 1e-15);  // from the capsule to the cylinder
  // Past the inner capsule's end (0.45 of 0.5 up the axis): not this closed form's; the two-ball
  // certificate of straight_sides answers it (a point of the side 0.05 deep in the other), as EPA.
  Pose e = p;
  e.translation() = Eigen::Vector3d(0.15, 0, 0.45);
  const Shape high{Cylinder{0.1, 1.0}, e};
  const DistanceResult u = distance(a, high);
  EXPECT_NEAR(u.distance, -0.05, 1e-9);
  EXPECT_NEAR(u.distance, distance(a, high, general()).distance, 2e-9);
}

#ifdef POSTURE_WITH_FCL
TEST(CapsuleSandwich, SeparatedPairsAgreeWithFcl) {
  std::mt19937 rng(161803);
  int tested = 0;
  for (int i = 0; tested < 2000 && i < 20000; ++i) {
    const Case c = side_case(rng, i % 2 == 1);
    const DistanceResult r = distance(c.a, c.b);
    if (r.iterations != 0 || r.distance < 1e-3) continue;
    ++tested;
    EXPECT_NEAR(fcl_distance(c.a, c.b), r.distance, 1e-6);
  }
  EXPECT_EQ(tested, 2000);
}
#endif
