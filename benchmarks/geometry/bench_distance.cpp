// Narrow phase per pair type, a whole-figure-like check (60 shapes, self + 10 obstacles), and the
// sensor vs analytic proximity models; FCL on the same pairs where it has the types.
#include <benchmark/benchmark.h>

#include <random>

#include "posture/body_potential.hpp"
#include "posture/collision_set.hpp"
#include "posture/distance.hpp"
#include "posture/figure.hpp"
#include "posture/kinematics.hpp"
#include "posture/mesh_io.hpp"
#include "posture/proximity.hpp"
#include "posture/scene.hpp"
// The same random shapes as the distance tests (one distribution for the oracle and the timing).
#include "../../tests/geometry/random_shapes.hpp"
// The switch of the EPA-free depth path, for its A/B in one binary.
#include "../../geometry/src/axial_depth.hpp"

#ifdef POSTURE_WITH_FCL
#include "posture/fcl_geometry.hpp"
#endif

using namespace posture;

namespace {

enum Kind { kSphere, kCylinder, kEllipse, kCapsule, kBox, kConvex };  // the order of test::Kind
const char* kNames[] = {"sphere", "cylinder", "elliptical_cylinder", "capsule", "box", "convex"};

// 256 random pairs of the two kinds (mixed separated / penetrating), fixed seed, drawn like the tests'.
std::vector<std::pair<Shape, Shape>> pairs(Kind a, Kind b) {
  std::mt19937 rng(42 + 7 * a + b);
  std::vector<std::pair<Shape, Shape>> out;
  for (int i = 0; i < 256; ++i) {
    Shape sa = test::random_shape(rng, test::Kind(a), 0.6);
    Shape sb = test::random_shape(rng, test::Kind(b), 0.6);
    out.push_back({std::move(sa), std::move(sb)});
  }
  return out;
}

// Counters: the mean GJK + EPA iterations per pair (0 for a closed form) and the share of pairs a
// closed form answered.
void pair_loop(benchmark::State& state, const DistanceRequest& req) {
  const auto ps = pairs(Kind(state.range(0)), Kind(state.range(1)));
  std::size_t i = 0;
  long iterations = 0, closed = 0;
  for (auto _ : state) {
    const auto& p = ps[i++ & 255];
    const DistanceResult r = distance(p.first, p.second, req);
    iterations += r.iterations;
    closed += r.iterations == 0;
    benchmark::DoNotOptimize(r.distance);
  }
  state.counters["iterations"] = benchmark::Counter(double(iterations), benchmark::Counter::kAvgIterations);
  state.counters["closed"] = benchmark::Counter(double(closed), benchmark::Counter::kAvgIterations);
  state.SetLabel(std::string(kNames[state.range(0)]) + "-" + kNames[state.range(1)]);
}

void BM_Pair(benchmark::State& state) { pair_loop(state, DistanceRequest{}); }
BENCHMARK(BM_Pair)->ArgsProduct({{kSphere, kCylinder, kEllipse, kCapsule, kBox, kConvex}, {kSphere, kCylinder, kEllipse, kCapsule, kBox, kConvex}});

// The same pairs without the closed forms of capsule_sandwich (GJK/EPA for every cylinder pair):
// the A/B of the fast path in one run.
void BM_PairGeneral(benchmark::State& state) {
  DistanceRequest req;
  req.closed_forms = false;
  pair_loop(state, req);
}
BENCHMARK(BM_PairGeneral)->Args({kCylinder, kCylinder})->Args({kEllipse, kEllipse})->Args({kEllipse, kCylinder})->Args({kCylinder, kCapsule})->Args({kCapsule, kCylinder});

// The same pairs with overlapping axial pairs measured by EPA only (axial_depth.hpp off): the
// A/B of the EPA-free depth path in one run.
void BM_PairDepthEpa(benchmark::State& state) {
  detail::ScopedEpaDepth epa;
  pair_loop(state, DistanceRequest{});
}
BENCHMARK(BM_PairDepthEpa)->Args({kCylinder, kCapsule})->Args({kCapsule, kCylinder})->Args({kEllipse, kCapsule})
    ->Args({kCapsule, kEllipse})->Args({kCylinder, kCylinder});

// Overlapping pairs only (from the BM_Pair sets and 4 more sets of 256 of the same kinds), third
// argument 1: the EPA-free depth path on (the default), 0: EPA only. Counter `certified`: the share
// of the pairs axial_depth certifies (the rest go to EPA either way).
void BM_PairOverlapping(benchmark::State& state) {
  std::vector<std::pair<Shape, Shape>> ps;
  for (int set = 0; set < 5; ++set) {
    std::mt19937 rng(42 + 7 * state.range(0) + state.range(1) + 1000 * set);
    for (int i = 0; i < 256; ++i) {
      Shape sa = test::random_shape(rng, test::Kind(state.range(0)), 0.6);
      Shape sb = test::random_shape(rng, test::Kind(state.range(1)), 0.6);
      if (distance(sa, sb).distance < 0) ps.push_back({std::move(sa), std::move(sb)});
    }
  }
  long certified = 0;
  for (const auto& p : ps) {
    detail::Axial A, B;
    detail::AxialDepth d;
    certified += detail::axial_of(p.first, A) && detail::axial_of(p.second, B) &&
                 detail::axial_depth(A, B, p.first, p.second, 1e-9, d);
  }
  const bool on = state.range(2) != 0;
  detail::ScopedEpaDepth epa;
  detail::axial_depth_enabled() = on;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = ps[i++ % ps.size()];
    benchmark::DoNotOptimize(distance(p.first, p.second).distance);
  }
  state.counters["certified"] = double(certified) / double(ps.size());
  state.SetLabel(std::string(kNames[state.range(0)]) + "-" + kNames[state.range(1)] + (on ? " axial depth" : " EPA") +
                 ", " + std::to_string(ps.size()) + " pairs");
}
// (distance() takes the path only where a capsule is in the pair: the cylinder rows are the same
// EPA path with and without it, a control; the elliptical rows, since session 15, the overlapping
// pairs of the other BM_Pair mixes.)
BENCHMARK(BM_PairOverlapping)->ArgsProduct({{kCylinder, kEllipse}, {kCapsule}, {1, 0}})
    ->ArgsProduct({{kCapsule}, {kCylinder, kEllipse}, {1, 0}})->Args({kCylinder, kCylinder, 1})
    ->Args({kCylinder, kCylinder, 0})->Args({kEllipse, kEllipse, 1})->Args({kEllipse, kCylinder, 1})
    ->Args({kCylinder, kEllipse, 1});

// Separated pairs only (the common case in a planner frame).
void BM_PairSeparated(benchmark::State& state) {
  auto all = pairs(Kind(state.range(0)), Kind(state.range(1)));
  std::vector<std::pair<Shape, Shape>> ps;
  for (auto& p : all) {
    p.second.pose.translation() += Eigen::Vector3d(1.5, 0, 0);
    if (distance(p.first, p.second).distance > 0) ps.push_back(p);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = ps[i++ % ps.size()];
    benchmark::DoNotOptimize(distance(p.first, p.second).distance);
  }
  state.SetLabel(std::string(kNames[state.range(0)]) + "-" + kNames[state.range(1)]);
}
BENCHMARK(BM_PairSeparated)->Args({kCapsule, kCapsule})->Args({kCylinder, kCylinder})->Args({kEllipse, kEllipse})
    ->Args({kEllipse, kBox})->Args({kBox, kBox})->Args({kConvex, kConvex});

// Analytic body potential (max of the obstacle's potential over the body) of an elliptical
// cylinder limb in each obstacle type, over the overlapping random pairs (certified 1e-5 m²).
void BM_BodyPotential(benchmark::State& state) {
  std::vector<std::pair<Shape, Shape>> ps;
  for (auto& p : pairs(Kind(state.range(0)), Kind(state.range(1))))
    if (distance(p.first, p.second).distance < 0) ps.push_back(p);
  std::size_t i = 0;
  long evaluations = 0;
  for (auto _ : state) {
    const auto& p = ps[i++ % ps.size()];
    const BodyPotential b = body_potential(p.first, p.second);
    evaluations += b.evaluations;
    benchmark::DoNotOptimize(b.value);
  }
  state.counters["evaluations"] = benchmark::Counter(double(evaluations), benchmark::Counter::kAvgIterations);
  state.SetLabel(std::string(kNames[state.range(0)]) + " in " + kNames[state.range(1)] + ", " +
                 std::to_string(ps.size()) + " pairs");
}
BENCHMARK(BM_BodyPotential)->ArgsProduct({{kEllipse, kCapsule}, {kSphere, kCylinder, kEllipse, kCapsule, kBox, kConvex}})
    ->Unit(benchmark::kMicrosecond);

#ifdef POSTURE_WITH_FCL
void BM_FclPairSeparated(benchmark::State& state) {
  auto all = pairs(Kind(state.range(0)), Kind(state.range(1)));
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> oa, ob;
  for (auto& p : all) {
    p.second.pose.translation() += Eigen::Vector3d(1.5, 0, 0);
    if (distance(p.first, p.second).distance <= 0) continue;
    oa.push_back(std::make_unique<fcl::CollisionObjectd>(to_fcl(p.first.geometry), p.first.pose));
    ob.push_back(std::make_unique<fcl::CollisionObjectd>(to_fcl(p.second.geometry), p.second.pose));
  }
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  req.gjk_solver_type = fcl::GST_INDEP;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % oa.size();
    fcl::DistanceResultd res;
    fcl::distance(oa[k].get(), ob[k].get(), req, res);
    benchmark::DoNotOptimize(res.min_distance);
  }
  state.SetLabel(std::string("fcl ") + kNames[state.range(0)] + "-" + kNames[state.range(1)]);
}
BENCHMARK(BM_FclPairSeparated)->Args({kCapsule, kCapsule})->Args({kCylinder, kCylinder})->Args({kBox, kBox})->Args({kConvex, kConvex});
#endif

// A thigh-sized capsule (r 6 cm, 30 cm long, lying along X) over the shipped chair's seat (top at
// 0.45 m, 4 cm thick), its axis at the height given in mm: 530 is 2 cm above the seat, 490 is 2 cm
// into it (penetration depth by branch and bound), 430 lies through the slab.
void BM_ChairCapsule(benchmark::State& state) {
  const Shape chair{Mesh{load_mesh(std::string(POSTURE_DATA_DIR) + "/meshes/chair.obj")}, Pose::Identity()};
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(0.03, 0.02, state.range(0) / 1000.0);
  const Shape thigh{Capsule{0.06, 0.3}, p};
  DistanceRequest req;
  req.mesh_depth = true;
  req.depth_allowance = state.range(1) / 1000.0;  // mm; 0: the full depth
  DistanceResult r;
  for (auto _ : state) {
    r = distance(chair, thigh, req);
    benchmark::DoNotOptimize(r.distance);
  }
  state.counters["distance"] = r.distance;
  state.counters["evaluations"] = r.iterations;
  state.counters["within"] = r.within_allowance;
}
// Second argument: a depth allowance in mm (the planner's seated support, 25 mm): the bounded
// query of an allowed touch, 2 cm into the seat (within) and through it (deeper: measured in full).
BENCHMARK(BM_ChairCapsule)->Args({530, 0})->Args({490, 0})->Args({430, 0})->Args({490, 25})->Args({430, 25})
    ->Unit(benchmark::kMicrosecond);

// The shipped human figure standing (neutral pose) in the 10-obstacle scene: its world shapes,
// one group per segment, parent-child and allowed contacts excluded.
struct Body {
  std::vector<Shape> shapes;
  std::vector<int> groups;
  std::vector<std::pair<int, int>> excluded;
};
Body body() {
  const Figure figure = load_figure(std::string(POSTURE_DATA_DIR) + "/figures/human.json");
  KinematicsData data(figure);
  forward_kinematics(figure, data, figure.neutral());
  const WorldShapes ws = world_shapes(figure, data);
  Body b{ws.shapes, ws.segment, {}};
  for (int i = 0; i < figure.segment_count(); ++i)
    for (int k = i + 1; k < figure.segment_count(); ++k)
      if (figure.contact_allowed(i, k)) b.excluded.emplace_back(i, k);
  return b;
}

void BM_WholeFigureAnalytic(benchmark::State& state) {
  const Scene scene = load_scene(std::string(POSTURE_DATA_DIR) + "/scenes/bench_10.json");
  Body b = body();
  CollisionSet set(b.shapes, b.groups, b.excluded);
  std::size_t calls = 0;
  for (auto _ : state) {
    set.update(b.shapes);
    benchmark::DoNotOptimize(set.min_clearance(&scene, 0.05, state.range(0) != 0));
    calls = set.narrow_phase_calls();
  }
  state.counters["narrow_phase_calls"] = double(calls);
  state.counters["shapes"] = double(b.shapes.size());
  state.SetLabel(state.range(0) ? "with floor" : "without floor");
}
// With the floor, the feet standing on it give clearance 0 at once; without, the self and
// obstacle pairs decide.
BENCHMARK(BM_WholeFigureAnalytic)->Arg(1)->Arg(0);

void BM_WholeFigureInCollision(benchmark::State& state) {
  const Scene scene = load_scene(std::string(POSTURE_DATA_DIR) + "/scenes/bench_10.json");
  Body b = body();
  CollisionSet set(b.shapes, b.groups, b.excluded);
  for (auto _ : state) {
    set.update(b.shapes);
    benchmark::DoNotOptimize(set.in_collision(&scene));
  }
}
BENCHMARK(BM_WholeFigureInCollision);

void BM_Proximity(benchmark::State& state) {
  const Scene scene = load_scene(std::string(POSTURE_DATA_DIR) + "/scenes/bench_10.json");
  Body b = body();
  const double spacing = state.range(0) / 1000.0;
  auto model = spacing > 0 ? make_proximity_model("sensor", spacing, b.shapes, b.groups, b.excluded)
                           : make_proximity_model("analytic", 0, b.shapes, b.groups, b.excluded);
  ProximityOptions opt = model->options();
  double pot = 0;
  for (auto _ : state) pot = model->evaluate(b.shapes, &scene).potential;
  state.counters["potential"] = pot;
  state.SetLabel(spacing > 0 ? "sensor " + std::to_string(spacing) + " m" : "analytic");
  (void)opt;
}
BENCHMARK(BM_Proximity)->Arg(0)->Arg(40)->Arg(20)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace
