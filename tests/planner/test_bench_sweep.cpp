// bench_sweep.hpp: motion checks that skip samples a measured distance proves free. The answer
// must be that of checking every sample; the swept bound must hold on the figure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "posture/avoidance_model.hpp"
#include "posture/bench_sweep.hpp"
#include "posture/figure.hpp"
#include "posture/kinematics.hpp"
#include "posture/support.hpp"

using namespace posture;
using posture::bench::certified_motion;

namespace {

// A motion of n samples through a 1-D field of round obstacles: sample i lies at i·step (m), the
// distance to the field is min |x - o| - r, so neighbouring samples differ by at most `step`.
struct Field {
  std::vector<double> centres, radii;
  double distance(double x) const {
    double d = 0.05;  // the checker's horizon
    for (std::size_t k = 0; k < centres.size(); ++k) d = std::min(d, std::fabs(x - centres[k]) - radii[k]);
    return d;
  }
  bool free(double x) const { return distance(x) >= -1e-3; }
};

// A seeded motion of 1-30 samples, 2-32 mm apart, through up to 2 round obstacles.
struct RandomMotion {
  int n;
  double step;
  Field field;
};
RandomMotion random_motion(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RandomMotion m{1 + int(u(rng) * 30), 0.0, {}};
  m.step = 0.002 + 0.03 * u(rng);
  for (int k = int(u(rng) * 3); k > 0; --k) {
    m.field.centres.push_back(u(rng) * m.n * m.step);
    m.field.radii.push_back(0.002 + 0.02 * u(rng));
  }
  return m;
}


// Points on every moving shape: the corners of its box in the segment frame (the box holds the
// shape; its corners are as far out as any of the shape's points can be), with their segment.
std::vector<std::pair<int, Eigen::Vector3d>> moving_corners(const Figure& figure, const std::vector<bool>& moving) {
  std::vector<std::pair<int, Eigen::Vector3d>> points;
  for (int s = 0; s < figure.segment_count(); ++s) {
    if (!moving[std::size_t(s)]) continue;
    for (const Shape& shape : figure.segments[std::size_t(s)].shapes) {
      const Aabb box = world_aabb(shape);
      for (int c = 0; c < 8; ++c)
        points.push_back({s, Eigen::Vector3d(c & 1 ? box.max.x() : box.min.x(), c & 2 ? box.max.y() : box.min.y(),
                                             c & 4 ? box.max.z() : box.min.z())});
    }
  }
  return points;
}

// 300 seeded random motions of `dofs` (up to 0.3 rad each way per DOF, within the limits), each
// followed at 8 points: check(point index, how far it moved from the motion's start, the bound
// on that part of the motion).
template <class Check>
void random_sweeps(const Figure& figure, const std::vector<int>& dofs, const bench::SweepBound& bound,
                   const std::vector<std::pair<int, Eigen::Vector3d>>& points, std::uint64_t seed, const Check& check) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  KinematicsData kd(figure);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::VectorXd qa = figure.neutral(), qb = figure.neutral();
    Eigen::VectorXd delta(Eigen::Index(dofs.size()));
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      const int d = dofs[k];
      qa[d] = figure.q_min()[d] + u(rng) * (figure.q_max()[d] - figure.q_min()[d]);
      qb[d] = std::clamp(qa[d] + (u(rng) - 0.5) * 0.6, figure.q_min()[d], figure.q_max()[d]);
      delta[Eigen::Index(k)] = qb[d] - qa[d];
    }
    forward_kinematics(figure, kd, qa);
    std::vector<Eigen::Vector3d> at_a;
    for (const auto& [s, p] : points) at_a.push_back(kd.world[std::size_t(s)] * p);
    for (int k = 1; k <= 8; ++k) {
      const double t = k / 8.0;
      forward_kinematics(figure, kd, qa + (qb - qa) * t);
      const bench::Clearances allowed = bound.displacement(delta * t);
      for (std::size_t i = 0; i < points.size(); ++i)
        check(i, (kd.world[std::size_t(points[i].first)] * points[i].second - at_a[i]).norm(), allowed);
    }
  }
}

}  // namespace

TEST(BenchSweep, CertifiedMotionAnswersAsCheckingEverySampleWithFewerChecksInOpenSpace) {
  std::mt19937_64 rng(7);
  long plain_checks = 0, certified_checks = 0;
  int collide = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const auto [n, step, f] = random_motion(rng);
    bool truth = true;
    for (int i = 0; i <= n; ++i) truth = truth && f.free(i * step);
    collide += truth ? 0 : 1;
    auto run = [&](double bound_step, long& checks) {
      std::vector<int> seen(std::size_t(n + 1), 0);
      const bool ok = certified_motion(n, bound_step, std::nan(""), std::nan(""), true, true, [&](int i) {
        EXPECT_EQ(seen[std::size_t(i)]++, 0) << "sample " << i << " checked twice";
        ++checks;
        return std::make_pair(f.free(i * step), f.distance(i * step));
      });
      return ok;
    };
    long plain = 0, certified = 0;
    EXPECT_EQ(run(std::numeric_limits<double>::infinity(), plain), truth) << "trial " << trial;
    EXPECT_EQ(run(step, certified), truth) << "trial " << trial;
    if (truth) {
      EXPECT_EQ(plain, n + 1) << "a free motion checks every sample without certificates";
      EXPECT_LE(certified, plain);
    }
    plain_checks += plain;
    certified_checks += certified;
  }
  EXPECT_GT(collide, 200);  // both kinds of motion were tried
  EXPECT_LT(certified_checks, plain_checks * 3 / 4);
}

// A measure told how much of the distance is wanted (measure(i, need)) may answer with no more
// than that: the motion then measures exactly the same samples and gives the same answer, so the
// need handed to each sample is all its motion can use. The ends are asked for everything.
TEST(BenchSweep, DistanceWantedUpToTheNeedMeasuresTheSameSamples) {
  std::mt19937_64 rng(8);
  int interior = 0, truncated = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const auto [n, step, f] = random_motion(rng);
    std::vector<int> full_order, need_order;
    const bool full = certified_motion(n, step, std::nan(""), std::nan(""), true, true, [&](int i) {
      full_order.push_back(i);
      return std::make_pair(f.free(i * step), f.distance(i * step));
    });
    const bool capped = certified_motion(n, step, std::nan(""), std::nan(""), true, true, [&](int i, double need) {
      need_order.push_back(i);
      if (i == 0 || i == n) {
        EXPECT_TRUE(std::isinf(need)) << "an end is asked for its whole distance";
      } else {
        ++interior;
        EXPECT_GE(need, 0.0);
      }
      const double d = f.distance(i * step);
      truncated += d > need ? 1 : 0;
      return std::make_pair(f.free(i * step), std::min(d, need));
    });
    EXPECT_EQ(capped, full) << "trial " << trial;
    EXPECT_EQ(need_order, full_order) << "trial " << trial;
  }
  EXPECT_GT(interior, 1000);
  EXPECT_GT(truncated, 500);  // the cap bit: many answers were cut to the need
}

TEST(BenchSweep, KnownEndsAreNotCheckedAndCertifyTheirNeighbours) {
  // Open space (distance 0.05 everywhere), 0.01 m between samples: each measured sample proves the
  // 4 next to it on either side.
  long checks = 0;
  const bool ok = certified_motion(20, 0.01, 0.05, 0.05, false, false, [&](int) {
    ++checks;
    return std::make_pair(true, 0.05);
  });
  EXPECT_TRUE(ok);
  EXPECT_GE(checks, 1);
  EXPECT_LE(checks, 3);  // 19 samples between, 8 proved by the ends; plain bisection checks all 19
}

TEST(BenchSweep, SweptBoundHoldsForEveryShapeOfTheMovingArm) {
  const Figure figure = load_figure(std::string(POSTURE_DATA_DIR) + "/figures/human.json");
  const std::vector<int> dofs = {figure.dof_id("right_shoulder_flex"), figure.dof_id("right_shoulder_abduct"),
                                 figure.dof_id("right_shoulder_rotate"), figure.dof_id("right_elbow_flex"),
                                 figure.dof_id("right_forearm_pronate"), figure.dof_id("right_wrist_flex")};
  const std::vector<bool> moving = moving_segments(figure, dofs);
  const bench::SweepBound bound = bench::sweep_bound(figure, dofs, moving);
  ASSERT_EQ(bound.entries(), 1);
  ASSERT_EQ(bound.levers.cols(), Eigen::Index(dofs.size()));
  const std::vector<std::pair<int, Eigen::Vector3d>> points = moving_corners(figure, moving);
  ASSERT_GT(points.size(), 8u);
  double tightest = 0;  // the largest share of the bound a motion used
  random_sweeps(figure, dofs, bound, points, 3, [&](std::size_t, double moved, const bench::Clearances& allowed) {
    ASSERT_LE(moved, allowed[0] + 1e-12);
    tightest = std::max(tightest, moved / allowed[0]);
  });
  EXPECT_GT(tightest, 0.3);  // the bound is not vacuous
}

// Per certificate group (session 16): each group's bound holds for its own shapes' points, it is
// well below the single bound for the upper arm (the shoulder's lever to the upper arm's far end,
// not to the fingertips), the elbow does not move the upper arm, and the moving pairs' entry is
// the single bound.
TEST(BenchSweep, GroupBoundsHoldForEachGroupsOwnShapes) {
  const Figure figure = load_figure(std::string(POSTURE_DATA_DIR) + "/figures/human.json");
  const std::vector<int> dofs = {figure.dof_id("right_shoulder_flex"), figure.dof_id("right_shoulder_abduct"),
                                 figure.dof_id("right_shoulder_rotate"), figure.dof_id("right_elbow_flex"),
                                 figure.dof_id("right_forearm_pronate")};
  const std::vector<bool> moving = moving_segments(figure, dofs);
  const bench::CertificateGroups groups = bench::certificate_groups(figure, dofs, moving);
  // The upper arm, the forearm, and the hand with its fingers (rigid on the forearm).
  ASSERT_EQ(groups.count, 3);
  const int upper = groups.of_segment[std::size_t(figure.segment("right_upper_arm"))];
  const int fore = groups.of_segment[std::size_t(figure.segment("right_forearm"))];
  const int hand = groups.of_segment[std::size_t(figure.segment("right_hand"))];
  EXPECT_NE(upper, fore);
  EXPECT_NE(fore, hand);
  for (int s = 0; s < figure.segment_count(); ++s) {
    if (!moving[std::size_t(s)]) {
      EXPECT_EQ(groups.of_segment[std::size_t(s)], -1);
    } else if (s != figure.segment("right_upper_arm") && s != figure.segment("right_forearm")) {
      EXPECT_EQ(groups.of_segment[std::size_t(s)], hand) << figure.segments[std::size_t(s)].name;
    }
  }
  const bench::SweepBound bound = bench::sweep_bound(figure, dofs, moving, groups);
  const bench::SweepBound single = bench::sweep_bound(figure, dofs, moving);
  ASSERT_EQ(bound.entries(), groups.count + 1);
  EXPECT_EQ(Eigen::VectorXd(bound.levers.row(groups.count)), Eigen::VectorXd(single.levers.row(0)));
  EXPECT_EQ(bound.levers(upper, 3), 0.0);  // the elbow
  EXPECT_EQ(bound.levers(upper, 4), 0.0);  // the pronation
  EXPECT_LT(bound.levers(upper, 0), 0.5 * single.levers(0, 0));
  EXPECT_LT(bound.levers(fore, 0), single.levers(0, 0));
  std::printf("shoulder flex levers: upper arm %.3f, forearm %.3f, hand %.3f, single %.3f m/rad; elbow: forearm %.3f, hand %.3f\n",
              bound.levers(upper, 0), bound.levers(fore, 0), bound.levers(hand, 0), single.levers(0, 0), bound.levers(fore, 3),
              bound.levers(hand, 3));
  const std::vector<std::pair<int, Eigen::Vector3d>> points = moving_corners(figure, moving);
  std::vector<double> tightest(std::size_t(groups.count), 0.0);
  random_sweeps(figure, dofs, bound, points, 5, [&](std::size_t i, double moved, const bench::Clearances& allowed) {
    const int g = groups.of_segment[std::size_t(points[i].first)];
    ASSERT_LE(moved, allowed[g] + 1e-12) << "group " << g;
    tightest[std::size_t(g)] = std::max(tightest[std::size_t(g)], moved / allowed[g]);
  });
  for (int g = 0; g < groups.count; ++g) EXPECT_GT(tightest[std::size_t(g)], 0.3) << "group " << g;  // not vacuous
}

// Entries each covered by a different end: sample 2 of 4 has entry 0 proved only from sample 0
// and entry 1 only from sample 4; it is free without a check. With either end's other entry
// short, it is checked.
TEST(BenchSweep, EachEntryMayBeCoveredFromItsOwnEnd) {
  const bench::Clearances step = bench::Clearances::Constant(2, 0.01);
  bench::Clearances d0(2), d4(2);
  d0 << 0.025, 0.005;  // entry 0 covers samples 1 and 2, entry 1 nothing
  d4 << 0.005, 0.025;  // entry 1 covers samples 3 and 2, entry 0 nothing
  std::vector<int> checked;
  auto measure = [&](int i, const bench::Clearances&) {
    checked.push_back(i);
    return std::make_pair(true, bench::Clearances::Constant(2, 0.005));
  };
  EXPECT_TRUE(certified_motion(4, step, d0, d4, false, false, measure));
  EXPECT_EQ(checked, std::vector<int>({1, 3}));  // 2 proved; 1 and 3 each have an entry uncovered
  checked.clear();
  d4[1] = 0.015;  // covers sample 3 only
  EXPECT_TRUE(certified_motion(4, step, d0, d4, false, false, measure));
  EXPECT_EQ(checked, std::vector<int>({2, 1, 3}));
}
