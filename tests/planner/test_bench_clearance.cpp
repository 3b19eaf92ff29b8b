// bench_clearance.hpp: the suites' check with a clearance per certificate group. Its verdict must
// be BodyProximity::check's, its bounds below each group's true distances, and a motion certified
// by them (bench_sweep.hpp's per-group swept bound) must never contain a colliding pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "posture/avoidance_model.hpp"
#include "posture/bench_clearance.hpp"
#include "posture/bench_planning.hpp"
#include "posture/bench_sweep.hpp"

using namespace posture;
using namespace posture::bench;

namespace {

// A few escape problems of every family (box, pillar, shelf, bars, back; difficulties 0 and 3,
// with the forearm's pronation at 3).
struct Problems {
  Figure figure = load_figure(std::string(POSTURE_DATA_DIR) + "/figures/human.json");
  std::vector<PlanningProblem> list;
  Problems() {
    for (int index : {0, 1, 2, 3, 4, 15, 16, 17, 18, 19}) list.push_back(make_escape_problem(figure, index, 1000 + index));
  }
};
const Problems& problems() {
  static const Problems p;
  return p;
}

// The problem's checkers, its groups and bounds.
struct Checkers {
  const PlanningProblem& p;
  std::vector<bool> moving;
  BodyProximity body;
  CertificateGroups groups;
  GroupProximity grouped;
  SweepBound bound, single;
  Checkers(const Figure& f, const PlanningProblem& problem)
      : p(problem),
        moving(moving_segments(f, problem.dofs)),
        body(f, &problem.scene, checker_options(problem.dofs), &moving, &problem.q_base),
        groups(certificate_groups(f, problem.dofs, moving)),
        grouped(f, &problem.scene, checker_options(problem.dofs), moving, problem.q_base, groups),
        bound(sweep_bound(f, problem.dofs, moving, groups)),
        single(sweep_bound(f, problem.dofs, moving)) {}
  Clearances all(double x) const { return Clearances::Constant(groups.count + 1, x); }
};

Eigen::VectorXd random_state(std::mt19937_64& rng, const PlanningProblem& p, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x = p.start;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += spread * u(rng);
  return x.cwiseMax(p.lower).cwiseMin(p.upper);
}

}  // namespace

// On random poses around each problem's start and on poses bisected to its walls: the same verdict
// as BodyProximity::check, the same overall bound (the least entry) when everything is wanted, each
// entry below its group's distances as evaluate() measures them, and below the need it was asked.
TEST(BenchClearance, VerdictIsTheBodysAndEachBoundIsBelowItsGroupsDistances) {
  const Problems& all = problems();
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int poses = 0, free_poses = 0, near_walls = 0, below_horizon = 0;
  for (const PlanningProblem& p : all.list) {
    Checkers s(all.figure, p);
    const double horizon = s.body.options().proximity.horizon;
    auto compare = [&](const Eigen::VectorXd& x) {
      const Eigen::VectorXd q = p.full(x);
      const BodyCheck c = s.body.check(q);
      const GroupCheck g = s.grouped.check(q, s.all(std::numeric_limits<double>::infinity()));
      ++poses;
      EXPECT_EQ(g.free, c.free) << p.family << " " << p.difficulty;
      if (!c.free) return c.free;
      ++free_poses;
      EXPECT_EQ(g.lower.minCoeff(), c.lower_bound);
      // Each group's (and the moving pairs') true distances, as evaluate() reports its pairs.
      const BodyEvaluation e = s.body.evaluate(q);
      (void)e;
      Clearances truth = s.all(horizon);
      for (const ProximityTerm& t : s.body.report().terms) {
        const int entry = t.kind == ProximityTerm::Kind::Part ? s.groups.count
                                                               : s.groups.of_segment[std::size_t(s.body.shape_segment(t.shape))];
        truth[entry] = std::min(truth[entry], t.distance);
      }
      for (Eigen::Index k = 0; k < truth.size(); ++k) {
        EXPECT_LE(g.lower[k], truth[k] + 2e-5) << "entry " << k;
        below_horizon += truth[k] < horizon ? 1 : 0;
      }
      // Asked for less: the same verdict, bounds below the need and still below the truth.
      Clearances need(truth.size());
      for (Eigen::Index k = 0; k < need.size(); ++k) need[k] = 0.04 * u(rng);
      const GroupCheck h = s.grouped.check(q, need);
      EXPECT_TRUE(h.free);
      for (Eigen::Index k = 0; k < need.size(); ++k) {
        EXPECT_LE(h.lower[k], need[k]);
        EXPECT_LE(h.lower[k], truth[k] + 2e-5);
      }
      return c.free;
    };
    for (int k = 0; k < 150; ++k) {
      Eigen::VectorXd a = random_state(rng, p, 0.8), b = random_state(rng, p, 0.8);
      const bool fa = compare(a), fb = compare(b);
      if (fa == fb) continue;
      if (!fa) std::swap(a, b);
      for (int i = 0; i < 12; ++i) {  // a free, b not: towards the wall between them
        const Eigen::VectorXd m = 0.5 * (a + b);
        (compare(m) ? a : b) = m;
        ++near_walls;
      }
    }
  }
  EXPECT_GT(free_poses, 1000);
  EXPECT_GT(poses - free_poses, 1000);
  EXPECT_GT(near_walls, 2000);
  EXPECT_GT(below_horizon, 1000);
}

// 10 000 random steps of 0.05-0.4 rad (max-norm) from free poses around the problems' starts,
// each sampled every 0.05 rad: the certified motion's answer is that of checking every sample;
// and every pose that a measured sample's certificate covers (entry by entry, under the per-group
// swept bound), sampled densely (every quarter of a sample), is free. The group certificates prove
// more samples than the single one.
TEST(BenchClearance, CertifiedStepsNeverContainACollidingPose) {
  const Problems& all = problems();
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  long steps = 0, blocked = 0, dense = 0, grouped_checks = 0, single_checks = 0, samples = 0;
  const int per_problem = 10000 / int(all.list.size());
  for (const PlanningProblem& p : all.list) {
    Checkers s(all.figure, p);
    for (int k = 0; k < per_problem; ++k) {
      Eigen::VectorXd a = random_state(rng, p, 0.6);
      while (!s.body.check(p.full(a), 0.0).free) a = random_state(rng, p, 0.6);
      Eigen::VectorXd dir(a.size());
      for (Eigen::Index i = 0; i < dir.size(); ++i) dir[i] = u(rng) - 0.5;
      const Eigen::VectorXd b =
          (a + dir * ((0.05 + 0.35 * u(rng)) / dir.lpNorm<Eigen::Infinity>())).cwiseMax(p.lower).cwiseMin(p.upper);
      const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / 0.05)));
      auto at = [&](double t) { return p.full(a + (b - a) * (t / n)); };
      const Clearances step = s.bound.displacement(b - a) / double(n);
      std::vector<std::pair<int, Clearances>> measured;
      const bool certified = certified_motion(n, step, s.all(NAN), s.all(NAN), true, true, [&](int i, const Clearances& need) {
        ++grouped_checks;
        const GroupCheck c = s.grouped.check(at(i), need);
        if (c.free) measured.push_back({i, c.lower});
        return std::make_pair(c.free, c.lower);
      });
      // The single bound on the same motion: the least entry, the single step.
      const double single_step = s.single.displacement(b - a)[0] / double(n);
      const bool single = certified_motion(n, single_step, NAN, NAN, true, true, [&](int i, double need) {
        ++single_checks;
        const GroupCheck c = s.grouped.check(at(i), s.all(need));
        return std::make_pair(c.free, c.free ? c.lower.minCoeff() : 0.0);
      });
      bool truth = true;
      for (int i = 0; i <= n && truth; ++i) truth = s.body.check(at(i), 0.0).free;
      ++steps;
      samples += n + 1;
      blocked += truth ? 0 : 1;
      ASSERT_EQ(certified, truth) << p.family << " " << p.difficulty << " step " << k;
      ASSERT_EQ(single, truth);
      // Densely: every quarter-sample pose some measured sample's certificate covers.
      std::set<int> covered;  // in quarters of a sample
      for (const auto& [i, c] : measured)
        for (int q4 = 0; q4 <= 4 * n; ++q4) {
          const double dt = std::fabs(q4 / 4.0 - i);
          if (((c.array() - dt * step.array()) > kSweepMargin).all()) covered.insert(q4);
        }
      for (int q4 : covered) {
        ++dense;
        ASSERT_TRUE(s.body.check(at(q4 / 4.0), 0.0).free) << p.family << " " << p.difficulty << " step " << k << " pose " << q4 / 4.0;
      }
    }
  }
  EXPECT_EQ(steps, 10000);
  EXPECT_GT(blocked, 500);         // blocked steps were tried
  EXPECT_GT(steps - blocked, 3000);  // and free ones
  EXPECT_GT(dense, 50000);
  EXPECT_LT(grouped_checks, single_checks);  // the groups prove more samples
  RecordProperty("samples", std::to_string(samples));
  RecordProperty("grouped_checks", std::to_string(grouped_checks));
  RecordProperty("single_checks", std::to_string(single_checks));
  std::printf("%ld steps (%ld blocked), %ld samples: grouped %ld checks, single %ld; %ld dense poses covered\n", steps, blocked,
              samples, grouped_checks, single_checks, dense);
}
