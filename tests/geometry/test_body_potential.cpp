// The analytic body potential: max over a whole body shape of an obstacle's point potential.
// Analytic cases, a dense-sampling brute force over random overlapping pairs, and the gradient
// against finite differences of the maximum as the body moves.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "posture/body_potential.hpp"
#include "posture/distance.hpp"
#include "posture/potential.hpp"
#include "posture/proximity.hpp"
#include "posture/sensors.hpp"
#include "posture/support.hpp"
#include "random_shapes.hpp"

using namespace posture;
using namespace posture::test;

namespace {

// A rigid frame the analytic cases are placed in, so nothing is axis-aligned in the world.
const Pose kFrame = make_pose({0.3, -0.2, 1.1}, {0.4, -0.7, 1.9});

// Real root of z³ + p z + q = 0 with p > 0 (Cardano: the only one).
double cardano(double p, double q) {
  const double s = std::sqrt(q * q / 4 + p * p * p / 27);
  return std::cbrt(-q / 2 + s) + std::cbrt(-q / 2 - s);
}

// The result is a point of the body where the obstacle's potential equals the value.
void expect_achieved(const Shape& body, const Shape& obstacle, const BodyPotential& r) {
  EXPECT_LE(point_distance(body, r.point), 1e-9);
  EXPECT_NEAR(point_potential(obstacle, r.point).value, r.value, 1e-12);
  EXPECT_GE(r.upper_bound, r.value);
}

}  // namespace

TEST(BodyPotential, SphereCrossingTheTopOfABox) {
  // Box 2 x 2 x 0.2 (half height h = 0.1); sphere of radius r = 0.05 centred on the top face
  // (c = 0.1). In the sphere the top face is the nearest face along every ray from the box centre,
  // so P = (t² + z²)(h²/z² - 1) (t: distance from the box's vertical axis), increasing in t: the
  // maximum is on the sphere's surface, t² = r² - (z - c)², where dP/dz = 0 gives
  // c z³ + c h² z + (r² - c²) h² = 0.
  const double h = 0.1, r = 0.05, c = 0.1;
  const Shape box{Box{Eigen::Vector3d(2, 2, 2 * h)}, kFrame};
  const Shape sphere{Sphere{r}, kFrame * make_pose({0, 0, c}, {0, 0, 0})};
  const double z = cardano(h * h, (r * r - c * c) * h * h / c);
  ASSERT_GT(z, c - r);
  const double expected = (r * r - c * c + 2 * c * z) * (h * h / (z * z) - 1);
  const BodyPotential p = body_potential(sphere, box);
  EXPECT_NEAR(p.value, expected, 1e-9);
  EXPECT_GE(p.upper_bound, expected - 1e-12);
  EXPECT_LE(p.upper_bound - p.value, BodyPotentialRequest{}.tolerance);
  expect_achieved(sphere, box, p);
  // The deepest point of the sphere (z = c - r) is not where P is largest.
  EXPECT_GT(p.value, h * h - (c - r) * (c - r) + 1e-4);
}

TEST(BodyPotential, CapsuleCrossingACylinder) {
  const double R = 0.25;
  const Shape cyl{Cylinder{R, 1.0}, kFrame};
  auto capsule = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
    const Eigen::Vector3d mid = 0.5 * (a + b), ax = (b - a).normalized();
    Pose p = Pose::Identity();
    p.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ax).toRotationMatrix();
    p.translation() = mid;
    return Shape{Capsule{radius, (b - a).norm()}, kFrame * p};
  };
  // Across the cylinder, 0.15 from its axis: the nearest point is 0.1 from the axis.
  const Shape across = capsule({-0.5, 0.15, 0.2}, {0.5, 0.15, 0.2}, 0.05);
  BodyPotential p = body_potential(across, cyl);
  EXPECT_NEAR(p.value, R * R - 0.1 * 0.1, 1e-12);
  EXPECT_TRUE(p.point.isApprox(kFrame * Eigen::Vector3d(0, 0.1, 0.2), 1e-9));
  EXPECT_TRUE(p.gradient.isApprox(-2.0 * (kFrame.linear() * Eigen::Vector3d(0, 0.1, 0)), 1e-9));
  expect_achieved(across, cyl, p);
  // Through the axis: the axis is in the capsule, P = R².
  p = body_potential(capsule({-0.5, 0.03, 0.2}, {0.5, 0.03, 0.2}, 0.05), cyl);
  EXPECT_NEAR(p.value, R * R, 1e-12);
  // Tilted 45° out through the top cap (z = 0.5): it comes nearest to the axis past the cap, so
  // the maximum is on the cap plane, at x = 0.25 - 0.05·√2 (the tilted section's near edge).
  const Shape tilted = capsule({0.3, 0, 0.45}, {0, 0, 0.75}, 0.05);
  p = body_potential(tilted, cyl);
  const double rho = 0.25 - 0.05 * std::sqrt(2.0);
  EXPECT_NEAR(p.value, R * R - rho * rho, 2e-6);
  EXPECT_LE(p.value, R * R - rho * rho + 1e-12);
  EXPECT_GE(p.upper_bound, R * R - rho * rho - 1e-12);
  expect_achieved(tilted, cyl, p);
  // Wholly above the cap: no potential.
  EXPECT_EQ(body_potential(capsule({0.1, 0, 0.6}, {0.1, 0, 0.9}, 0.05), cyl).value, 0.0);
}

TEST(BodyPotential, EllipticalCylinderLyingInABox) {
  const double h = 0.1, a = 0.06, b = 0.03, half_length = 0.2, z0 = 0.09;
  const Shape box{Box{Eigen::Vector3d(2, 2, 2 * h)}, kFrame};
  // Lying along X, its short radius vertical, its lowest line 4 cm below the top face. Every
  // point of it is under the top face (|x| <= 0.2 < z / h), so P = (x² + y² + z²)(h²/z² - 1),
  // largest at the flat ends x = ±0.2 on the section's rim y² = a²(1 - (z - z0)²/b²): a 1-D
  // maximum over z, found here by a fine scan and golden-section refinement.
  Pose local = make_pose({0, 0, z0}, {0, M_PI / 2, 0});  // local Z along world X ...
  local.linear() = local.linear() * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Shape body{EllipticalCylinder{a, b, 2 * half_length}, kFrame * local};
  ASSERT_NEAR(point_distance(body, kFrame * Eigen::Vector3d(0, 0, z0 - b)), 0.0, 1e-12);  // short radius vertical
  auto f = [&](double z) {
    const double y2 = a * a * std::max(0.0, 1 - (z - z0) * (z - z0) / (b * b));
    return (half_length * half_length + y2 + z * z) * (h * h / (z * z) - 1);
  };
  double best_z = z0 - b;
  const double zmax = std::min(z0 + b, h);
  for (int k = 0; k <= 100000; ++k) {
    const double z = z0 - b + (zmax - (z0 - b)) * k / 100000.0;
    if (f(z) > f(best_z)) best_z = z;
  }
  double lo = std::max(z0 - b, best_z - 1e-5), hi = std::min(zmax, best_z + 1e-5);
  for (int it = 0; it < 100; ++it) {
    const double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618;
    (f(m1) < f(m2) ? lo : hi) = f(m1) < f(m2) ? m1 : m2;
  }
  const double expected = f(0.5 * (lo + hi));
  const BodyPotential p = body_potential(body, box);
  EXPECT_NEAR(p.value, expected, 1e-6);
  EXPECT_LE(p.value, expected + 1e-12);
  EXPECT_GE(p.upper_bound, expected - 1e-12);
  expect_achieved(body, box, p);
  EXPECT_NEAR(std::abs((kFrame.inverse() * p.point).x()), half_length, 1e-6);  // at a flat end
  // Moved to the box's centre: P has no maximum there, its supremum is the half-diagonal².
  const Shape centred{EllipticalCylinder{a, b, 2 * half_length}, kFrame * make_pose({0, 0, 0}, {0, M_PI / 2, 0})};
  EXPECT_NEAR(body_potential(centred, box).value, 1 + 1 + h * h, 1e-12);
}

TEST(BodyPotential, MeshObstacleIsDepthSquared) {
  // A box-shaped closed mesh 1 m wide; a sphere of radius 0.1 whose centre is 0.2 inside a face:
  // deepest point 0.3 below it.
  auto mesh = std::make_shared<TriangleMesh>();
  for (int k = 0; k < 8; ++k) mesh->vertices.emplace_back(k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5);
  mesh->triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                     {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  const Shape m{Mesh{mesh}, kFrame};
  const Shape ball{Sphere{0.1}, kFrame * make_pose({0, 0, 0.3}, {0, 0, 0})};
  const BodyPotential p = body_potential(ball, m);
  EXPECT_NEAR(p.value, 0.3 * 0.3, 1e-8);
  EXPECT_GE(p.upper_bound, 0.09);
  EXPECT_NEAR(point_potential(m, p.point).value, p.value, 1e-9);
}

TEST(BodyPotential, RandomPairsAgainstDenseSampling) {
  // Bound: the result is a point of the body (checked), so value <= exact max; the branch and
  // bound certifies exact max <= value + tolerance; every sample is a point of the body, so
  // sample max <= exact max. Hence value >= sample max - tolerance must hold for every pair.
  // Samples: surface sensors every 1.5 cm (the maximum is usually on the surface) and 400 uniform
  // points inside.
  const std::vector<Kind> bodies = {Kind::Sphere, Kind::Capsule, Kind::EllipticalCylinder, Kind::Cylinder, Kind::Box,
                                    Kind::Convex};
  const std::vector<Kind> obstacles = {Kind::Box, Kind::Cylinder, Kind::EllipticalCylinder, Kind::Convex,
                                       Kind::Sphere, Kind::Capsule};
  const BodyPotentialRequest req;
  std::mt19937 rng(20261213);
  int pairs = 0, supremum_cases = 0, max_evaluations = 0, capped_pairs = 0;
  long total_evaluations = 0;
  double worst_gap = 0.0;
  for (Kind ko : obstacles)
    for (Kind kb : bodies) {
      int n = 0;
      for (int attempt = 0; n < 30 && attempt < 2000; ++attempt) {
        const Shape obstacle = random_shape(rng, ko, 0.15);
        const Shape body = random_shape(rng, kb, 0.25);
        if (distance(body, obstacle).distance >= -1e-3) continue;
        ++n;
        ++pairs;
        const BodyPotential p = body_potential(body, obstacle, req);
        std::vector<Eigen::Vector3d> samples;
        transform_points(place_sensors(body.geometry, 0.015), body.pose, samples);
        const Aabb box = world_aabb(body);
        std::uniform_real_distribution<double> ux(box.min.x(), box.max.x()), uy(box.min.y(), box.max.y()),
            uz(box.min.z(), box.max.z());
        for (int k = 0, inside = 0; k < 20000 && inside < 400; ++k) {
          const Eigen::Vector3d x(ux(rng), uy(rng), uz(rng));
          if (point_distance(body, x) <= 0) {
            samples.push_back(x);
            ++inside;
          }
        }
        double brute = 0.0;
        for (const auto& x : samples) brute = std::max(brute, point_potential(obstacle, x).value);
        EXPECT_GE(p.value, brute - req.tolerance) << kind_name(kb) << " in " << kind_name(ko) << " #" << n;
        EXPECT_GE(p.upper_bound, brute - 1e-12);
        // Certified within the tolerance, unless the evaluation cap stopped the search (then the
        // bound still holds, checked above; allowed for at most 2 pairs of the 1080).
        const bool capped = p.evaluations >= req.max_evaluations;
        capped_pairs += capped;
        EXPECT_TRUE(capped || p.upper_bound - p.value <= req.tolerance * (1 + 1e-9))
            << kind_name(kb) << " in " << kind_name(ko);
        max_evaluations = std::max(max_evaluations, p.evaluations);
        total_evaluations += p.evaluations;
        worst_gap = std::max(worst_gap, brute - p.value);
        EXPECT_LE(point_distance(body, p.point), 1e-9);
        const double at = point_potential(obstacle, p.point).value;
        if (std::abs(at - p.value) > 1e-12) {  // the supremum case: the body holds the centre / axis
          ++supremum_cases;
          EXPECT_TRUE(ko == Kind::Box || ko == Kind::Convex || ko == Kind::EllipticalCylinder) << kind_name(ko);
          EXPECT_GE(p.value, at);
        }
      }
      EXPECT_EQ(n, 30) << kind_name(kb) << " in " << kind_name(ko) << ": not enough overlapping pairs";
    }
  EXPECT_GE(pairs, 1000);
  EXPECT_LE(capped_pairs, 2);
  RecordProperty("worst_sample_excess", std::to_string(worst_gap));
  RecordProperty("supremum_cases", std::to_string(supremum_cases));
  RecordProperty("capped_pairs", std::to_string(capped_pairs));
  RecordProperty("max_evaluations", std::to_string(max_evaluations));
  RecordProperty("mean_evaluations", std::to_string(double(total_evaluations) / pairs));
}

TEST(BodyPotential, GradientIsTheDerivativeOfTheMaximum) {
  // Moving the body by δ moves its maximiser with it: d(max)/dδ = grad P at the maximiser.
  BodyPotentialRequest req;
  req.tolerance = 1e-13;
  req.max_evaluations = 200000;
  struct Case {
    Shape body, obstacle;
  };
  const double h = 0.1;
  std::vector<Case> cases = {
      {Shape{Sphere{0.05}, kFrame * make_pose({0.02, 0.01, 0.1}, {0, 0, 0})}, Shape{Box{Eigen::Vector3d(2, 2, 2 * h)}, kFrame}},
      {Shape{Capsule{0.05, 1.0}, kFrame * make_pose({0, 0.15, 0.2}, {0, M_PI / 2, 0})}, Shape{Cylinder{0.25, 1.0}, kFrame}},
      {Shape{Sphere{0.06}, kFrame * make_pose({0.05, 0.02, 0.0}, {0, 0, 0})},
       Shape{EllipticalCylinder{0.12, 0.07, 1.0}, kFrame}},
      {Shape{Sphere{0.08}, kFrame * make_pose({0.2, 0.1, 0.3}, {0, 0, 0})}, Shape{Sphere{0.3}, kFrame}},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const BodyPotential p = body_potential(cases[i].body, cases[i].obstacle, req);
    ASSERT_GT(p.value, 0.0) << i;
    const double step = 1e-5;
    for (int k = 0; k < 3; ++k) {
      Shape plus = cases[i].body, minus = cases[i].body;
      plus.pose.translation()[k] += step;
      minus.pose.translation()[k] -= step;
      const double fd = (body_potential(plus, cases[i].obstacle, req).value -
                         body_potential(minus, cases[i].obstacle, req).value) / (2 * step);
      EXPECT_NEAR(p.gradient[k], fd, 1e-5 + 1e-4 * std::abs(fd)) << "case " << i << " axis " << k;
    }
  }
}

TEST(BodyPotential, AnalyticProximityUsesItWhenAsked) {
  // A forearm-like elliptical cylinder through the top of a table-like box: with
  // exact_body_potential the obstacle term is the body potential, its force at the maximiser.
  Scene scene;
  scene.floor_height.reset();
  scene.obstacles.push_back({"table", Shape{Box{Eigen::Vector3d(1.2, 0.7, 0.04)}, make_pose({0.2, 0, 0.7}, {0, 0, 0.1})}});
  const std::vector<Shape> arm = {Shape{EllipticalCylinder{0.05, 0.035, 0.28}, make_pose({0.1, 0.05, 0.73}, {0.3, 1.2, 0.4})}};
  ProximityOptions o;
  o.exact_body_potential = true;
  AnalyticProximity model(arm, {0}, {}, o);
  const ProximityReport& r = model.evaluate(arm, &scene);
  const BodyPotential expected = body_potential(arm[0], scene.obstacles[0].shape);
  ASSERT_GT(expected.value, 0.0);
  ASSERT_EQ(r.terms.size(), 1u);
  EXPECT_NEAR(r.terms[0].potential, expected.value, 1e-12);
  ASSERT_EQ(r.forces.size(), 1u);
  EXPECT_TRUE(r.forces[0].point.isApprox(expected.point, 1e-12));
  EXPECT_TRUE(r.forces[0].force.isApprox(-expected.gradient, 1e-12));
  // The witness-based term it replaces is never larger (the witness is a point of the arm).
  AnalyticProximity plain(arm, {0}, {}, ProximityOptions{});
  EXPECT_LE(plain.evaluate(arm, &scene).potential, expected.value + 1e-12);
}
