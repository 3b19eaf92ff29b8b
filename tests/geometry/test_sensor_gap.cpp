// The sensor gap: the deepest a half-space reaches into a shape with every sensor outside it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "posture/mesh_io.hpp"
#include "posture/sensor_gap.hpp"
#include "posture/support.hpp"

namespace posture {
namespace {

// A flat-ended cylinder whose only sensors are K evenly spaced points on each rim: the widest
// miss is a horizontal half-space midway between two rim sensors, r (1 − cos(π/K)).
TEST(SensorGap, RimSensorsMissTheArcBetweenThem) {
  for (int k : {6, 12, 40}) {
    Cylinder c;
    c.radius = 0.07;
    c.length = 0.3;
    SensorSet s;
    for (int i = 0; i < k; ++i)
      for (double z : {-0.15, 0.15}) {
        const double a = 2.0 * M_PI * i / k + 0.1;
        s.points.emplace_back(c.radius * std::cos(a), c.radius * std::sin(a), z);
      }
    const SensorGap g = sensor_gap(c, s);
    EXPECT_NEAR(g.gap, c.radius * (1.0 - std::cos(M_PI / k)), 1e-9) << k << " sensors a rim";
    EXPECT_LT(std::abs(g.direction.z()), 1e-4) << "the widest miss is sideways";
  }
}

// A convex polyhedron's sensors include its vertices, and its support is always a vertex.
TEST(SensorGap, ZeroWhenTheSensorsIncludeEveryVertex) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 40; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const ShapeGeometry hull = ConvexPolyhedron{convex_hull(pts)};
  EXPECT_LT(sensor_gap(hull, place_sensors(hull, 0.03)).gap, 1e-12);
}

// Against a dense brute force over directions, for the figure's head (an elliptical cylinder)
// at the planner's default spacing and others: never below it (the refinement only climbs) and
// not above the true maximum (the returned direction attains the value).
TEST(SensorGap, MatchesADenseSearchOverDirections) {
  EllipticalCylinder head;
  head.radius_x = 0.095;
  head.radius_y = 0.08;
  head.length = 0.2;
  const ShapeGeometry g = head;
  for (double spacing : {0.02, 0.03, 0.05}) {
    const SensorSet s = place_sensors(g, spacing);
    double dense = 0;
    const int n = 60000;
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z), a = i * 2.399963229728653;
      const Eigen::Vector3d d(r * std::cos(a), r * std::sin(a), z);
      double seen = -1e9;
      for (const auto& p : s.points) seen = std::max(seen, d.dot(p));
      dense = std::max(dense, d.dot(support_local(g, d)) - seen);
    }
    const SensorGap gap = sensor_gap(g, s);
    EXPECT_GE(gap.gap, dense - 1e-12) << "spacing " << spacing;
    double seen = -1e9;
    for (const auto& p : s.points) seen = std::max(seen, gap.direction.dot(p));
    EXPECT_NEAR(gap.direction.dot(support_local(g, gap.direction)) - seen, gap.gap, 1e-12) << "attained";
    EXPECT_NEAR(gap.direction.norm(), 1.0, 1e-12);
    EXPECT_LT(gap.gap, 0.2 * spacing) << "a gap of a sensor net, not of the shape";
  }
}

}  // namespace
}  // namespace posture
