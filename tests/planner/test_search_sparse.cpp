// The lazy grid search with many DOFs (sparse hashed cells), a grid anchored at the start, and
// straight connections to the goal; abstract problems with analytic free space (no figure).
#include <gtest/gtest.h>

#include <cmath>

#include "posture/grid_search.hpp"

using namespace posture;

namespace {

// d-dimensional box [0, 1]^d with a slab x0 in (0.42, 0.58) that is solid except where x1 > 0.8:
// from start (x0 = 0.1) to goal (x0 = 0.9), both at x1 = 0.75, the way goes round over x1 > 0.8.
bool slab_free(const Eigen::VectorXd& x) { return !(x[0] > 0.42 && x[0] < 0.58 && x[1] <= 0.8); }

CSpaceProblem slab_problem(int d, long* checks) {
  CSpaceProblem p;
  p.lower = Eigen::VectorXd::Zero(d);
  p.upper = Eigen::VectorXd::Ones(d);
  p.start = Eigen::VectorXd::Constant(d, 0.33);
  p.start[0] = 0.1;
  p.start[1] = 0.75;
  Eigen::VectorXd goal = Eigen::VectorXd::Constant(d, 0.61);
  goal[0] = 0.9;
  goal[1] = 0.75;
  p.valid = [checks](const Eigen::VectorXd& x) {
    ++*checks;
    return slab_free(x);
  };
  // Motions checked exactly against the slab (sampled finely; the slab is 0.1 thick).
  p.motion_valid = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / 0.01)));
    for (int i = 1; i < n; ++i)
      if (!slab_free(a + (b - a) * (double(i) / n))) return false;
    return true;
  };
  p.goal_distance = [goal](const Eigen::VectorXd& x) { return (x - goal).norm(); };
  p.goal_tolerance = 0.0;
  p.goal_state = goal;
  return p;
}

void expect_free_path_to_goal(const GridSearchResult& r, const CSpaceProblem& p) {
  ASSERT_EQ(r.status, GridSearchResult::Status::Solved) << r.message;
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ((r.path.front() - p.start).norm(), 0.0);
  EXPECT_EQ((r.path.back() - *p.goal_state).norm(), 0.0) << "a solved search ends at the goal state";
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    EXPECT_TRUE(slab_free(r.path[i])) << "pose " << i;
    EXPECT_TRUE(p.motion_valid(r.path[i - 1], r.path[i])) << "step " << i;
  }
}

}  // namespace

TEST(SearchSparse, TenDofsStayLazyAndFindTheWayRound) {
  for (int d : {7, 9, 10}) {
    long checks = 0;
    const CSpaceProblem p = slab_problem(d, &checks);
    GridSearchOptions o;
    o.cells = 10;
    o.weights = {0.0, 1.0, 0.0};
    o.termination.max_checks = 200000;
    const GridSearchResult r = grid_search(p, o);
    expect_free_path_to_goal(r, p);
    EXPECT_EQ(r.grid_cells, long(std::pow(10.0, d))) << d;
    // Lazy: the cells checked are a vanishing share of the 10^d grid, and every one was reached
    // by the search (recorded), none built up front.
    EXPECT_LT(double(r.cells_checked) / double(r.grid_cells), 1e-3) << d;
    EXPECT_EQ(long(r.cells.size()) + 1, r.cells_checked) << "one check per reached cell (+ the goal state)";
    EXPECT_EQ(checks, r.cells_checked);
    bool round = false;  // the path goes round the slab's edge
    for (const auto& x : r.path) round |= x[1] > 0.8;
    EXPECT_TRUE(round) << d;
  }
}

TEST(SearchSparse, RefusesMoreThanSixteenDofs) {
  long checks = 0;
  CSpaceProblem p = slab_problem(17, &checks);
  EXPECT_THROW(grid_search(p, GridSearchOptions{}), std::invalid_argument);
  p = slab_problem(16, &checks);
  GridSearchOptions o;
  o.termination.max_checks = 50;
  const GridSearchResult r = grid_search(p, o);  // 10^16 cells: accepted, stays within budget
  EXPECT_EQ(r.status, GridSearchResult::Status::Budget);
  EXPECT_LE(r.cells_checked, 50 + 1);
  EXPECT_EQ(r.grid_cells, 10000000000000000L);
}

TEST(SearchSparse, AnchoredGridStartsAtTheStartAndStepsOneCellAlongOneDof) {
  long checks = 0;
  const CSpaceProblem p = slab_problem(3, &checks);
  GridSearchOptions o;
  o.cells = 20;
  o.anchor_at_start = true;
  o.weights = {0.0, 1.0, 0.0};
  const GridSearchResult r = grid_search(p, o);
  expect_free_path_to_goal(r, p);
  const double w = 1.0 / 20;
  for (std::size_t i = 1; i + 1 < r.path.size(); ++i) {  // every step but the last (to the goal)
    const Eigen::VectorXd step = (r.path[i] - r.path[i - 1]).cwiseAbs();
    EXPECT_NEAR(step.maxCoeff(), w, 1e-12) << i;
    EXPECT_NEAR(step.sum(), w, 1e-12) << i;
    for (Eigen::Index k = 0; k < step.size(); ++k) {
      // Anchored: every cell centre is the start plus whole cell widths.
      const double cells_from_start = (r.path[i][k] - p.start[k]) / w;
      EXPECT_NEAR(cells_from_start, std::round(cells_from_start), 1e-9);
      EXPECT_GE(r.path[i][k], p.lower[k]);
      EXPECT_LE(r.path[i][k], p.upper[k]);
    }
  }
}

TEST(SearchSparse, GoalConnectionEndsTheSearchOnceTheWayIsStraight) {
  long checks_plain = 0, checks_connect = 0;
  const CSpaceProblem plain = slab_problem(4, &checks_plain), connect = slab_problem(4, &checks_connect);
  GridSearchOptions o;
  o.cells = 20;
  o.weights = {0.0, 1.0, 0.0};
  const GridSearchResult a = grid_search(plain, o);
  o.connect_radius = 1.0;
  const GridSearchResult b = grid_search(connect, o);
  expect_free_path_to_goal(a, plain);
  expect_free_path_to_goal(b, connect);
  EXPECT_GT(b.goal_connections, 0);
  EXPECT_LT(b.cells_visited, a.cells_visited) << "connecting straight to the goal saves the last cells";
  // Without a way round (slab everywhere), connections are tried but never taken through it.
  CSpaceProblem closed = slab_problem(2, &checks_connect);
  closed.valid = [](const Eigen::VectorXd& x) { return !(x[0] > 0.42 && x[0] < 0.58); };
  closed.motion_valid = [](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    return (x[0] <= 0.42 && y[0] <= 0.42) || (x[0] >= 0.58 && y[0] >= 0.58);
  };
  const GridSearchResult c = grid_search(closed, o);
  EXPECT_EQ(c.status, GridSearchResult::Status::NoPath);
  EXPECT_GT(c.goal_connections, 0);
}
