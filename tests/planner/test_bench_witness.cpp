// bench_witness.hpp: the planner-neutral lattice witness, on a 2-D wall with a gap whose free
// space is known in closed form (the oracle re-checks the path every 0.001).
#include <gtest/gtest.h>

#include <cmath>

#include "posture/bench_witness.hpp"

using posture::bench::lattice_witness;

namespace {

// A wall |x0| < 0.05 across the square, open for 0.6 < x1 < 0.8 when `gap`.
struct Wall {
  bool gap = true;
  bool free(const Eigen::VectorXd& x) const { return !(std::fabs(x[0]) < 0.05 && !(gap && x[1] > 0.6 && x[1] < 0.8)); }
  bool motion(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double every) const {
    const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / every)));
    for (int k = 0; k <= n; ++k)
      if (!free(a + (b - a) * (double(k) / n))) return false;
    return true;
  }
};

}  // namespace

TEST(BenchWitness, LatticeFloodFillFindsTheGapAndProvesAClosedWallHasNoPath) {
  const Eigen::VectorXd lower = Eigen::Vector2d(-1, -1), upper = Eigen::Vector2d(1, 1);
  const Eigen::VectorXd start = Eigen::Vector2d(-0.5, 0.0), goal = Eigen::Vector2d(0.5, 0.013);
  Wall wall;
  long checks = 0;
  auto valid = [&](const Eigen::VectorXd& x) {
    ++checks;
    return wall.free(x);
  };
  auto motion = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return wall.motion(a, b, 0.05); };
  const auto w = lattice_witness(valid, motion, lower, upper, start, goal, 0.05, 100000);
  ASSERT_GE(w.path.size(), 3u);
  EXPECT_EQ(w.checks, checks);
  EXPECT_TRUE(w.path.front().isApprox(start, 0) && w.path.back().isApprox(goal, 0));
  bool through_gap = false;
  for (std::size_t i = 0; i + 1 < w.path.size(); ++i) {
    EXPECT_TRUE(wall.motion(w.path[i], w.path[i + 1], 0.001)) << "segment " << i;
    for (int k = 0; k <= 100; ++k) {  // the crossing of the wall's plane x0 = 0 lies in the gap
      const Eigen::VectorXd y = w.path[i] + (w.path[i + 1] - w.path[i]) * (k / 100.0);
      through_gap = through_gap || (std::fabs(y[0]) < 0.05 && y[1] > 0.6 && y[1] < 0.8);
    }
    EXPECT_TRUE((w.path[i].array() >= lower.array()).all() && (w.path[i].array() <= upper.array()).all());
  }
  EXPECT_TRUE(through_gap);
  // Every lattice point is checked at most once: the square holds 41 × 41 of them.
  EXPECT_LE(w.checks, 41 * 41 + 1);
  // Closed wall: one fill drains, no path.
  wall.gap = false;
  const auto closed = lattice_witness(valid, motion, lower, upper, start, goal, 0.05, 100000);
  EXPECT_TRUE(closed.path.empty());
  EXPECT_TRUE(closed.exhausted);
  // Out of checks: no path, not a proof of none.
  wall.gap = true;
  const auto short_budget = lattice_witness(valid, motion, lower, upper, start, goal, 0.05, 30);
  EXPECT_TRUE(short_budget.path.empty());
  EXPECT_FALSE(short_budget.exhausted);
}

TEST(BenchWitness, CoarseLatticeChecksThePointsBetweenItsStepsAndDoesNotJumpAThinWall) {
  // A wall 0.06 thick at x0 in [0.12, 0.18], open for 0.5 < x1 < 0.9: with 0.2 steps from x0 = -0.5 the
  // lattice points are ... -0.1, 0.1, 0.3 ..., so every point misses the wall; only the points
  // between the steps (every 0.05) find it.
  struct Thin {
    bool gap = true;
    bool free(const Eigen::VectorXd& x) const { return !(x[0] > 0.12 && x[0] < 0.18 && !(gap && x[1] > 0.5 && x[1] < 0.9)); }
  } wall;
  const Eigen::VectorXd lower = Eigen::Vector2d(-1, -1), upper = Eigen::Vector2d(1, 1);
  const Eigen::VectorXd start = Eigen::Vector2d(-0.5, 0.0), goal = Eigen::Vector2d(0.5, 0.0);
  auto valid = [&](const Eigen::VectorXd& x) { return wall.free(x); };
  auto motion = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / 0.05)));
    for (int k = 0; k <= n; ++k)
      if (!wall.free(a + (b - a) * (double(k) / n))) return false;
    return true;
  };
  const auto w = lattice_witness(valid, motion, lower, upper, start, goal, 0.2, 100000, 4);
  ASSERT_GE(w.path.size(), 3u);
  for (std::size_t i = 0; i + 1 < w.path.size(); ++i) EXPECT_TRUE(motion(w.path[i], w.path[i + 1])) << "segment " << i;
  // Without the points between the steps the lattice jumps the wall on the straight way.
  const auto jumped = lattice_witness(valid, motion, lower, upper, start, goal, 0.2, 100000, 1);
  ASSERT_FALSE(jumped.path.empty());
  bool crosses_wall = false;
  for (std::size_t i = 0; i + 1 < jumped.path.size(); ++i) crosses_wall = crosses_wall || !motion(jumped.path[i], jumped.path[i + 1]);
  EXPECT_TRUE(crosses_wall);
  wall.gap = false;
  const auto closed = lattice_witness(valid, motion, lower, upper, start, goal, 0.2, 100000, 4);
  EXPECT_TRUE(closed.path.empty());
  EXPECT_TRUE(closed.exhausted);
}
