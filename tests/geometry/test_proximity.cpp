// The two ProximityModel methods: same definitions, sensor converges to analytic as the spacing
// shrinks, forces are -dP/dx (finite differences through rigid motion of the part).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "posture/distance.hpp"
#include "posture/potential.hpp"
#include "posture/proximity.hpp"
#include "posture/scene.hpp"
#include "posture/sensors.hpp"
#include "test_meshes.hpp"

using namespace posture;

namespace {
Scene beam_scene() {
  Scene s;
  s.floor_height = 0.0;
  s.obstacles.push_back({"beam", Shape{Cylinder{0.1, 2.0}, pose_from_axis({0, -1, 1.5}, {0, 1, 1.5}, {0, 0, 1})}});
  s.obstacles.push_back({"ball", Shape{Sphere{0.2}, make_pose({1.0, 0, 1.0})}});
  return s;
}
// Two "segments": an elliptical cylinder forearm poking up into the beam, a capsule hand 1 cm from the ball.
std::vector<Shape> parts(double lift) {
  return {Shape{EllipticalCylinder{0.05, 0.03, 0.3}, make_pose({0.02, 0.0, 1.28 + lift})},
          Shape{Capsule{0.04, 0.1}, make_pose({0.70, 0.0, 1.0}, {0, M_PI / 2, 0})},
          Shape{Sphere{0.05}, make_pose({0.02, 0.0, 1.07 + lift})}};
}
}  // namespace

TEST(Proximity, AnalyticTermsAreExactDistancesAndPotentials) {
  const Scene scene = beam_scene();
  AnalyticProximity model(parts(0.0), {0, 1, 2}, {{0, 2}});
  const ProximityReport& r = model.evaluate(parts(0.0), &scene);
  // Forearm top at 1.43, beam bottom at 1.4: 3 cm deep; the deepest point of the top cap is on
  // the beam's centre plane side: P = 0.1² - (1.5 - 1.43)².
  bool found = false;
  for (const auto& t : r.terms)
    if (t.kind == ProximityTerm::Kind::Obstacle && t.shape == 0 && t.other == 0) {
      found = true;
      EXPECT_NEAR(t.distance, -0.03, 1e-6);
      EXPECT_NEAR(t.potential, 0.01 - 0.07 * 0.07, 1e-6);
    }
  EXPECT_TRUE(found);
  EXPECT_GT(r.potential, 0.0);
  EXPECT_NEAR(r.min_distance, -0.03, 1e-6);
  for (const auto& t : r.terms) EXPECT_FALSE(t.kind == ProximityTerm::Kind::Part && (t.shape == 0 && t.other == 2));
  // Lowered by 5 cm: no potential left.
  EXPECT_EQ(model.evaluate(parts(-0.05), &scene).potential, 0.0);
}

TEST(Proximity, SensorConvergesToAnalytic) {
  const Scene scene = beam_scene();
  AnalyticProximity exact(parts(0.0), {0, 1, 2}, {{0, 2}});
  const double pe = exact.evaluate(parts(0.0), &scene).shape_potential[0];
  double prev_err = 1e9;
  for (double spacing : {0.04, 0.02, 0.01, 0.005}) {
    SensorProximity sensors(parts(0.0), {0, 1, 2}, {{0, 2}}, spacing);
    const ProximityReport& r = sensors.evaluate(parts(0.0), &scene);
    const double err = std::abs(r.shape_potential[0] - pe);
    EXPECT_LE(r.shape_potential[0], pe + 1e-12);  // sensors are points of the part: never more
    EXPECT_LE(err, prev_err + 1e-6);
    prev_err = err;
  }
  EXPECT_LT(prev_err, 0.05 * pe);
}

TEST(Proximity, ForcesAreMinusTheGradientOfTheTotal) {
  const Scene scene = beam_scene();
  for (const char* method : {"analytic", "sensor"}) {
    auto model = make_proximity_model(method, 0.01, parts(0.0), {0, 1, 2}, {{0, 2}});
    const ProximityReport r = model->evaluate(parts(0.0), &scene);
    ASSERT_GT(r.potential, 0.0);
    // Translate part 0 by h along each axis: dP ≈ -sum(force) · dx for its forces.
    Eigen::Vector3d f0 = Eigen::Vector3d::Zero();
    for (const auto& f : r.forces)
      if (f.shape == 0) f0 += f.force;
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-6;
      auto moved = parts(0.0);
      moved[0].pose.translation()[a] += h;
      const double pp = model->evaluate(moved, &scene).shape_potential[0];
      moved[0].pose.translation()[a] -= 2 * h;
      const double pm = model->evaluate(moved, &scene).shape_potential[0];
      EXPECT_NEAR((pp - pm) / (2 * h), -f0[a], 1e-4) << method << " axis " << a;
    }
  }
}

TEST(Proximity, PartPairsUseSensorSetsOrExactDistance) {
  // Two spheres 3 cm apart (surface to surface) with a 5 cm pair margin.
  std::vector<Shape> two{Shape{Sphere{0.1}, make_pose({0, 0, 0})}, Shape{Sphere{0.1}, make_pose({0.23, 0, 0})}};
  ProximityOptions opt;
  opt.pair_margin = 0.05;
  AnalyticProximity a(two, {0, 1}, {}, opt);
  const ProximityReport& ra = a.evaluate(two, nullptr);
  ASSERT_EQ(ra.terms.size(), 1u);
  EXPECT_NEAR(ra.terms[0].distance, 0.03, 1e-12);
  EXPECT_NEAR(ra.potential, 0.02 * 0.02, 1e-12);
  SensorProximity s(two, {0, 1}, {}, 0.005, opt);
  const ProximityReport& rs = s.evaluate(two, nullptr);
  ASSERT_EQ(rs.terms.size(), 1u);
  EXPECT_GE(rs.terms[0].distance, 0.03 - 1e-12);
  EXPECT_LT(rs.terms[0].distance, 0.03 + 0.005);
  // Excluded group pair: nothing measured.
  AnalyticProximity ex(two, {0, 1}, {{1, 0}}, opt);
  EXPECT_TRUE(ex.evaluate(two, nullptr).terms.empty());
}

TEST(Proximity, SensorPartDistanceEqualsBruteForceOverSensorSets) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Shape> two{Shape{EllipticalCylinder{0.05, 0.03, 0.3}, make_pose({u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)})},
                           Shape{Box{Eigen::Vector3d(0.1, 0.2, 0.05)}, make_pose({u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)})}};
    ProximityOptions opt;
    opt.horizon = 10.0;
    SensorProximity s(two, {0, 1}, {}, 0.01, opt);
    const ProximityReport& r = s.evaluate(two, nullptr);
    ASSERT_EQ(r.terms.size(), 1u);
    std::vector<Eigen::Vector3d> a, b;
    transform_points(s.sensors(0), two[0].pose, a);
    transform_points(s.sensors(1), two[1].pose, b);
    EXPECT_NEAR(r.terms[0].distance, min_distance_brute_force(a, b, nullptr, nullptr), 1e-12);
  }
}

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}
// Capsules and an elliptical cylinder scattered over the chair of Figs. 9-11 (seat, back, legs)
// and under its beam, some deep in the chair, some beyond the 5 cm horizon but within it by their
// boxes.
std::vector<Shape> scattered(std::mt19937& rng) {
  std::uniform_real_distribution<double> x(-0.35, 0.75), y(-0.35, 0.35), z(0.0, 1.65), a(-3.1, 3.1);
  std::vector<Shape> out;
  for (int k = 0; k < 12; ++k)
    out.push_back(Shape{Capsule{0.03 + 0.01 * (k % 3), 0.25}, make_pose({x(rng), y(rng), z(rng)}, {a(rng), a(rng), a(rng)})});
  out.push_back(Shape{EllipticalCylinder{0.06, 0.04, 0.3}, make_pose({x(rng), y(rng), z(rng)}, {a(rng), a(rng), a(rng)})});
  return out;
}
}  // namespace

// Session 16: the sensors' obstacle term skips the sensors whose distance a measured neighbour
// bounds (1-Lipschitz) above both the best so far and 0; the term is the one of every sensor
// measured, bit for bit: the chair mesh (closed, depth signed) and the beam (elliptical cylinder).
TEST(Proximity, SensorObstacleTermIsThatOfEverySensorMeasured) {
  const Scene scene = load_scene(POSTURE_DATA_DIR "/scenes/chair_low_beam.json");
  std::mt19937 rng(16);
  int terms = 0, inside = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const std::vector<Shape> shapes = scattered(rng);
    std::vector<int> groups(shapes.size());
    for (std::size_t i = 0; i < groups.size(); ++i) groups[i] = int(i);
    ProximityOptions opt;
    opt.self_collision = false;
    opt.horizon = 0.05;
    SensorProximity model(shapes, groups, {}, 0.02, opt);
    const ProximityReport& r = model.evaluate(shapes, &scene);
    for (const ProximityTerm& t : r.terms) {
      if (t.kind != ProximityTerm::Kind::Obstacle) continue;
      const Shape& o = scene.obstacles[std::size_t(t.other)].shape;
      std::vector<Eigen::Vector3d> pts;
      transform_points(model.sensors(t.shape), shapes[std::size_t(t.shape)].pose, pts);
      double best_p = 0.0, best_d = 1e300;
      Eigen::Vector3d point = Eigen::Vector3d::Zero(), other = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& p : pts) {  // every sensor, as before session 16
        Eigen::Vector3d q;
        const double d = point_distance(o, p, &q);
        if (d < best_d) {
          best_d = d;
          if (best_p == 0.0) {
            point = p;
            other = q;
          }
        }
        if (d < 0) {
          const PotentialValue pv = point_potential(o, p);
          if (pv.value > best_p) {
            best_p = pv.value;
            point = p;
            other = q;
          }
        }
      }
      ++terms;
      if (best_p > 0) ++inside;
      EXPECT_TRUE(same_bits(t.distance, best_d)) << trial << " shape " << t.shape << ": " << t.distance << " vs " << best_d;
      EXPECT_TRUE(same_bits(t.potential, best_p)) << trial << " shape " << t.shape;
      EXPECT_TRUE(same_bits(t.point, point) && same_bits(t.other_point, other)) << trial << " shape " << t.shape;
    }
  }
  EXPECT_GT(terms, 60);   // the comparison is not of empty reports
  EXPECT_GT(inside, 10);  // and covers sensors inside the chair and the beam
}

// Session 16: a pair measured beyond the horizon gives no term (its distance lowers no minimum,
// capped at the horizon, and it carries no potential), so the fast path measures a pair certified
// beyond it no further (stop_above for convex pairs; the mesh's triangle boxes and inside test for
// the chair): its terms are the straightforward measure's (full_recompute) to the bit, and
// pairs that the boxes pass and the distances drop are met.
namespace {
struct HorizonCounts {
  std::size_t calls = 0, kept = 0, kept_mesh = 0, inside_mesh = 0;
};
// evaluate() of the fast path against full_recompute's, to the bit; counts what was compared.
void compare_beyond_the_horizon(const Scene& scene, const std::vector<Shape>& shapes, HorizonCounts& n, int trial) {
  std::vector<int> groups(shapes.size());
  for (std::size_t i = 0; i < groups.size(); ++i) groups[i] = int(i);
  ProximityOptions opt;
  opt.horizon = 0.05;
  opt.pair_margin = 0.003;
  opt.mesh_depth = true;
  ProximityOptions ref = opt;
  ref.full_recompute = true;
  AnalyticProximity fast(shapes, groups, {}, opt), slow(shapes, groups, {}, ref);
  fast.set_static_scene(&scene);
  const ProximityReport a = fast.evaluate(shapes, &scene);
  const ProximityReport& b = slow.evaluate(shapes, &scene);
  EXPECT_EQ(a.narrow_phase_calls, b.narrow_phase_calls);
  EXPECT_TRUE(same_bits(a.potential, b.potential) && same_bits(a.min_distance, b.min_distance)) << trial;
  ASSERT_EQ(a.terms.size(), b.terms.size()) << trial;
  for (std::size_t k = 0; k < a.terms.size(); ++k) {
    const ProximityTerm &x = a.terms[k], &y = b.terms[k];
    EXPECT_TRUE(x.kind == y.kind && x.shape == y.shape && x.other == y.other && same_bits(x.distance, y.distance) &&
                same_bits(x.potential, y.potential) && same_bits(x.point, y.point) && same_bits(x.other_point, y.other_point))
        << trial << " term " << k;
    EXPECT_LE(x.distance, opt.horizon);
    if (x.kind == ProximityTerm::Kind::Obstacle && std::holds_alternative<Mesh>(scene.obstacles[std::size_t(x.other)].shape.geometry)) {
      ++n.kept_mesh;
      if (x.distance < -opt.horizon) ++n.inside_mesh;
    }
  }
  ASSERT_EQ(a.forces.size(), b.forces.size());
  for (std::size_t k = 0; k < a.forces.size(); ++k) EXPECT_TRUE(same_bits(a.forces[k].force, b.forces[k].force));
  n.calls += a.narrow_phase_calls;
  for (const ProximityTerm& t : a.terms) n.kept += t.kind != ProximityTerm::Kind::Floor;
}
}  // namespace

// Session 16: a pair measured beyond the horizon gives no term (its distance lowers no minimum,
// capped at the horizon, and it carries no potential), so the fast path measures a pair certified
// beyond it no further (stop_above for convex pairs; a mesh's triangle boxes and inside test):
// its terms are the straightforward measure's (full_recompute) to the bit. The chair of Figs.
// 9-11 and its beam, and a closed 1 m box mesh (turned) with capsules deep inside it (their
// boxes far from every triangle, their depth negative: not beyond), near its walls and outside.
TEST(Proximity, PairsBeyondTheHorizonGiveNoTermAsInTheFullMeasure) {
  const Scene chair = load_scene(POSTURE_DATA_DIR "/scenes/chair_low_beam.json");
  Scene box;
  box.obstacles.push_back({"box", Shape{Mesh{test::box_mesh(Eigen::Vector3d(1.0, 1.0, 1.0))}, make_pose({0.2, -0.1, 0.8}, {0.3, 0.2, 0.5})}});
  std::mt19937 rng(61);
  HorizonCounts chair_n, box_n;
  for (int trial = 0; trial < 60; ++trial) compare_beyond_the_horizon(chair, scattered(rng), chair_n, trial);
  std::uniform_real_distribution<double> u(-0.85, 0.85), a(-3.1, 3.1);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Shape> shapes;
    for (int k = 0; k < 10; ++k)
      shapes.push_back(Shape{Capsule{0.04, 0.2}, box.obstacles[0].shape.pose * make_pose({u(rng), u(rng), u(rng)}, {a(rng), a(rng), a(rng)})});
    compare_beyond_the_horizon(box, shapes, box_n, 100 + trial);
  }
  EXPECT_GT(chair_n.kept_mesh, 20u);               // chair pairs within the horizon are still measured
  EXPECT_GT(chair_n.calls, chair_n.kept + 100);    // and many pairs the boxes pass are beyond it
  EXPECT_GT(box_n.inside_mesh, 20u);               // shapes wholly inside the box mesh keep their depth
  EXPECT_GT(box_n.calls, box_n.kept + 50);
}
