// bench_sweep.hpp: motion checks that skip samples a measured distance proves free. The answer
// must be that of checking every sample; the swept bound must hold on the figure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
  ASSERT_EQ(bound.levers.size(), Eigen::Index(dofs.size()));
  // Points on every moving shape: the corners of its box in the segment frame (the box holds the
  // shape; its corners are as far out as any of the shape's points can be).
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
  ASSERT_GT(points.size(), 8u);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  KinematicsData kd(figure);
  double tightest = 0;  // the largest share of the bound a motion used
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
      const double allowed = bound.displacement(delta * t);
      for (std::size_t i = 0; i < points.size(); ++i) {
        const double moved = (kd.world[std::size_t(points[i].first)] * points[i].second - at_a[i]).norm();
        ASSERT_LE(moved, allowed + 1e-12) << "trial " << trial << " t " << t;
        tightest = std::max(tightest, moved / allowed);
      }
    }
  }
  EXPECT_GT(tightest, 0.3);  // the bound is not vacuous
}
