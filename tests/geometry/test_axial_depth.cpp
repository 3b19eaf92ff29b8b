// Overlapping axial pairs measured without EPA (axial_depth.hpp: Newton on the closed-form support
// function, certified by two inscribed balls; distance() uses it where a capsule is in the pair,
// the test asks it of every axial pair): every certified depth against an independent one,
// EPA on support.hpp's support maps (closed_forms off) asked for 1e-12, whose nearest face is a
// lower bound on the depth and whose normal's support value (support.hpp, not axial_support.hpp)
// an upper bound. Certified to 1e-9 means: lower - 1e-12 <= depth <= upper + 1e-9.
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "posture/support.hpp"
#include "../../geometry/src/axial_depth.hpp"
#include "../../geometry/src/epa.hpp"
#include "axial_pairs.hpp"
#include "random_shapes.hpp"
#include "side_pairs.hpp"

using namespace posture;
using namespace posture::test;

namespace {

// h(n) of a - b on support.hpp's maps: an upper bound on the depth for any unit n.
double support_value(const Shape& a, const Shape& b, const Eigen::Vector3d& n) {
  return n.dot(support_world(a, n) - support_world(b, -n));
}

struct Tally {
  int overlapping = 0, certified = 0, tight = 0;  // tight: the oracle's bounds within 1e-11
  double worst_above = 0.0;                       // largest depth - upper bound
};

// The oracle for pair a, b: EPA on support.hpp's maps asked for 1e-12.
DistanceResult oracle_depth(const Shape& a, const Shape& b) {
  DistanceRequest oracle = general();
  oracle.tolerance = 1e-12;
  return distance(a, b, oracle);
}

// A certified depth d of an overlapping pair against the oracle's answer g.
void check_certified(const Shape& a, const Shape& b, const detail::AxialDepth& d, const DistanceResult& g, Tally& t,
                     double lower_slack) {
  ++t.certified;
  const double lower = -g.distance, upper = std::min(support_value(a, b, g.normal), 1e300);
  t.tight += upper - lower <= 1e-11;
  t.worst_above = std::max(t.worst_above, d.depth - upper);
  // The reported normal's own support value (support.hpp) is the depth: it is an upper bound.
  ASSERT_NEAR(d.normal.norm(), 1.0, 1e-12);
  ASSERT_NEAR(support_value(a, b, d.normal), d.depth, 1e-12);
  ASSERT_LE(d.depth, upper + 1e-9) << "more than 1e-9 above the oracle's upper bound " << upper << " by "
                                   << d.depth - upper;
  ASSERT_LE(d.depth - d.lower, 1e-9);
  // EPA's nearest face, a lower bound (up to EPA's rounding: seen 1.8e-12; on nearly parallel sides more).
  EXPECT_GE(d.depth, lower - lower_slack) << "below the oracle's lower bound " << lower << " by " << lower - d.depth;
  // Witnesses on the surfaces, the depth apart along the normal.
  EXPECT_LE(std::abs(point_distance(a, d.a)), 1e-9);
  EXPECT_LE(std::abs(point_distance(b, d.b)), 1e-9);
  EXPECT_NEAR((d.a - d.b - d.depth * d.normal).norm(), 0.0, 1e-11);
}

// One overlapping pair: the certified answer against the oracle, and distance() reporting it.
void check(const Shape& a, const Shape& b, Tally& t, double lower_slack = 1e-11) {
  const DistanceResult g = oracle_depth(a, b);
  if (!(g.distance < 0)) return;
  detail::Axial A, B;
  ASSERT_TRUE(detail::axial_of(a, A) && detail::axial_of(b, B));
  ++t.overlapping;
  detail::AxialDepth d;
  if (!detail::axial_depth(A, B, a, b, 1e-9, d)) return;
  check_certified(a, b, d, g, t, lower_slack);
  if (::testing::Test::HasFatalFailure()) return;
  // distance() answers with it where a capsule is in the pair (else with EPA, the same depth to
  // EPA's certificate; not where a side-contact closed form answers: iterations 0). A capsule's
  // pair is answered by its core's GJK while the core is outside the other shape (a GJK stalled
  // there was seen 2.6e-9 off, its witness 2.5e-9 inside), else asked the other way round.
  const DistanceResult r = distance(a, b);
  if (r.iterations > 0) {
    EXPECT_NEAR(r.distance, -d.depth, 1e-8);
  }
  EXPECT_NEAR(distance(b, a).distance, r.distance, 1e-8);
}

}  // namespace

TEST(AxialDepth, CertifiedDepthsAgreeWithAnIndependentDepthTo1e9) {
  Tally t;
  for_each_random_axial_pair(5150, 4500, 0.4, [&](const Shape& a, const Shape& b) { check(a, b, t); });
  if (HasFatalFailure()) return;
  std::printf("overlapping %d, certified %d (%.1f %%), oracle tight on %d; largest depth - oracle upper %.2e\n",
              t.overlapping, t.certified, 100.0 * t.certified / t.overlapping, t.tight, t.worst_above);
  EXPECT_GE(t.certified, 10000);
  // Measured 2026-12-14 (session 11): 65-66 % of random overlapping pairs certified.
  EXPECT_GT(t.certified, t.overlapping / 2);
  RecordProperty("certified", t.certified);
  RecordProperty("overlapping", t.overlapping);
}

// EPA at a 1e-2 gap on support.hpp's maps, from GJK's simplex: its normal (distance()'s start for
// the closed-form search of two cylinders, axial_depth_from); false when GJK finds them apart.
bool loose_epa_normal(const Shape& a, const Shape& b, Eigen::Vector3d& normal) {
  const auto sa = [&](const Eigen::Vector3d& d) { return support_world(a, d); };
  const auto sb = [&](const Eigen::Vector3d& d) { return support_world(b, d); };
  detail::Simplex s;
  const detail::ConvexResult r =
      detail::gjk(sa, sb, Eigen::Vector3d(a.pose.translation() - b.pose.translation()), 1e-9, 128, s);
  if (!r.intersecting) return false;
  normal = detail::epa(sa, sb, s, 1e-2, 1024).normal;
  return true;
}

TEST(AxialDepth, SearchFromALooseEpaNormalIsCertifiedTo1e9) {
  // The search from EPA's normal at a 1e-2 gap (distance()'s path for overlapping axial pairs
  // without a capsule, and for the capsule pairs the centres' start leaves uncertified): every
  // certified depth against the oracle as above, on the random pairs of every axial kind.
  Tally t;
  int witnessed = 0;
  for_each_random_axial_pair(5150, 3000, 0.4, [&](const Shape& a, const Shape& b) {
    const DistanceResult g = oracle_depth(a, b);
    Eigen::Vector3d n0;
    if (!(g.distance < 0) || !loose_epa_normal(a, b, n0)) return;
    detail::Axial A, B;
    ASSERT_TRUE(detail::axial_of(a, A) && detail::axial_of(b, B));
    ++t.overlapping;
    detail::AxialDepth d;
    const bool certified = detail::axial_depth_from(A, B, a, b, n0, 1e-9, d);
    witnessed += d.witnessed;
    if (certified) {
      check_certified(a, b, d, g, t, 1e-11);
    } else if (d.witnessed) {
      // Not certified by the balls: still an upper bound with its witnesses on the surfaces.
      EXPECT_NEAR(support_value(a, b, d.normal), d.depth, 1e-12);
      EXPECT_GE(d.depth, -g.distance - 1e-11);
      EXPECT_LE(std::abs(point_distance(a, d.a)), 1e-9);
      EXPECT_LE(std::abs(point_distance(b, d.b)), 1e-9);
    }
  });
  if (HasFatalFailure()) return;
  std::printf("from EPA's normal: overlapping %d, certified %d (%.1f %%), witnessed %d; largest depth - oracle upper %.2e\n",
              t.overlapping, t.certified, 100.0 * t.certified / t.overlapping, witnessed, t.worst_above);
  EXPECT_GE(t.overlapping, 5000);
  EXPECT_GT(t.certified, t.overlapping / 2);
  EXPECT_GT(witnessed, 0.95 * t.overlapping);
  RecordProperty("certified", t.certified);
  RecordProperty("overlapping", t.overlapping);
}

TEST(AxialDepth, NearDegenerateSidePairsAreCertifiedOrLeftToEpa) {
  // Nearly parallel sides a hair from a rim (side_pairs.hpp): certified answers within 1e-9 of
  // the oracle, the rest go to EPA (checked against the general solvers in test_depth_polish).
  std::mt19937 rng(4242);
  Tally t;
  for (int i = 0; i < 6000; ++i) {
    const Case c = i % 3 == 2 ? elliptical_side_case(rng, i % 2 == 0) : side_case(rng, i % 3 == 1);
    SCOPED_TRACE("case " + std::to_string(i));
    check(c.a, c.b, t, 1e-6);  // EPA is off by up to 6e-7 on such sides (docs/geometry.md)
    if (HasFatalFailure()) return;
  }
  std::printf("side cases: overlapping %d, certified %d, oracle tight on %d\n", t.overlapping, t.certified, t.tight);
  EXPECT_GT(t.certified, 0);
}

TEST(AxialDepth, TwoRimsAreNotCertifiedByTheBalls) {
  // Two cylinders (r 0.1, 0.4 long) whose rims cross 1 mm into each other: a's top rim at
  // (0.1, 0, 0.2), along Y there, and b's bottom rim along n x Y there, n = (1, 0, 1)/sqrt 2 (the
  // normal of both rims) within both normal cones (b's axis (n + Y)/sqrt 2). A rim has no ball
  // room, so the balls cannot certify the pair: it goes to EPA, and distance() gives the general
  // answer.
  const Shape a{Cylinder{0.1, 0.4}, Pose::Identity()};
  const Eigen::Vector3d n = Eigen::Vector3d(1, 0, 1).normalized(), y = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = (n + y).normalized(), radial = (y - n).normalized();
  const Eigen::Vector3d rim_b = Eigen::Vector3d(0.1, 0.0, 0.2) - 1e-3 * n;
  Pose p = Pose::Identity();
  p.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
  p.translation() = rim_b - 0.1 * radial + 0.2 * u;
  const Shape b{Cylinder{0.1, 0.4}, p};
  const DistanceResult g = distance(a, b, general());
  ASSERT_LT(g.distance, 0.0);
  detail::Axial A, B;
  ASSERT_TRUE(detail::axial_of(a, A) && detail::axial_of(b, B));
  detail::AxialDepth d;
  const bool certified = detail::axial_depth(A, B, a, b, 1e-9, d);
  std::printf("two rims: general %.9f along (%.3f %.3f %.3f), search %.9f (lower %.9f), certified %d\n", g.distance,
              g.normal.x(), g.normal.y(), g.normal.z(), -d.depth, -d.lower, certified);
  EXPECT_NEAR(g.normal.dot(n), 1.0, 1e-6);  // the rims' normal: a rim-rim contact
  EXPECT_FALSE(certified);
  EXPECT_NEAR(distance(a, b).distance, g.distance, 2e-9);
}

// support.hpp's support map of a shape, for GJK and EPA.
struct WorldMap {
  const Shape* s;
  Eigen::Vector3d operator()(const Eigen::Vector3d& d) const { return support_world(*s, d); }
};

// distance()'s path for two of cylinder and elliptical cylinder up to the caps, on support.hpp's
// maps, over the random axial pairs: for each overlapping one (the oracle's g, and GJK) EPA to
// 1e-2 (its polytope kept for epa_cover through the state) and the search from its normal; the
// pairs the balls do not certify go to uncertified(a, b, A, B, g, state, d), d the search's answer.
template <class F>
void for_each_uncertified_cylinder_pair(unsigned seed, int per_kind_pair, double extent, Tally& t, int& balls,
                                        F&& uncertified) {
  for_each_random_axial_pair(seed, per_kind_pair, extent, [&](const Shape& a, const Shape& b) {
    detail::Axial A, B;
    ASSERT_TRUE(detail::axial_of(a, A) && detail::axial_of(b, B));
    if (A.capsule || B.capsule) return;
    const DistanceResult g = oracle_depth(a, b);
    if (!(g.distance < 0)) return;
    const WorldMap sa{&a}, sb{&b};
    detail::Simplex s;
    const detail::ConvexResult r =
        detail::gjk(sa, sb, Eigen::Vector3d(a.pose.translation() - b.pose.translation()), 1e-9, 128, s);
    if (!r.intersecting) return;
    ++t.overlapping;
    detail::EpaState state;
    const detail::ConvexResult e = detail::epa(sa, sb, s, 1e-2, 1024, 0.0, &state);
    detail::AxialDepth d;
    if (detail::axial_depth_from(A, B, a, b, e.normal, 1e-9, d)) {
      ++balls;
      return;
    }
    uncertified(a, b, A, B, g, state, d);
  });
}

// The cover's claim, checked on the grown polytope at 8 random directions of every face's cone
// (random convex combinations of its corners): each direction is in the cap or its ray meets the
// face at least the depth less the tolerance from the origin.
void check_cover_faces(double depth, const Eigen::Vector3d& axis, double cos_cap, std::mt19937& rng) {
  const auto& poly = detail::EpaPolytope<WorldMap, WorldMap>::of_thread();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const detail::EpaFace& f : poly.faces) {
    if (!f.alive) continue;
    for (int k = 0; k < 8; ++k) {
      double w[3] = {u(rng), u(rng), u(rng)};
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (int j = 0; j < 3; ++j) x += w[j] * poly.verts[std::size_t(f.v[std::size_t(j)])].w;
      const Eigen::Vector3d n = x.normalized();
      if (n.dot(axis) >= cos_cap) continue;
      EXPECT_GE(f.d / f.n.dot(n), depth - 1e-9 - 1e-12) << "a direction outside the cap short of the depth";
    }
  }
}

// The search's depth d covered by EPA's polytope (epa_cover, at most 8 points) outside the cap
// (counted in covered, points), the cover's claim checked and the depth against the oracle g.
bool cover_and_check(const Shape& a, const Shape& b, const DistanceResult& g, detail::EpaState& state,
                     detail::AxialDepth& d, double cos_cap, std::mt19937& rng, Tally& t, int& covered, long& points) {
  const WorldMap sa{&a}, sb{&b};
  int added = 0;
  if (!detail::epa_cover(sa, sb, state, d.depth, 1e-9, d.normal, cos_cap, 8, added)) return false;
  ++covered;
  points += added;
  check_cover_faces(d.depth, d.normal, cos_cap, rng);
  d.lower = d.depth;  // the cover proves depth - 1e-9
  check_certified(a, b, d, g, t, 1e-11);
  return true;
}

// The certificate of a depth whose normal is at a flat end or a side (session 13): the lemma's
// cap of directions (witness_cap) and EPA's polytope, grown outside it (epa_cover), on two of
// cylinder and elliptical cylinder (distance()'s path after the balls). Every covered depth
// against the oracle as above; inside each cap the support value (support.hpp) of the lemma's
// piece of A - B is at least the depth less the tolerance (caps 1.1 times as wide fail it on 409
// of the 1 663 pairs, 2026-12-14: the lemma is tight on circles); a depth claimed 1e-4 deeper than the search's, with a cap of
// 1e-6 rad, is not covered.
TEST(AxialDepth, FlatEndOrSideCapWithEpasPolytopeCertifiesTo1e9) {
  Tally t;
  int balls = 0, capable = 0, covered = 0, rejected = 0;
  long points = 0;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  for_each_uncertified_cylinder_pair(5150, 3000, 0.4, t, balls, [&](const Shape& a, const Shape& b, const detail::Axial& A,
                                                                    const detail::Axial& B, const DistanceResult& g,
                                                                    detail::EpaState& state, detail::AxialDepth& d) {
    detail::CapPiece piece;
    const double cos_cap = d.witnessed ? detail::witness_cap(A, B, a, b, d, 1e-9, &piece) : -1.0;
    if (!(cos_cap > 0)) return;
    ++capable;
    // The lemma: no direction in the cap has a support value of the piece (support.hpp) below
    // the depth less the tolerance, so none of A - B either.
    const double cap = std::acos(cos_cap);
    const Eigen::Vector3d t1 = d.normal.unitOrthogonal(), t2 = d.normal.cross(t1);
    for (int k = 0; k < 32; ++k) {
      const double angle = cap * std::sqrt(std::uniform_real_distribution<double>(0.0, 1.0)(rng));
      Eigen::Vector2d u(gauss(rng), gauss(rng));
      u.normalize();
      const Eigen::Vector3d n = std::cos(angle) * d.normal + std::sin(angle) * (u.x() * t1 + u.y() * t2);
      const double h_piece = piece.in_a ? n.dot(piece.p - support_world(b, -n)) : n.dot(support_world(a, n) - piece.p);
      ASSERT_GE(h_piece, d.depth - 1e-9 - 1e-12) << "inside the cap at " << angle << " of " << cap << " rad";
    }
    if (!cover_and_check(a, b, g, state, d, cos_cap, rng, t, covered, points)) return;
    if (::testing::Test::HasFatalFailure()) return;
    rejected += !detail::epa_covers<WorldMap, WorldMap>(state, d.depth + 1e-4, 1e-9, d.normal, std::cos(1e-6));
    // distance() takes the same path (unless a side-contact closed form answers first).
    EXPECT_NEAR(distance(a, b).distance, -d.depth, 1e-9);
  });
  if (HasFatalFailure()) return;
  std::printf("two cylinders overlapping %d: the balls certify %d (%.1f %%), a cap at the normal %d, covered %d "
              "(%.1f %% of all, %.1f points added), together %.1f %%; largest depth - oracle upper %.2e\n",
              t.overlapping, balls, 100.0 * balls / t.overlapping, capable, covered, 100.0 * covered / t.overlapping,
              covered ? double(points) / covered : 0.0, 100.0 * (balls + covered) / t.overlapping, t.worst_above);
  EXPECT_GE(t.overlapping, 2000);
  EXPECT_GT(covered, capable / 2);
  EXPECT_EQ(rejected, covered);
  RecordProperty("covered", covered);
  RecordProperty("overlapping", t.overlapping);
}

// The curvature cap (session 14, axial_depth.hpp's curvature_cap: two cross-section ellipses
// through the witnesses, their difference's support function g <= h bounded below in a cap by
// its curvature) and EPA's polytope with the faces' own short caps (epa.hpp's face_certified), on
// two of cylinder and elliptical cylinder where the balls do not certify. Every covered depth
// against the oracle; inside each curvature cap the support value of the two ellipses'
// difference (support.hpp's maps of zero-length elliptical cylinders there, so not the lemma's
// formula), and so of A - B, at 32 random directions is at least the depth less the tolerance
// (over the whole sphere it is below on some pairs, the far side: the ellipses are a lower bound,
// not A - B; within three times the cap it was not below on any, 2026-12-15: the cap is
// conservative); a depth claimed 1e-4 deeper gets no cap.
TEST(AxialDepth, CurvatureCapWithEpasPolytopeCertifiesTo1e9) {
  Tally t;
  int balls = 0, capable = 0, covered = 0, rejected = 0, wider = 0;
  long points = 0;
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  for (const double extent : {0.4, 0.6})
    for_each_uncertified_cylinder_pair(5170, 3000, extent, t, balls, [&](const Shape& a, const Shape& b,
                                                                         const detail::Axial& A, const detail::Axial& B,
                                                                         const DistanceResult& g, detail::EpaState& state,
                                                                         detail::AxialDepth& d) {
      const double cos_cap = d.witnessed ? detail::curvature_cap(A, B, d, 1e-9) : -1.0;
      if (!(cos_cap > 0)) return;
      ++capable;
      // The ellipses: X's cross-section at its witness's height, as a zero-length elliptical cylinder.
      auto ellipse = [](const Shape& x, const detail::Axial& X, const Eigen::Vector3d& w) {
        Shape e{EllipticalCylinder{X.rx, X.ry, 0.0}, x.pose};
        e.pose.translation() = X.c + std::clamp(X.a.dot(w - X.c), -X.half, X.half) * X.a;
        return e;
      };
      const Shape ea = ellipse(a, A, d.a), eb = ellipse(b, B, d.b);
      const double cap = std::acos(cos_cap);
      const Eigen::Vector3d t1 = d.normal.unitOrthogonal(), t2 = d.normal.cross(t1);
      auto direction = [&](double width) {
        const double angle = width * std::sqrt(std::uniform_real_distribution<double>(0.0, 1.0)(rng));
        Eigen::Vector2d u(gauss(rng), gauss(rng));
        u.normalize();
        return Eigen::Vector3d(std::cos(angle) * d.normal + std::sin(angle) * (u.x() * t1 + u.y() * t2));
      };
      for (int k = 0; k < 32; ++k) {
        const Eigen::Vector3d n = direction(cap);
        ASSERT_GE(support_value(ea, eb, n), d.depth - 1e-9 - 1e-12) << "the ellipses inside the cap of " << cap;
        ASSERT_GE(support_value(a, b, n), d.depth - 1e-9 - 1e-12) << "inside the cap of " << cap;
      }
      for (int k = 0; k < 64; ++k)
        if (support_value(ea, eb, direction(M_PI)) < d.depth - 1e-9) {
          ++wider;
          break;
        }
      detail::AxialDepth deeper = d;
      deeper.depth += 1e-4;
      rejected += !(detail::curvature_cap(A, B, deeper, 1e-9) > 0);
      cover_and_check(a, b, g, state, d, cos_cap, rng, t, covered, points);
    });
  if (HasFatalFailure()) return;
  std::printf("two cylinders overlapping %d: the balls certify %d, a curvature cap %d (%d with a point below the depth "
              "somewhere on the sphere), covered %d (%.1f points added); largest depth - oracle upper %.2e\n",
              t.overlapping, balls, capable, wider, covered, covered ? double(points) / covered : 0.0, t.worst_above);
  EXPECT_GE(t.overlapping, 4000);
  EXPECT_GT(capable, 100);
  EXPECT_GT(covered, capable / 4);
  EXPECT_EQ(rejected, capable);
  EXPECT_GT(wider, 0);
  RecordProperty("covered", covered);
  RecordProperty("capable", capable);
}

// The side's kink cap (session 15, axial_depth.hpp's side_kink_cap: along great circles from the
// normal, h bounded below by sinusoids for the linear and end terms, a side's kink as its slope
// half |a·u| in every direction, and the cross-sections' curvature) and EPA's polytope, on two of
// cylinder and elliptical cylinder where the balls do not certify: the deep rim-side and
// side-side pairs that neither witness_cap nor curvature_cap certified. Every covered depth
// against the oracle; inside each cap the support value of A - B (support.hpp's maps, not the
// closed form the cap is proved on) at 48 directions (uniform, at the cap's edge, and along the
// axes' tangent directions, where the kink's bound is tight) is at least the depth less the
// tolerance; caps 3 times as wide are below it on some pairs (most pairs have no other minimum
// nearby, so a cap is only seen overstated where one is: dropping the gradient's share from the
// side's slope, or the off-diagonal curvature, failed 3 of 2 842 capped pairs of a 7 660-pair
// scratch sweep at 3 000 directions each, 2026-12-15); a depth claimed 1e-4 deeper gets no cap.
TEST(AxialDepth, SideKinkCapWithEpasPolytopeCertifiesTo1e9) {
  Tally t;
  int balls = 0, capable = 0, covered = 0, rejected = 0, wider = 0, others = 0;
  long points = 0;
  std::mt19937 rng(13);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const double extent : {0.3, 0.4, 0.6})
    for_each_uncertified_cylinder_pair(5190, 2000, extent, t, balls, [&](const Shape& a, const Shape& b,
                                                                         const detail::Axial& A, const detail::Axial& B,
                                                                         const DistanceResult& g, detail::EpaState& state,
                                                                         detail::AxialDepth& d) {
      const double cos_cap = d.witnessed ? detail::side_kink_cap(A, B, d, 1e-9) : -1.0;
      if (!(cos_cap > 0)) return;
      ++capable;
      others += detail::witness_cap(A, B, a, b, d, 1e-9) > 0 || detail::curvature_cap(A, B, d, 1e-9) > 0;
      const double cap = std::acos(cos_cap);
      const Eigen::Vector3d t1 = d.normal.unitOrthogonal(), t2 = d.normal.cross(t1);
      auto direction = [&](double angle, int k) {
        Eigen::Vector2d u(gauss(rng), gauss(rng));
        if (k % 3 == 0) {  // near the tangent direction of an axis, either way
          Eigen::Vector3d s = (k % 2 ? A.a : B.a) - (k % 2 ? A.a : B.a).dot(d.normal) * d.normal;
          if (s.norm() > 0.5) u = Eigen::Vector2d(s.dot(t1), s.dot(t2)) * (k % 4 < 2 ? 1.0 : -1.0) + 1e-3 * u;
        }
        u.normalize();
        return Eigen::Vector3d(std::cos(angle) * d.normal + std::sin(angle) * (u.x() * t1 + u.y() * t2));
      };
      for (int k = 0; k < 48; ++k) {
        const double angle = k < 16 ? cap * std::sqrt(uniform(rng)) : k < 32 ? cap * (1.0 - 1e-3 * uniform(rng)) : cap * uniform(rng);
        ASSERT_GE(support_value(a, b, direction(angle, k)), d.depth - 1e-9 - 1e-12) << "inside the cap of " << cap;
      }
      for (int k = 0; k < 256; ++k)
        if (support_value(a, b, direction(std::min(3.0 * cap, 0.5 * M_PI) * std::sqrt(uniform(rng)), k)) < d.depth - 1e-9) {
          ++wider;
          break;
        }
      detail::AxialDepth deeper = d;
      deeper.depth += 1e-4;
      rejected += !(detail::side_kink_cap(A, B, deeper, 1e-9) > 0);
      cover_and_check(a, b, g, state, d, cos_cap, rng, t, covered, points);
    });
  if (HasFatalFailure()) return;
  std::printf("two cylinders overlapping %d: the balls certify %d, a side kink cap %d (%d also with another cap, %d "
              "with a point below the depth within 3 times it), covered %d (%.1f points added); largest depth - "
              "oracle upper %.2e\n",
              t.overlapping, balls, capable, others, wider, covered, covered ? double(points) / covered : 0.0,
              t.worst_above);
  EXPECT_GE(t.overlapping, 4000);
  EXPECT_GT(capable, 1000);
  EXPECT_GT(covered, capable / 2);
  EXPECT_GT(capable - others, capable / 4);  // pairs no other cap certifies
  EXPECT_EQ(rejected, capable);
  EXPECT_GT(wider, 0);
  RecordProperty("covered", covered);
  RecordProperty("capable", capable);
}
