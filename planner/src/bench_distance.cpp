// The distance suite: analytic vs sensor proximity of the whole figure, and FCL on shared pairs.
#include "posture/bench_distance.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>
#include <tuple>

#include "posture/distance.hpp"
#include "posture/figure.hpp"
#include "posture/kinematics.hpp"
#include "posture/mesh_io.hpp"
#include "posture/proximity.hpp"

#ifdef POSTURE_WITH_FCL
#include "posture/fcl_geometry.hpp"
#endif

namespace posture::bench {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string spacing_name(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "sensor_%.3f", s);
  return buf;
}

struct DistanceProblem {
  Eigen::VectorXd q;
  Scene scene;
  int obstacles = 0;
};


class DistanceSuite final : public Suite {
 public:
  explicit DistanceSuite(const SuiteOptions& o) : options_(o), figure_(load_figure(o.figure)) {
    sizes_ = o.quick ? std::vector<int>{4, 16} : std::vector<int>{4, 16, 64};
    poses_per_size_ = o.quick ? 4 : 40;
    spacings_ = o.quick ? std::vector<double>{0.08, 0.04, 0.02} : std::vector<double>{0.08, 0.04, 0.02, 0.01};
    methods_.push_back("analytic");
    for (double s : spacings_) methods_.push_back(spacing_name(s));
    if (have_fcl()) methods_.push_back("fcl");
    for (int a = 0; a < figure_.segment_count(); ++a)
      for (int b = a + 1; b < figure_.segment_count(); ++b)
        if (figure_.contact_allowed(a, b)) excluded_.emplace_back(a, b);
    for (int p = 0; p < problem_count(); ++p) problems_.push_back(make_problem(p));
  }

  std::string name() const override { return "distance"; }
  int problem_count() const override { return int(sizes_.size()) * poses_per_size_; }
  const std::vector<std::string>& methods() const override { return methods_; }
  int runs() const override { return 1; }
  double time_limit() const override { return options_.time_limit; }
  std::string describe() const override {
    std::ostringstream o;
    o << "distance suite: figure " << options_.figure << ", " << problem_count() << " problems (obstacle counts";
    for (int s : sizes_) o << ' ' << s;
    o << "; " << poses_per_size_ << " random poses each), sensor spacings";
    for (double s : spacings_) o << ' ' << s;
    o << " m";
    return o.str();
  }

  BenchRow run(int p, int m, int r, std::uint64_t seed) const override {
    const DistanceProblem& prob = problems_[std::size_t(p)];
    BenchRow row;
    row.suite = "distance";
    row.problem = p;
    row.family = "scene_" + std::to_string(prob.obstacles);
    row.difficulty = prob.obstacles;
    row.method = methods_[std::size_t(m)];
    row.run = r;
    row.seed = seed;
    row.dofs = figure_.dof_count();
    row.obstacles = prob.obstacles;
    KinematicsData data(figure_);
    forward_kinematics(figure_, data, prob.q);
    const WorldShapes ws = world_shapes(figure_, data);
    AnalyticProximity analytic(ws.shapes, ws.segment, excluded_);
    const ProximityReport reference = analytic.evaluate(ws.shapes, &prob.scene);
    std::size_t penetrating = 0;
    for (const auto& t : reference.terms) penetrating += t.distance < 0 ? 1 : 0;
    row.penetrating_pairs = double(penetrating);
    if (row.method == "fcl") return run_fcl(row, ws, prob.scene, reference);

    std::unique_ptr<ProximityModel> model;
    if (m == 0) {
      model = std::make_unique<AnalyticProximity>(ws.shapes, ws.segment, excluded_);
    } else {
      const double spacing = spacings_[std::size_t(m - 1)];
      auto s = std::make_unique<SensorProximity>(ws.shapes, ws.segment, excluded_, spacing);
      row.spacing = spacing;
      row.sensors = double(s->sensor_count());
      model = std::move(s);
    }
    model->evaluate(ws.shapes, &prob.scene);  // warm-up (trees, buffers)
    std::vector<double> times;
    for (int k = 0; k < 3; ++k) {
      const auto t0 = Clock::now();
      model->evaluate(ws.shapes, &prob.scene);
      times.push_back(seconds_since(t0));
    }
    std::sort(times.begin(), times.end());
    const ProximityReport& rep = model->evaluate(ws.shapes, &prob.scene);
    row.time_s = times[1];
    row.solved = true;
    row.potential = rep.potential;
    row.distance = rep.min_distance;
    row.potential_error = std::fabs(rep.potential - reference.potential);
    row.distance_error = std::fabs(rep.min_distance - reference.min_distance);
    row.pairs = double(rep.terms.size());
    // Missed collisions: penetrating pairs of the reference the method gives no potential.
    std::map<std::tuple<int, int, int>, double> seen;
    for (const auto& t : rep.terms) seen[{int(t.kind), t.shape, t.other}] += t.potential;
    std::size_t missed = 0;
    for (const auto& t : reference.terms) {
      if (t.distance >= 0) continue;
      auto key = std::make_tuple(int(t.kind), t.shape, t.other);
      if (t.kind == ProximityTerm::Kind::Part && !seen.count(key)) key = {int(t.kind), t.other, t.shape};
      const auto it = seen.find(key);
      if (it == seen.end() || it->second <= 0) ++missed;
    }
    row.missed_collisions = double(missed);
    return row;
  }

 private:
  BenchRow run_fcl(BenchRow row, const WorldShapes& ws, const Scene& scene, const ProximityReport& reference) const {
#ifdef POSTURE_WITH_FCL
    struct Pair {
      const Shape* a;
      const Shape* b;
      std::shared_ptr<fcl::CollisionGeometryd> ga, gb;
    };
    std::vector<Pair> pairs;
    for (const auto& t : reference.terms) {
      if (t.kind != ProximityTerm::Kind::Obstacle) continue;
      const Shape& a = ws.shapes[std::size_t(t.shape)];
      const Shape& b = scene.obstacles[std::size_t(t.other)].shape;
      auto ga = to_fcl(a.geometry), gb = to_fcl(b.geometry);
      if (ga && gb) pairs.push_back({&a, &b, ga, gb});
    }
    row.pairs = double(pairs.size());
    row.solved = true;
    if (pairs.empty()) return row;
    fcl::DistanceRequestd req;
    req.enable_signed_distance = true;
    req.enable_nearest_points = true;
    req.gjk_solver_type = fcl::GST_LIBCCD;
    std::vector<fcl::CollisionObjectd> oa, ob;
    for (const auto& p : pairs) {
      oa.emplace_back(p.ga, fcl::Transform3d(p.a->pose.matrix()));
      ob.emplace_back(p.gb, fcl::Transform3d(p.b->pose.matrix()));
    }
    std::vector<double> d_fcl(pairs.size()), d_ours(pairs.size());
    double best_fcl = 1e9, best_ours = 1e9;
    for (int k = 0; k < 3; ++k) {
      auto t0 = Clock::now();
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        fcl::DistanceResultd res;
        fcl::distance(&oa[i], &ob[i], req, res);
        d_fcl[i] = res.min_distance;
      }
      best_fcl = std::min(best_fcl, seconds_since(t0));
      t0 = Clock::now();
      for (std::size_t i = 0; i < pairs.size(); ++i) d_ours[i] = distance(*pairs[i].a, *pairs[i].b).distance;
      best_ours = std::min(best_ours, seconds_since(t0));
    }
    double err = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) err = std::max(err, std::fabs(d_fcl[i] - d_ours[i]));
    row.time_s = best_fcl;
    row.reference_time_s = best_ours;
    row.distance_error = err;
    row.distance = *std::min_element(d_fcl.begin(), d_fcl.end());
#else
    (void)ws;
    (void)scene;
    (void)reference;
#endif
    return row;
  }

  DistanceProblem make_problem(int p) const {
    std::mt19937_64 rng(derive_seed(options_.seed, std::uint64_t(p), 0xd15));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    DistanceProblem prob;
    prob.q = figure_.neutral();
    for (int i = 6; i < figure_.dof_count(); ++i) {
      const double target = figure_.q_min()[i] + u(rng) * (figure_.q_max()[i] - figure_.q_min()[i]);
      prob.q[i] = prob.q[i] + 0.6 * (target - prob.q[i]);
    }
    KinematicsData data(figure_);
    forward_kinematics(figure_, data, prob.q);
    auto [lo, hi] = figure_bounds(figure_, data);
    prob.obstacles = sizes_[std::size_t(p / poses_per_size_)];
    prob.scene = random_obstacle_scene(rng(), prob.obstacles, lo - Eigen::Vector3d::Constant(0.1),
                                       hi + Eigen::Vector3d::Constant(0.1));
    return prob;
  }

  SuiteOptions options_;
  Figure figure_;
  std::vector<int> sizes_;
  int poses_per_size_ = 0;
  std::vector<double> spacings_;
  std::vector<std::string> methods_;
  std::vector<std::pair<int, int>> excluded_;
  std::vector<DistanceProblem> problems_;
};

}  // namespace

bool have_fcl() {
#ifdef POSTURE_WITH_FCL
  return true;
#else
  return false;
#endif
}

Scene random_obstacle_scene(std::uint64_t seed, int count, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto size = [&] { return 0.02 + 0.10 * u(rng); };
  Scene scene;
  scene.floor_height = 0.0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d c(lo.x() + u(rng) * (hi.x() - lo.x()), lo.y() + u(rng) * (hi.y() - lo.y()),
                            std::max(0.05, lo.z() + u(rng) * (hi.z() - lo.z())));
    const Eigen::Vector3d rpy(u(rng) * 2 * M_PI, u(rng) * 2 * M_PI, u(rng) * 2 * M_PI);
    Obstacle o;
    o.name = std::to_string(i).insert(0, 1, 'o');
    const int type = int(u(rng) * 6) % 6;
    switch (type) {
      case 0: o.shape = {Sphere{size()}, make_pose(c)}; break;
      case 1: o.shape = {Capsule{size() * 0.5, size() * 3}, make_pose(c, rpy)}; break;
      case 2: o.shape = {Cylinder{size() * 0.6, size() * 3}, make_pose(c, rpy)}; break;
      case 3: o.shape = {EllipticalCylinder{size() * 0.7, size() * 0.4, size() * 3}, make_pose(c, rpy)}; break;
      case 4: o.shape = {Box{Eigen::Vector3d(size(), size(), size()) * 1.5}, make_pose(c, rpy)}; break;
      default: {
        std::vector<Eigen::Vector3d> pts;
        const double r = size();
        for (int k = 0; k < 10; ++k) pts.push_back(Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 2 * r);
        o.shape = {ConvexPolyhedron{convex_hull(pts)}, make_pose(c, rpy)};
      }
    }
    scene.obstacles.push_back(std::move(o));
  }
  return scene;
}

std::unique_ptr<Suite> make_distance_suite(const SuiteOptions& options) { return std::make_unique<DistanceSuite>(options); }

}  // namespace posture::bench
