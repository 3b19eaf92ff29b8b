// Penetration depth of overlapping axial pairs (cylinder, elliptical cylinder, capsule) by EPA
// to a loose gap and the closed-form search from its normal (certified to 1e-9 by two balls, else
// to 1e-5 by EPA continued from the same polytope; distance.cpp, axial_depth.hpp), against the general
// solvers (closed_forms = false: EPA certified to 1e-9) and bisection on the overlap test, on
// random pairs, pairs drawn side to side (nearly parallel axes, closest points a hair from a rim)
// and nearly touching pairs (1e-8 to 1e-6 deep).
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "posture/support.hpp"
#include "../../geometry/src/epa.hpp"
#include "axial_pairs.hpp"
#include "random_shapes.hpp"
#include "side_pairs.hpp"

using namespace posture;
using namespace posture::test;

namespace {

constexpr double kCertified = 1e-5 + 1e-9;  // the two EPA certificates together

// Counts over the checked pairs: how many the new path answered within 2e-9 of the general
// solvers (polished, or EPA again at 1e-9 where the polish is not taken).
struct Tally {
  int checked = 0, exact = 0, oracle = 0;
};

// The new answer is within both certificates of the general one (where they differ more, which
// the general solvers do on nearly parallel sides, bisection on the overlap test decides), and
// with `surfaces` its witnesses are on the surfaces, as far apart as reported along a unit normal;
// the other order agrees.
void check_pair(const Shape& a, const Shape& b, Tally& t, bool surfaces = true) {
  const DistanceResult r = distance(a, b), g = distance(a, b, general());
  if (!(g.distance < 0) || r.iterations == 0) return;  // separated, or a closed form's
  ++t.checked;
  if (std::abs(r.distance - g.distance) <= 2e-9) ++t.exact;
  if (std::abs(r.distance - g.distance) > kCertified) {
    ++t.oracle;
    ASSERT_NEAR(separating(a, b, r.normal, 4.0), -r.distance, 1e-6) << "general " << g.distance;
    ASSERT_GE(separating(a, b, g.normal, 4.0), -r.distance - 1e-6) << "general " << g.distance;
  }
  EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
  if (surfaces) {
    EXPECT_NEAR(point_distance(a, r.point_a), 0.0, 1e-7);
    EXPECT_NEAR(point_distance(b, r.point_b), 0.0, 1e-7);
    EXPECT_NEAR((r.point_b - r.point_a).dot(r.normal), r.distance, 1e-7);
    EXPECT_NEAR(distance(b, a).distance, r.distance, 2 * kCertified);
  }
}

}  // namespace

TEST(DepthPolish, RandomAxialPairsAgreeWithTheGeneralSolvers) {
  Tally t;
  for_each_random_axial_pair(9000, 5000, 0.4, [&](const Shape& a, const Shape& b) { check_pair(a, b, t); });
  EXPECT_GE(t.checked, 10000);
  // Polished or (rejected) EPA again at 1e-9: measured 2026-12-14, 17 618 of 17 618 within 2e-9.
  EXPECT_GT(t.exact, 0.99 * t.checked);
  RecordProperty("checked", t.checked);
  RecordProperty("exact", t.exact);
}

TEST(DepthPolish, NearDegenerateSidePairsAgreeWithTheGeneralSolvers) {
  std::mt19937 rng(31337);
  Tally t;
  for (int i = 0; i < 20000; ++i) {
    const Case c = i % 3 == 2 ? elliptical_side_case(rng, i % 2 == 0) : side_case(rng, i % 3 == 1);
    SCOPED_TRACE("case " + std::to_string(i));
    check_pair(c.a, c.b, t, false);
  }
  EXPECT_GE(t.checked, 3000);
  EXPECT_LT(t.oracle, t.checked / 100);
  // Measured 2026-12-14: 6 220 of 6 223 within 2e-9 (the 3 others backed by bisection above).
  EXPECT_GT(t.exact, 0.99 * t.checked);
  RecordProperty("checked", t.checked);
  RecordProperty("exact", t.exact);
}

TEST(DepthPolish, NearlyTouchingPairsKeepTheirSmallDepth) {
  // Overlapping random pairs moved apart along the general solvers' normal until they are only
  // 1e-8 to 1e-6 deep (or, the normal being good to 1e-9 only, just apart): the new answer is the
  // general one within the certificates.
  std::mt19937 rng(2718);
  const Kind kinds[] = {Kind::Cylinder, Kind::EllipticalCylinder, Kind::Capsule};
  const double depths[] = {1e-8, 1e-7, 1e-6};
  int checked = 0, exact = 0;
  for (int i = 0; checked < 2000 && i < 20000; ++i) {
    const Shape a = random_shape(rng, kinds[i % 3], 0.4);
    Shape b = random_shape(rng, kinds[(i / 3) % 3], 0.4);
    if (std::holds_alternative<Capsule>(a.geometry) && std::holds_alternative<Capsule>(b.geometry)) continue;
    const DistanceResult g = distance(a, b, general());
    if (!(g.distance < -1e-3)) continue;
    const double want = depths[i % 3];
    b.pose.translation() += (-g.distance - want) * g.normal;
    const DistanceResult r = distance(a, b), h = distance(a, b, general());
    if (r.iterations == 0) continue;  // a closed form's
    ++checked;
    SCOPED_TRACE("pair " + std::to_string(i));
    // The move leaves them ~want deep or, where the general depth was off (EPA on nearly flat
    // contacts, seen: 2.4e-7), just apart.
    EXPECT_NEAR(r.distance, h.distance, kCertified);
    EXPECT_LE(r.distance, 1e-6);
    EXPECT_GE(r.distance, -want - kCertified);
    if (std::abs(r.distance - h.distance) <= 2e-9) ++exact;
  }
  EXPECT_EQ(checked, 2000);
  // The certificates alone (1e-5) are wider than these depths: the small depth must also be the
  // general solvers' to 2e-9 on (nearly) every pair, so a lost or shifted depth fails here.
  EXPECT_GT(exact, 0.99 * checked);
  RecordProperty("exact", exact);
}

TEST(DepthPolish, DepthIsTheShortestSeparatingTranslation) {
  // 300 random overlapping pairs (at least 1 mm deep) the new path answered: bisection along the
  // normal gives the depth, and along 10 random directions no shorter translation.
  std::mt19937 rng(1414);
  std::normal_distribution<double> n(0.0, 1.0);
  const Kind kinds[] = {Kind::Cylinder, Kind::EllipticalCylinder, Kind::Capsule};
  int tested = 0;
  for (int i = 0; tested < 300 && i < 20000; ++i) {
    const Shape a = random_shape(rng, kinds[i % 3], 0.4), b = random_shape(rng, kinds[(i / 3 + 1) % 3], 0.4);
    const DistanceResult r = distance(a, b);
    if (r.iterations == 0 || r.distance > -1e-3) continue;
    ++tested;
    SCOPED_TRACE("pair " + std::to_string(i));
    EXPECT_NEAR(separating(a, b, r.normal), -r.distance, 1e-6);
    for (int k = 0; k < 10; ++k)
      EXPECT_GE(separating(a, b, Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()), -r.distance - 1e-6);
  }
  EXPECT_EQ(tested, 300);
}

// A shape's support map as one type, so that two pairs' EPA runs share their thread's polytope.
struct WorldMap {
  const Shape* s;
  Eigen::Vector3d operator()(const Eigen::Vector3d& d) const { return support_world(*s, d); }
};

TEST(DepthPolish, ResumedEpaIsOneRunToTheSmallerGap) {
  // distance() runs EPA to 1e-2 and, where the search's depth is not certified by the balls, on
  // to 1e-5 from the same polytope (detail::EpaState): the same answer as one run to 1e-5, bit
  // for bit; with another EPA run in between the state is stale and EPA starts afresh (a resumed
  // foreign polytope would give another pair's depth).
  std::mt19937 rng(9001);
  int resumed = 0, stale = 0;
  Shape prev_a = random_shape(rng, Kind::Cylinder, 0.4), prev_b = random_shape(rng, Kind::Cylinder, 0.4);
  for (int i = 0; resumed < 300 && i < 5000; ++i) {
    const Shape a = random_shape(rng, Kind::Cylinder, 0.4), b = random_shape(rng, Kind::EllipticalCylinder, 0.4);
    const WorldMap sa{&a}, sb{&b};
    detail::Simplex s;
    const detail::ConvexResult r =
        detail::gjk(sa, sb, Eigen::Vector3d(a.pose.translation() - b.pose.translation()), 1e-9, 128, s);
    if (!r.intersecting) continue;
    SCOPED_TRACE("pair " + std::to_string(i));
    const detail::ConvexResult one = detail::epa(sa, sb, s, 1e-5, 1024);
    detail::EpaState state;
    const detail::ConvexResult loose = detail::epa(sa, sb, s, 1e-2, 1024, 0.0, &state);
    ASSERT_TRUE(state.resumable);
    if (i % 2 == 1) {  // another pair's EPA (the same support map types) in between
      const WorldMap pa{&prev_a}, pb{&prev_b};
      detail::Simplex t;
      if (detail::gjk(pa, pb, Eigen::Vector3d(prev_a.pose.translation() - prev_b.pose.translation()), 1e-9, 128, t)
              .intersecting) {
        detail::epa(pa, pb, t, 1e-5, 1024);
        ++stale;
      }
    }
    const detail::ConvexResult two = detail::epa(sa, sb, s, 1e-5, 1024, 0.0, &state);
    EXPECT_EQ(two.distance, one.distance);
    EXPECT_EQ(two.normal, one.normal);
    EXPECT_EQ(two.iterations, one.iterations);
    EXPECT_LE(loose.iterations, one.iterations);
    ++resumed;
    prev_a = a;
    prev_b = b;
  }
  EXPECT_EQ(resumed, 300);
  EXPECT_GT(stale, 50);
}
