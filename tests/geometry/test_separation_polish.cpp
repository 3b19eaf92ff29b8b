// Distance of separated axial pairs (cylinder, elliptical cylinder, capsule) by GJK stopped at a
// loose gap and a certified polish of the normal (separation_polish.hpp), against the general
// solvers (closed_forms = false: GJK certified to 1e-9), an independent certificate from the
// shapes' own support maps (the plane of the reported normal bounds the distance from below, the
// witnesses from above) and FCL; on random pairs, pairs drawn side to side (nearly parallel axes,
// closest points a hair from a rim) and nearly touching pairs (1e-8 to 1e-4 apart).
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "posture/support.hpp"
#include "../../geometry/src/separation_polish.hpp"
#include "axial_pairs.hpp"
#include "random_shapes.hpp"
#include "side_pairs.hpp"

using namespace posture;
using namespace posture::test;

namespace {

struct Tally {
  int checked = 0, polished = 0, exact = 0, general_certified = 0;
  int certified_by[5] = {};  // polished answers by certified_by_planes' answer
  int alone = 0;             // pairs the polish alone certifies from the general solvers' normal
};

// Lower bound on the distance from the plane with normal n (from a to b): -(h_a(n) + h_b(-n)),
// with the support maps of support.hpp (not the closed forms of the new path).
double plane_bound(const Shape& a, const Shape& b, const Eigen::Vector3d& n) {
  return -(n.dot(support_world(a, n)) - n.dot(support_world(b, -n)));
}

// The polish itself (separation_polish.hpp, internal to geometry) from the normal n0.
bool polish(const Shape& a, const Shape& b, const Eigen::Vector3d& n0, detail::SeparationPolish& p) {
  detail::Axial A, B;
  return detail::axial_of(a, A) && detail::axial_of(b, B) && detail::polish_separation(A, B, n0, 1e-9, p);
}

// How an answer `distance` (witnesses of direction d, from a to b) is certified exact to 1e-9 by
// an independent lower bound, the support planes (support.hpp's maps) of a normal: 4 of the
// normal the answer reports as its certificate (DistanceResult::certified_normal), 1 of d, 2 of
// the normal the polish certifies from d, 3 of `other` (any normal's planes bound the distance
// from below: the polish only proposes the normal, its own closed-form certificate is not used);
// 0: by none of them.
int certified_by_planes(const Shape& a, const Shape& b, const Eigen::Vector3d& d, double distance,
                        const Eigen::Vector3d& other, const Eigen::Vector3d& reported) {
  if (std::abs(reported.norm() - 1.0) < 1e-12 && plane_bound(a, b, reported) >= distance - 1e-9) return 4;
  if (plane_bound(a, b, d) >= distance - 1e-9) return 1;
  if (detail::SeparationPolish p; polish(a, b, d, p) && plane_bound(a, b, p.normal) >= distance - 1e-9) return 2;
  return plane_bound(a, b, other) >= distance - 1e-9 ? 3 : 0;
}

// A separated pair the general solvers measured: the new answer is never worse than theirs
// (both are upper bounds: witnesses on the surfaces, as far apart as reported), and where GJK's
// own certificate holds (the support planes of its normal, from support.hpp's maps, within
// 1.5e-9 of its distance: a lower bound) never below that bound, so exact to ~3.5e-9 by an oracle
// that shares nothing with the new closed forms. Where GJK stalled (nearly touching or nearly
// parallel sides) only the first holds, so each polished answer (fewer GJK iterations than the
// general run) is also certified on its own (certified_by_planes: every one must
// be), and the polish alone from the general normal too. The same both ways round.
void check_pair(const Shape& a, const Shape& b, Tally& t) {
  const DistanceResult g = distance(a, b, general());
  if (!(g.distance > 0)) return;
  const DistanceResult r = distance(a, b);
  if (r.iterations == 0) return;  // a closed form's
  ++t.checked;
  if (std::abs(r.distance - g.distance) <= 2e-9) ++t.exact;
  EXPECT_LE(r.distance, g.distance + 2e-9);
  const double plane = plane_bound(a, b, g.normal);
  if (plane >= g.distance - 1.5e-9) {
    ++t.general_certified;
    EXPECT_GE(r.distance, plane - 1e-12);
  }
  EXPECT_NEAR(point_distance(a, r.point_a), 0.0, 1e-7);
  EXPECT_NEAR(point_distance(b, r.point_b), 0.0, 1e-7);
  // Every answer on its own, wherever GJK stalled too: its witnesses on or inside their shapes
  // (the library's point query), so it is an upper bound.
  EXPECT_LE(point_distance(a, r.point_a), 1e-12);
  EXPECT_LE(point_distance(b, r.point_b), 1e-12);
  // The polish alone from the general solvers' normal (where GJK stalled, its plane up to 4 cm
  // off): the planes of the normal it certifies, from support.hpp's maps, within 1e-9 below its
  // distance, its witnesses on or inside the shapes, never above the general answer.
  detail::SeparationPolish p;
  if (polish(a, b, g.normal, p)) {
    ++t.alone;
    EXPECT_GE(plane_bound(a, b, p.normal), p.distance - 1e-9) << "distance " << p.distance;
    EXPECT_LE(point_distance(a, p.a), 1e-12);
    EXPECT_LE(point_distance(b, p.b), 1e-12);
    EXPECT_NEAR((p.b - p.a).norm(), p.distance, 1e-12);
    EXPECT_LE(p.distance, g.distance + 2e-9);
  }
  // Each polished answer certified exact to 1e-9 by some normal's support planes (the polish
  // without GJK counts evaluations of h as its iterations; its certified normal is Newton's).
  if (r.iterations < g.iterations || r.certified_normal != r.normal) {
    ++t.polished;
    const int how =
        certified_by_planes(a, b, (r.point_b - r.point_a) / r.distance, r.distance, p.normal, r.certified_normal);
    ++t.certified_by[how];
    EXPECT_NE(how, 0) << "distance " << r.distance;
  }
  EXPECT_NEAR((r.point_b - r.point_a).norm(), r.distance, 1e-12);
  EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
  EXPECT_NEAR((r.point_b - r.point_a).dot(r.normal), r.distance, 1e-12);
  EXPECT_NEAR(distance(b, a).distance, r.distance, 2e-9);
}

void record_certificates(const Tally& t) {
  const char* names[] = {"uncertified", "by_direction", "by_polish_from_direction", "by_polish_from_general",
                         "by_reported_normal"};
  for (int i = 0; i < 5; ++i) ::testing::Test::RecordProperty(names[i], t.certified_by[i]);
  ::testing::Test::RecordProperty("alone", t.alone);
}

const Kind kAxial[] = {Kind::Cylinder, Kind::EllipticalCylinder, Kind::Capsule};

}  // namespace

TEST(SeparationPolish, RandomAxialPairsAgreeWithTheGeneralSolvers) {
  Tally t;
  for_each_random_axial_pair(4000, 2000, 0.6, [&](const Shape& a, const Shape& b) { check_pair(a, b, t); });
  EXPECT_GE(t.checked, 10000);
  // Measured 2026-12-14: 99 % of the separated random pairs are answered by the polish.
  EXPECT_GT(t.polished, 0.95 * t.checked);
  EXPECT_EQ(t.general_certified, t.checked);
  EXPECT_EQ(t.exact, t.checked);
  RecordProperty("checked", t.checked);
  RecordProperty("polished", t.polished);
  RecordProperty("general_certified", t.general_certified);
  RecordProperty("exact", t.exact);
  record_certificates(t);
}

TEST(SeparationPolish, NearDegenerateSidePairsAgreeWithTheGeneralSolvers) {
  // Side-to-side draws (axes nearly parallel, from 0 to 1e-3 rad, closest points a hair either
  // side of a rim), apart ones only; capsule sides against cylinders and elliptical ones.
  std::mt19937 rng(5151);
  Tally t;
  for (int i = 0; i < 12000; ++i) {
    Case c = i % 3 == 2 ? elliptical_side_case(rng, i % 2 == 0) : side_case(rng, i % 3 == 1);
    if (i % 4 == 3) std::swap(c.a, c.b);
    SCOPED_TRACE("case " + std::to_string(i));
    check_pair(c.a, c.b, t);
  }
  EXPECT_GE(t.checked, 1000);
  EXPECT_GT(t.polished, 0.5 * t.checked);
  EXPECT_GT(t.exact, 0.99 * t.checked);
  RecordProperty("checked", t.checked);
  RecordProperty("polished", t.polished);
  RecordProperty("general_certified", t.general_certified);
  RecordProperty("exact", t.exact);
  record_certificates(t);
}

TEST(SeparationPolish, NearlyTouchingPairsKeepTheirSmallDistance) {
  // Random pairs moved along the general solvers' normal until they are 1e-8 to 1e-4 apart.
  std::mt19937 rng(8080);
  const double gaps[] = {1e-8, 1e-7, 1e-6, 1e-5, 1e-4};
  Tally t;
  int moved = 0;
  for (int i = 0; moved < 3000 && i < 40000; ++i) {
    const Shape a = random_shape(rng, kAxial[i % 3], 0.6);
    Shape b = random_shape(rng, kAxial[(i / 3) % 3], 0.6);
    if (std::holds_alternative<Capsule>(a.geometry) && std::holds_alternative<Capsule>(b.geometry)) continue;
    const DistanceResult g = distance(a, b, general());
    if (!(g.distance > 1e-3)) continue;
    const double want = gaps[i % 5];
    b.pose.translation() -= (g.distance - want) * g.normal;
    ++moved;
    SCOPED_TRACE("pair " + std::to_string(i));
    check_pair(a, b, t);
  }
  EXPECT_EQ(moved, 3000);
  EXPECT_GE(t.checked, 2500);
  EXPECT_GT(t.polished, 0.8 * t.checked);
  // GJK stalls on many of these (its normal's plane is then off, by up to 4 cm, its distance by
  // up to 2.6e-8): the new answers are within 2e-9 of the general ones on most, below them on
  // the others.
  EXPECT_GT(t.exact, 0.9 * t.checked);
  // Every polished answer is certified by support.hpp's planes of some normal: before
  // DistanceResult::certified_normal, 39 of the 2675 (1.5 %) were certified by none of the
  // normals the test could try (the witnesses' direction is noise at 1e-8 apart, the polish from
  // it or from the general normal does not close there).
  EXPECT_EQ(t.certified_by[0], 0);
  RecordProperty("checked", t.checked);
  RecordProperty("polished", t.polished);
  RecordProperty("general_certified", t.general_certified);
  RecordProperty("exact", t.exact);
  record_certificates(t);
}

#ifdef POSTURE_WITH_FCL
TEST(SeparationPolish, CircularPairsAgreeWithFcl) {
  // FCL has cylinders and capsules (not elliptical ones): its distance within 1e-6.
  const Kind kinds[] = {Kind::Cylinder, Kind::Capsule};
  int checked = 0;
  for (Kind ka : kinds)
    for (Kind kb : kinds) {
      if (ka == Kind::Capsule && kb == Kind::Capsule) continue;
      std::mt19937 rng(6000 + 10 * int(ka) + int(kb));
      for (int i = 0; i < 1500; ++i) {
        const Shape a = random_shape(rng, ka, 0.6), b = random_shape(rng, kb, 0.6);
        const DistanceResult r = distance(a, b);
        if (!(r.distance > 1e-4) || r.iterations == 0) continue;
        ++checked;
        EXPECT_NEAR(fcl_distance(a, b), r.distance, 1e-6) << kind_name(ka) << " vs " << kind_name(kb) << " pair " << i;
        EXPECT_NEAR(fcl_distance(b, a), r.distance, 1e-6) << kind_name(ka) << " vs " << kind_name(kb) << " pair " << i;
      }
    }
  EXPECT_GE(checked, 2500);
}
#endif

// The polish without GJK (polish_separation_direct, tried first by distance(): the flat ends
// facing the other shape, then Newton from the axis segments' closest points' direction): where
// it answers, the planes of its normal (support.hpp's maps, not its closed forms) are within 1e-9
// below its distance and its witnesses on the surfaces, so it is exact to 1e-9 whatever the
// general solvers say; it agrees with them to 2e-9; it never answers an overlapping pair (its
// certificate is a separating plane); and it answers most separated pairs, near (the benchmark's
// mix) and far (b moved 1.5 m along X, BM_PairSeparated's). Measured 2026-12-15 on these draws:
// 96 % of the near ones, 99 % of the far ones.
TEST(SeparationPolish, WithoutGjkCertifiedToTheToleranceOrDeclined) {
  int separated = 0, answered = 0, overlapping = 0;
  for (const double shift : {0.0, 1.5}) {
    int s = 0, n = 0;
    for_each_random_axial_pair(4100, 1200, 0.6, [&](const Shape& a, Shape b) {
      b.pose.translation().x() += shift;
      detail::Axial A, B;
      ASSERT_TRUE(detail::axial_of(a, A) && detail::axial_of(b, B));
      const DistanceResult g = distance(a, b, general());
      detail::SeparationPolish p;
      const bool ok = detail::polish_separation_direct(A, B, 1e-9, p);
      if (g.distance < -1e-9) {
        ++overlapping;
        EXPECT_FALSE(ok) << "overlapping by " << -g.distance << ", answered " << p.distance;
        return;
      }
      if (!(g.distance > 1e-9)) return;
      ++s;
      if (!ok) return;
      ++n;
      EXPECT_GE(plane_bound(a, b, p.normal), p.distance - 1e-9) << "distance " << p.distance;
      EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
      EXPECT_NEAR(point_distance(a, p.a), 0.0, 1e-7);
      EXPECT_NEAR(point_distance(b, p.b), 0.0, 1e-7);
      EXPECT_LE(point_distance(a, p.a), 1e-12);
      EXPECT_LE(point_distance(b, p.b), 1e-12);
      EXPECT_NEAR((p.b - p.a).norm(), p.distance, 1e-12);
      EXPECT_NEAR(p.distance, g.distance, 2e-9);
      // distance() takes it (the same answer, with evaluations of h as its iterations; a capsule
      // b is asked as a, the pair swapped).
      DistanceRequest direct;
      direct.separation_without_gjk = true;
      const DistanceResult r = distance(a, b, direct);
      detail::SeparationPolish q = p;
      if (std::holds_alternative<Capsule>(b.geometry)) {
        EXPECT_TRUE(detail::polish_separation_direct(B, A, 1e-9, q));
      }
      if (r.iterations > 0) {
        EXPECT_NEAR(r.distance, q.distance, 1e-15);
      }
    });
    separated += s;
    answered += n;
    EXPECT_GT(n, (shift > 0 ? 0.97 : 0.9) * s) << "shift " << shift;
    RecordProperty(shift > 0 ? "far_answered" : "near_answered", n);
    RecordProperty(shift > 0 ? "far_separated" : "near_separated", s);
  }
  EXPECT_GE(separated, 10000);
  EXPECT_GE(overlapping, 1000);
}

// A flat end facing the other shape, the other's lowest point over the end's disc: the end's
// plane gives the distance in one evaluation, the same as the general solvers' to 1e-9.
TEST(SeparationPolish, FlatEndFacingARimIsAnsweredInOneEvaluation) {
  const Shape a{Cylinder{0.2, 1.0}, Pose::Identity()};  // top end at z = 0.5
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  for (const double z : {0.9, 1.2, 2.0}) {
    pose.translation() = Eigen::Vector3d(0.03, -0.02, z);
    for (const Shape& b : {Shape{Cylinder{0.1, 0.5}, pose}, Shape{EllipticalCylinder{0.12, 0.05, 0.4}, pose},
                           Shape{Capsule{0.08, 0.3}, pose}}) {
      const Eigen::Vector3d low = support_world(b, -Eigen::Vector3d::UnitZ());
      ASSERT_LT(std::hypot(low.x(), low.y()), 0.2);  // over the disc
      detail::Axial A, B;
      ASSERT_TRUE(detail::axial_of(a, A) && detail::axial_of(b, B));
      detail::SeparationPolish p;
      ASSERT_TRUE(detail::polish_separation_direct(A, B, 1e-9, p)) << "z " << z;
      EXPECT_EQ(p.evaluations, 1);
      EXPECT_NEAR(p.distance, low.z() - 0.5, 1e-12);
      EXPECT_NEAR(p.b.z(), low.z(), 1e-12);
      EXPECT_NEAR(p.a.z(), 0.5, 1e-12);
      EXPECT_NEAR((p.normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
      DistanceRequest direct;
      direct.separation_without_gjk = true;
      EXPECT_NEAR(distance(a, b, direct).distance, low.z() - 0.5, 1e-12);
      EXPECT_NEAR(distance(a, b, general()).distance, low.z() - 0.5, 1e-9);
      EXPECT_NEAR(distance(b, a, direct).distance, low.z() - 0.5, 1e-12);  // the end is b's then
    }
  }
}
