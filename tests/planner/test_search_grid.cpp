// Lazy grid search on abstract problems with known answers (no figure): a wall with one gap.
#include <gtest/gtest.h>

#include <cmath>
#include <queue>

#include "posture/grid_search.hpp"

using namespace posture;

namespace {

// Unit square, a wall at x in [0.45, 0.55] except a gap at y in [0.8, 0.9]. Start left, goal right.
bool wall_free(const Eigen::VectorXd& x) { return !(x[0] > 0.45 && x[0] < 0.55 && !(x[1] > 0.8 && x[1] < 0.9)); }

CSpaceProblem wall_problem(long* checks) {
  CSpaceProblem p;
  p.lower = Eigen::Vector2d(0, 0);
  p.upper = Eigen::Vector2d(1, 1);
  p.start = Eigen::Vector2d(0.05, 0.15);
  const Eigen::Vector2d goal(0.95, 0.15);
  p.valid = [checks](const Eigen::VectorXd& x) {
    ++*checks;
    return wall_free(x);
  };
  p.goal_distance = [goal](const Eigen::VectorXd& x) { return (x - goal).norm(); };
  p.goal_tolerance = 0.05;
  p.goal_state = Eigen::VectorXd(goal);
  return p;
}

// Shortest number of 4-connected steps between the start cell and the goal cell on the full grid.
int bfs_steps(int n) {
  auto free_cell = [n](int i, int j) { return wall_free(Eigen::Vector2d((i + 0.5) / n, (j + 0.5) / n)); };
  const int si = int(0.05 * n), sj = int(0.15 * n), gi = int(0.95 * n), gj = int(0.15 * n);
  std::vector<int> d(std::size_t(n * n), -1);
  std::queue<int> q;
  d[std::size_t(si * n + sj)] = 0;
  q.push(si * n + sj);
  while (!q.empty()) {
    const int c = q.front();
    q.pop();
    const int i = c / n, j = c % n;
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a < 0 || b < 0 || a >= n || b >= n || !free_cell(a, b) || d[std::size_t(a * n + b)] >= 0) continue;
      d[std::size_t(a * n + b)] = d[std::size_t(c)] + 1;
      q.push(a * n + b);
    }
  }
  return d[std::size_t(gi * n + gj)];
}

void expect_valid_path(const GridSearchResult& r, const CSpaceProblem& p, int cells) {
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ((r.path.front() - p.start).norm(), 0.0);
  for (std::size_t i = 0; i < r.path.size(); ++i) EXPECT_TRUE(wall_free(r.path[i])) << "pose " << i;
  // Consecutive cell centres differ by one cell along one DOF (the last step may go to the goal state).
  const double w = 1.0 / cells;
  for (std::size_t i = 2; i + 1 < r.path.size(); ++i) {
    const Eigen::VectorXd d = (r.path[i] - r.path[i - 1]).cwiseAbs();
    EXPECT_NEAR(d.maxCoeff(), w, 1e-12);
    EXPECT_NEAR(d.sum(), w, 1e-12);
  }
}

}  // namespace

TEST(SearchGrid, BestFirstFindsTheGapAndChecksLazily) {
  long checks = 0;
  const CSpaceProblem p = wall_problem(&checks);
  GridSearchOptions o;
  o.cells = 20;
  o.weights = {0.0, 1.0, 0.0};
  const GridSearchResult r = grid_search(p, o);
  ASSERT_EQ(r.status, GridSearchResult::Status::Solved) << r.message;
  expect_valid_path(r, p, o.cells);
  EXPECT_LE((r.path.back() - *p.goal_state).norm(), 1e-12);
  EXPECT_EQ(r.grid_cells, 400);
  EXPECT_EQ(r.cells_checked, checks);  // every validity call is counted
  EXPECT_LT(r.cells_checked, r.grid_cells);  // lazy: not the whole grid
  // Some path pose passes through the gap.
  bool through_gap = false;
  for (const auto& x : r.path) through_gap |= x[0] > 0.45 && x[0] < 0.55 && x[1] > 0.8 && x[1] < 0.9;
  EXPECT_TRUE(through_gap);
  // Colliding cells are recorded with promise 0 and never expanded.
  int colliding = 0;
  for (const auto& c : r.cells)
    if (!c.free) {
      ++colliding;
      EXPECT_EQ(c.promise, 0.0);
      EXPECT_FALSE(c.expanded);
    }
  EXPECT_GT(colliding, 0);
}

TEST(SearchGrid, AStarFindsAShortestPath) {
  long checks = 0;
  const CSpaceProblem p = wall_problem(&checks);
  GridSearchOptions o;
  o.cells = 20;
  o.order = SearchOrder::AStar;
  const GridSearchResult r = grid_search(p, o);
  ASSERT_EQ(r.status, GridSearchResult::Status::Solved) << r.message;
  expect_valid_path(r, p, o.cells);
  // path = start, cells..., goal state: steps between cells = size - 2 (start cell == start).
  const int steps = int(r.path.size()) - 2;
  EXPECT_EQ(steps, bfs_steps(o.cells));
}

TEST(SearchGrid, BudgetStopsTheSearchAndReturnsTheBest) {
  long checks = 0;
  const CSpaceProblem p = wall_problem(&checks);
  GridSearchOptions o;
  o.cells = 40;
  o.termination.max_checks = 30;
  const GridSearchResult r = grid_search(p, o);
  EXPECT_EQ(r.status, GridSearchResult::Status::Budget);
  EXPECT_LE(r.cells_checked, 30);
  EXPECT_FALSE(r.message.empty());
  ASSERT_FALSE(r.path.empty());
  for (const auto& x : r.path) EXPECT_TRUE(wall_free(x));
  EXPECT_LT(r.best_goal_distance, p.goal_distance(p.start));  // it made progress

  o.termination.max_checks = 0;
  o.termination.max_expansions = 7;
  const GridSearchResult e = grid_search(p, o);
  EXPECT_EQ(e.status, GridSearchResult::Status::Budget);
  EXPECT_LE(e.cells_visited, 7);
}

TEST(SearchGrid, CallersBudgetSpentInItsMotionChecksReportsBudgetNotNoPath) {
  // The caller counts every check (states and the samples of its motion checks) against one
  // budget and refuses everything once it is spent, as the bench does. The refusals drain the
  // open list; told through Termination::exhausted, the search says "budget" and returns the
  // path to the expanded cell closest to the goal.
  long spent = 0;
  const long limit = 60;
  CSpaceProblem p = wall_problem(&spent);
  p.goal_tolerance = 0.0;
  p.valid = [&spent, limit](const Eigen::VectorXd& x) { return spent < limit && (++spent, wall_free(x)); };
  p.motion_valid = [&spent, limit](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    for (int k = 1; k < 4; ++k) {
      if (spent >= limit) return false;
      ++spent;
      if (!wall_free(a + (b - a) * (k / 4.0))) return false;
    }
    return true;
  };
  GridSearchOptions o;
  o.cells = 20;
  o.lazy = true;
  o.termination.max_checks = 0;
  o.termination.max_expansions = 0;
  const GridSearchResult drained = grid_search(p, o);  // without the predicate: the old report
  EXPECT_EQ(drained.status, GridSearchResult::Status::NoPath);

  spent = 0;
  o.termination.exhausted = [&spent, limit] { return spent >= limit; };
  const GridSearchResult r = grid_search(p, o);
  EXPECT_EQ(r.status, GridSearchResult::Status::Budget) << r.message;
  EXPECT_EQ(spent, limit);
  EXPECT_NE(r.message.find("budget"), std::string::npos);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ((r.path.front() - p.start).norm(), 0.0);
  for (const auto& x : r.path) EXPECT_TRUE(wall_free(x));
  double best = p.goal_distance(p.start);  // the closest expanded cell is where the path ends
  for (const auto& c : r.cells)
    if (c.expanded) best = std::min(best, p.goal_distance(c.q));
  EXPECT_DOUBLE_EQ(r.best_goal_distance, best);
  EXPECT_LT(r.best_goal_distance, p.goal_distance(p.start));
}

TEST(SearchGrid, StepDirectionsFollowADiagonalCorridorAxisStepsCannot) {
  // A corridor 0.06 wide along the square's diagonal, on a grid of 0.1 cells: every step along
  // one DOF leaves it (0.07 from the diagonal); a step along the problem's direction (1, 1) stays
  // on it. The states reached that way are cell centres here; every pose and step is free.
  auto corridor = [](const Eigen::VectorXd& x) { return std::abs(x[0] - x[1]) / std::sqrt(2.0) < 0.03; };
  CSpaceProblem p;
  p.lower = Eigen::Vector2d(0, 0);
  p.upper = Eigen::Vector2d(1, 1);
  p.start = Eigen::Vector2d(0.05, 0.05);
  const Eigen::Vector2d goal(0.95, 0.95);
  p.goal_state = Eigen::VectorXd(goal);
  p.valid = corridor;
  p.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    for (int k = 1; k <= 20; ++k)
      if (!corridor(a + (b - a) * (k / 20.0))) return false;
    return true;
  };
  p.goal_distance = [goal](const Eigen::VectorXd& x) { return (x - goal).norm(); };
  GridSearchOptions o;
  o.cells = 10;
  o.lazy = true;
  const GridSearchResult axis_only = grid_search(p, o);
  EXPECT_EQ(axis_only.status, GridSearchResult::Status::NoPath);

  p.step_directions = [](const Eigen::VectorXd&) { return std::vector<Eigen::VectorXd>{Eigen::Vector2d(2, 2)}; };
  const GridSearchResult r = grid_search(p, o);
  ASSERT_EQ(r.status, GridSearchResult::Status::Solved) << r.message;
  EXPECT_LE((r.path.back() - goal).norm(), 1e-12);
  int steps = 0;
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    EXPECT_TRUE(corridor(r.path[i])) << "pose " << i;
    if (i > 0 && (r.path[i] - r.path[i - 1]).norm() > 1e-9) {  // (the goal state may follow its centre)
      ++steps;
      EXPECT_TRUE(p.motion_valid(r.path[i - 1], r.path[i])) << "step " << i;
      EXPECT_NEAR((r.path[i] - r.path[i - 1]).lpNorm<Eigen::Infinity>(), 0.1, 1e-12);  // one cell
    }
  }
  EXPECT_EQ(steps, 9);  // nine diagonal steps
}

TEST(SearchGrid, EnclosedStartReportsNoPath) {
  long checks = 0;
  CSpaceProblem p = wall_problem(&checks);
  p.valid = [](const Eigen::VectorXd& x) { return x[0] < 0.45; };  // no gap
  GridSearchOptions o;
  o.cells = 10;
  const GridSearchResult r = grid_search(p, o);
  EXPECT_EQ(r.status, GridSearchResult::Status::NoPath);
  for (const auto& x : r.path) EXPECT_LT(x[0], 0.45);
}

TEST(SearchGrid, MotionValidatorBlocksThinWalls) {
  // A wall thinner than a cell: cell centres on both sides are free; only the step check sees it.
  CSpaceProblem p;
  p.lower = Eigen::Vector2d(0, 0);
  p.upper = Eigen::Vector2d(1, 1);
  p.start = Eigen::Vector2d(0.05, 0.05);
  p.valid = [](const Eigen::VectorXd& x) { return !(std::abs(x[0] - 0.5) < 0.01 && x[1] < 0.7); };
  p.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    for (int k = 1; k < 50; ++k)
      if (!p.valid(a + (b - a) * (k / 50.0))) return false;
    return true;
  };
  const Eigen::Vector2d goal(0.95, 0.05);
  p.goal_distance = [goal](const Eigen::VectorXd& x) { return (x - goal).norm(); };
  p.goal_tolerance = 0.06;
  GridSearchOptions o;
  o.cells = 10;
  const GridSearchResult r = grid_search(p, o);
  ASSERT_EQ(r.status, GridSearchResult::Status::Solved);
  EXPECT_GT(r.edge_checks, 0);
  bool above = false;  // it must go round the wall's top end
  for (const auto& x : r.path) above |= x[1] > 0.7;
  EXPECT_TRUE(above);
}

TEST(SearchGrid, LazyChecksFindTheSameGapWithFewerChecks) {
  // Every order, eager and lazy: a collision-free path through the gap; lazy checks a cell only
  // when it is expanded, so it checks fewer cells than the eager search generates.
  for (SearchOrder order : {SearchOrder::BestFirst, SearchOrder::Greedy, SearchOrder::AStar}) {
    long eager_checks = 0, lazy_checks = 0;
    const CSpaceProblem pe = wall_problem(&eager_checks), pl = wall_problem(&lazy_checks);
    GridSearchOptions o;
    o.cells = 20;
    o.order = order;
    const GridSearchResult e = grid_search(pe, o);
    o.lazy = true;
    const GridSearchResult l = grid_search(pl, o);
    ASSERT_EQ(e.status, GridSearchResult::Status::Solved) << to_string(order);
    ASSERT_EQ(l.status, GridSearchResult::Status::Solved) << to_string(order);
    expect_valid_path(l, pl, o.cells);
    EXPECT_LT(l.cells_checked, e.cells_checked) << to_string(order);
    EXPECT_EQ(l.cells_checked, lazy_checks);
    bool through_gap = false;
    for (const auto& x : l.path) through_gap |= x[0] > 0.45 && x[0] < 0.55 && x[1] > 0.8 && x[1] < 0.9;
    EXPECT_TRUE(through_gap) << to_string(order);
    if (order == SearchOrder::AStar) {
      EXPECT_EQ(int(l.path.size()) - 2, bfs_steps(o.cells));  // still shortest
    }
  }
}

TEST(SearchGrid, LazyStepCheckLetsAnotherNeighbourEnterTheCell) {
  // Thin wall (only the steps see it) with the lazy search: a cell whose step from its first
  // parent collides must still be reachable round the wall's end.
  CSpaceProblem p;
  p.lower = Eigen::Vector2d(0, 0);
  p.upper = Eigen::Vector2d(1, 1);
  p.start = Eigen::Vector2d(0.05, 0.05);
  auto thin_wall_free = [](const Eigen::VectorXd& x) { return !(std::abs(x[0] - 0.5) < 0.01 && x[1] < 0.7); };
  p.valid = thin_wall_free;
  p.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    for (int k = 1; k < 50; ++k)
      if (!thin_wall_free(a + (b - a) * (k / 50.0))) return false;
    return true;
  };
  const Eigen::Vector2d goal(0.95, 0.05);
  p.goal_distance = [goal](const Eigen::VectorXd& x) { return (x - goal).norm(); };
  p.goal_tolerance = 0.06;
  for (SearchOrder order : {SearchOrder::BestFirst, SearchOrder::Greedy}) {
    GridSearchOptions o;
    o.cells = 10;
    o.lazy = true;
    o.order = order;
    const GridSearchResult r = grid_search(p, o);
    ASSERT_EQ(r.status, GridSearchResult::Status::Solved) << to_string(order);
    // Every step of the path is free (the oracle samples it again, finer).
    for (std::size_t i = 1; i < r.path.size(); ++i)
      for (int k = 0; k <= 200; ++k)
        ASSERT_TRUE(thin_wall_free(r.path[i - 1] + (r.path[i] - r.path[i - 1]) * (k / 200.0))) << "step " << i;
  }
}

TEST(SearchGrid, GreedyGoesOnFromTheCellJustExpanded) {
  // No obstacle: the greedy order walks straight to the goal, expanding only the cells of its
  // path (each step's best neighbour is the next one), where best-first may expand more.
  CSpaceProblem p;
  p.lower = Eigen::Vector2d(0, 0);
  p.upper = Eigen::Vector2d(1, 1);
  p.start = Eigen::Vector2d(0.05, 0.05);
  p.valid = [](const Eigen::VectorXd&) { return true; };
  const Eigen::Vector2d goal(0.95, 0.65);
  p.goal_distance = [goal](const Eigen::VectorXd& x) { return (x - goal).norm(); };
  p.goal_state = Eigen::VectorXd(goal);
  GridSearchOptions o;
  o.cells = 10;
  o.order = SearchOrder::Greedy;
  o.lazy = true;
  const GridSearchResult r = grid_search(p, o);
  ASSERT_EQ(r.status, GridSearchResult::Status::Solved) << r.message;
  EXPECT_EQ(int(r.path.size()) - 2, 9 + 6);               // Manhattan distance in cells
  EXPECT_EQ(r.cells_visited, long(r.path.size()) - 1);  // nothing expanded off the path
  EXPECT_EQ(parse_search_order("greedy"), SearchOrder::Greedy);
  EXPECT_EQ(to_string(SearchOrder::Greedy), "greedy");
}

TEST(SearchGrid, WeightedAStarExpandsLessAndStaysWithinItsWeight) {
  long c1 = 0, c3 = 0;
  const CSpaceProblem p1 = wall_problem(&c1), p3 = wall_problem(&c3);
  GridSearchOptions o;
  o.cells = 20;
  o.order = SearchOrder::AStar;
  const GridSearchResult a = grid_search(p1, o);
  o.astar_weight = 3.0;
  const GridSearchResult w = grid_search(p3, o);
  ASSERT_EQ(w.status, GridSearchResult::Status::Solved) << w.message;
  expect_valid_path(w, p3, o.cells);
  EXPECT_LT(w.cells_visited, a.cells_visited);
  EXPECT_LE(int(w.path.size()) - 2, 3 * bfs_steps(o.cells));
  o.astar_weight = 0.5;
  EXPECT_THROW(grid_search(p3, o), std::invalid_argument);
}

TEST(SearchGrid, RejectsIllFormedProblems) {
  long checks = 0;
  CSpaceProblem p = wall_problem(&checks);
  GridSearchOptions o;
  o.cells = 1;
  EXPECT_THROW(grid_search(p, o), std::invalid_argument);
  o.cells = 10;
  o.weights = {0.5, 0.6, 0.0};
  EXPECT_THROW(grid_search(p, o), std::invalid_argument);
}

TEST(PromisingIndex, WeightsAndValues) {
  const PromiseWeights w = PromiseWeights::parse("0.2,0.5,0.3");
  EXPECT_DOUBLE_EQ(w.comfort, 0.2);
  EXPECT_DOUBLE_EQ(w.free_space, 0.3);
  EXPECT_THROW(PromiseWeights::parse("0.5,0.6,0"), std::invalid_argument);
  EXPECT_THROW(PromiseWeights::parse("0.5,0.5"), std::invalid_argument);
  EXPECT_THROW(PromiseWeights::parse("a,b,c"), std::invalid_argument);
  EXPECT_THROW(PromiseWeights::parse("-0.5,1.5,0"), std::invalid_argument);
  EXPECT_DOUBLE_EQ(promising_index(w, false, 1, 1, 1), 0.0);
  EXPECT_DOUBLE_EQ(promising_index(w, true, 1, 1, 1), 1.0);
  EXPECT_DOUBLE_EQ(promising_index(w, true, 0.5, 0.2, 1.0), 0.2 * 0.5 + 0.5 * 0.2 + 0.3);
  EXPECT_DOUBLE_EQ(closeness(0.25, 1.0), 0.75);
  EXPECT_DOUBLE_EQ(closeness(2.0, 1.0), 0.0);
}

namespace {

// Unit square; the goal (0.8, 0.5) sits in a cup open to the right (walls on its left, top and
// bottom), the start far to its left: the start side's way straight at the goal ends at the
// cup's back wall. With `closed`, a fourth wall closes the cup. Checks counted; motions sampled
// every 0.005.
CSpaceProblem cup_problem(long* checks, bool closed) {
  CSpaceProblem p;
  p.lower = Eigen::Vector2d(0, 0);
  p.upper = Eigen::Vector2d(1, 1);
  p.start = Eigen::Vector2d(0.1, 0.5);
  const Eigen::Vector2d goal(0.8, 0.5);
  auto free_state = [closed](const Eigen::VectorXd& x) {
    const bool back = x[0] >= 0.65 && x[0] <= 0.7 && x[1] >= 0.3 && x[1] <= 0.7;
    const bool top = x[1] >= 0.65 && x[1] <= 0.7 && x[0] >= 0.65 && x[0] <= 0.95;
    const bool bottom = x[1] >= 0.3 && x[1] <= 0.35 && x[0] >= 0.65 && x[0] <= 0.95;
    const bool lid = closed && x[0] >= 0.9 && x[0] <= 0.95 && x[1] >= 0.3 && x[1] <= 0.7;
    return !(back || top || bottom || lid);
  };
  p.valid = [checks, free_state](const Eigen::VectorXd& x) {
    ++*checks;
    return free_state(x);
  };
  p.motion_valid = [checks, free_state](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / 0.005)));
    for (int k = 1; k < n; ++k) {
      ++*checks;
      if (!free_state(a + (b - a) * (double(k) / n))) return false;
    }
    return true;
  };
  p.goal_distance = [goal](const Eigen::VectorXd& x) { return (x - goal).norm(); };
  p.goal_state = Eigen::VectorXd(goal);
  return p;
}

GridSearchOptions cup_options(bool bidirectional) {
  GridSearchOptions o;
  o.cells = 20;
  o.weights = {0.0, 1.0, 0.0};
  o.lazy = true;
  o.anchor_at_start = true;
  o.connect_radius = 0.3;
  o.bidirectional = bidirectional;
  return o;
}

// The cup problem searched one way and bidirectionally, with the checks each spent.
struct CupRuns {
  long uni_checks = 0, bi_checks = 0;
  GridSearchResult uni, bi;
  CSpaceProblem pb;
  explicit CupRuns(bool closed) : pb(cup_problem(&bi_checks, closed)) {
    uni = grid_search(cup_problem(&uni_checks, closed), cup_options(false));
    bi = grid_search(pb, cup_options(true));
  }
};

}  // namespace

TEST(SearchGrid, BidirectionalJoinsBothTreesIntoOneFreePathRoundTheCup) {
  const CupRuns runs(false);
  const GridSearchResult& uni = runs.uni;
  const GridSearchResult& bi = runs.bi;
  const CSpaceProblem& pb = runs.pb;
  ASSERT_EQ(uni.status, GridSearchResult::Status::Solved) << uni.message;
  ASSERT_EQ(bi.status, GridSearchResult::Status::Solved) << bi.message;
  EXPECT_GT(bi.goal_tree_cells, 0);
  EXPECT_EQ(uni.goal_tree_cells, 0);
  // The joined path runs from the start state to the goal state, every pose and every straight
  // motion between consecutive poses collision-free (checked by an uncounted copy).
  long unused = 0;
  const CSpaceProblem oracle = cup_problem(&unused, false);
  ASSERT_GE(bi.path.size(), 3u);
  EXPECT_EQ((bi.path.front() - pb.start).norm(), 0.0);
  EXPECT_EQ((bi.path.back() - *pb.goal_state).norm(), 0.0);
  for (std::size_t i = 0; i < bi.path.size(); ++i) {
    EXPECT_TRUE(oracle.valid(bi.path[i])) << "pose " << i;
    if (i > 0) {
      EXPECT_TRUE(oracle.motion_valid(bi.path[i - 1], bi.path[i])) << "motion into pose " << i;
    }
  }
  // It has to go round the cup: some pose right of the cup's walls (x > 0.95).
  bool round = false;
  for (const auto& x : bi.path) round |= x[0] > 0.95;
  EXPECT_TRUE(round);
}

TEST(SearchGrid, BidirectionalProvesAnEnclosedGoalUnreachableFromItsSide) {
  const CupRuns runs(true);
  const GridSearchResult& uni = runs.uni;
  const GridSearchResult& bi = runs.bi;
  EXPECT_EQ(uni.status, GridSearchResult::Status::NoPath);
  EXPECT_EQ(bi.status, GridSearchResult::Status::NoPath);
  // One way, every cell outside the closed cup is searched; the goal tree drains inside it (at
  // most the 4 x 6 cells between the walls) and that ends the search.
  EXPECT_GT(uni.cells_visited, 250);
  EXPECT_LT(bi.goal_tree_cells, 25);
  EXPECT_LT(runs.bi_checks, runs.uni_checks);
}

TEST(SearchGrid, GoalTreeWaitsUntilTheStartTreeStopsComingCloser) {
  // Open plane: the start tree comes closer with every expansion and reaches the goal alone.
  long checks = 0;
  CSpaceProblem p = cup_problem(&checks, false);
  p.valid = [](const Eigen::VectorXd&) { return true; };
  p.motion_valid = [](const Eigen::VectorXd&, const Eigen::VectorXd&) { return true; };
  GridSearchOptions o = cup_options(true);
  o.connect_radius = 0.0;  // no shortcut to the goal: it has to be reached by steps
  o.bidirectional_after = 3;
  const GridSearchResult later = grid_search(p, o);
  ASSERT_EQ(later.status, GridSearchResult::Status::Solved);
  EXPECT_EQ(later.goal_tree_cells, 0);
  o.bidirectional_after = 0;  // both trees from the first expansion: they meet in the middle
  const GridSearchResult at_once = grid_search(p, o);
  ASSERT_EQ(at_once.status, GridSearchResult::Status::Solved);
  EXPECT_GT(at_once.goal_tree_cells, 0);
  EXPECT_EQ((at_once.path.back() - *p.goal_state).norm(), 0.0);
}
