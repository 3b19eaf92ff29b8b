// The trap scene (data/scenes/trap_box.json): the right hand inside a box open only towards the
// figure, the goal above the lid. Plain descent towards the goal gets stuck under the lid; the
// random walk and then the lazy grid search are tried, as in the paper's section 4.4.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "posture/kinematics.hpp"
#include "posture/local_minimum.hpp"
#include "posture/random_walk.hpp"
#include "posture/reach.hpp"

using namespace posture;

namespace {

struct Trap {
  Figure figure = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  Scene scene = load_scene(POSTURE_DATA_DIR "/scenes/trap_box.json");
  std::vector<int> dofs;
  std::vector<bool> mask, moving;
  Eigen::VectorXd q0;
  Eigen::Vector3d goal{0.57, -0.18, 1.55};
  int site = -1;
  Trap() {
    for (const char* n : {"right_shoulder_flex", "right_shoulder_abduct", "right_elbow_flex"}) dofs.push_back(figure.dof_id(n));
    mask.assign(std::size_t(figure.dof_count()), false);
    for (int k : dofs) mask[std::size_t(k)] = true;
    moving.assign(std::size_t(figure.segment_count()), false);
    for (int s = 0; s < figure.segment_count(); ++s)
      for (int k : dofs) moving[std::size_t(s)] = moving[std::size_t(s)] || figure.is_ancestor(figure.dof_segment(k), s);
    q0 = figure.neutral();
    q0[dofs[0]] = 1.2;
    q0[dofs[1]] = 0.0;
    q0[dofs[2]] = 0.0;
    site = figure.site_index("right_palm");
  }
  BodyProximityOptions options() const {
    BodyProximityOptions o;
    o.moving_dofs = dofs;
    return o;
  }
  // Reactive reaching: descend on potential + 0.5 * |palm - goal|^2.
  DescentTerm goal_term() const {
    return [this](const KinematicsData& d, Eigen::VectorXd& g) {
      const Eigen::Vector3d e = site_position(figure, d, site) - goal;
      const Eigen::Matrix3Xd J = point_jacobian(figure, d, figure.sites[std::size_t(site)].segment,
                                                figure.sites[std::size_t(site)].position);
      g = J.transpose() * e;
      return 0.5 * e.squaredNorm();
    };
  }
  double goal_distance(const Eigen::VectorXd& q) const {
    KinematicsData d(figure);
    forward_kinematics(figure, d, q);
    return (site_position(figure, d, site) - goal).norm();
  }
};

DescentOptions reach_descent() {
  DescentOptions o;
  o.pose_weight = 0.0;
  o.max_iterations = 300;
  return o;
}

// Whether every pose of the straight motion a -> b, sampled every `resolution` rad (max-norm),
// is free (a excluded).
bool motion_free(BodyProximity& body, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double resolution) {
  const int n = std::max(1, int(std::ceil((b - a).cwiseAbs().maxCoeff() / resolution)));
  for (int k = 1; k <= n; ++k)
    if (!body.evaluate(a + (b - a) * (double(k) / n)).free) return false;
  return true;
}

// The walks of these tests: 6 of amplitude 0.3 rad, seed 7, each descending as reach_descent().
RandomWalkOptions trap_walks() {
  RandomWalkOptions wo;
  wo.max_walks = 6;
  wo.amplitude = 0.3;
  wo.seed = 7;
  wo.descent = reach_descent();
  return wo;
}

}  // namespace

TEST(EscapeTrap, DescentAloneStaysStuckUnderTheLid) {
  Trap t;
  BodyProximity body(t.figure, &t.scene, t.options(), &t.moving, &t.q0);
  ASSERT_TRUE(body.evaluate(t.q0).free);
  const DescentResult d = descend(body, t.q0, t.q0, &t.mask, reach_descent(), t.goal_term());
  EXPECT_TRUE(d.stalled || d.budget_exhausted);
  EXPECT_GT(t.goal_distance(d.q), 0.15) << "descent should not get out of the box";
  KinematicsData kd(t.figure);
  forward_kinematics(t.figure, kd, d.q);
  EXPECT_LT(site_position(t.figure, kd, t.site).z(), 1.36) << "the hand stays below the lid";
  ProgressMonitor m(0.05, 1e-3, 2);
  m.update(t.goal_distance(d.q));
  m.update(t.goal_distance(d.q));
  EXPECT_TRUE(m.update(t.goal_distance(d.q)));  // no progress: a local minimum
}

TEST(EscapeTrap, WalkThenSearchFreesTheHand) {
  Trap t;
  BodyProximity body(t.figure, &t.scene, t.options(), &t.moving, &t.q0);
  const DescentResult stuck = descend(body, t.q0, t.q0, &t.mask, reach_descent(), t.goal_term());
  const double tol = 0.05;

  RandomWalkOptions wo;
  wo.max_walks = 6;
  wo.amplitude = 0.3;
  wo.seed = 7;
  wo.descent = reach_descent();
  auto escaped = [&](const DescentResult& r) { return r.free && t.goal_distance(r.q) <= tol; };
  auto score = [&](const DescentResult& r) { return t.goal_distance(r.q) + (r.free ? 0.0 : 1.0); };
  const RandomWalkResult w = random_walk(body, stuck.q, stuck.q, &t.mask, wo, escaped, score, t.goal_term());
  EXPECT_LE(w.walks, wo.max_walks);  // bounded
  std::string which = w.success ? "random_walk" : "";

  GridSearchResult s;
  if (!w.success) {
    Eigen::VectorXd lo(3), hi(3);
    lo << -0.3, -0.3, 0.0;
    hi << 2.4, 1.2, 2.4;
    ReachProblem rp = make_reach_problem(t.figure, body, t.site, t.goal, tol, t.dofs, lo, hi, stuck.q);
    GridSearchOptions go;
    go.cells = 12;
    go.weights = {0.0, 1.0, 0.0};
    s = grid_search(rp.problem, go);
    ASSERT_EQ(s.status, GridSearchResult::Status::Solved) << s.message;
    for (const auto& x : s.path) EXPECT_TRUE(body.evaluate(rp.to_full(x)).free);
    // Every step of the path is collision-free at a fine resolution.
    for (std::size_t i = 1; i < s.path.size(); ++i)
      for (int k = 1; k < 20; ++k)
        EXPECT_TRUE(body.evaluate(rp.to_full(s.path[i - 1] + (s.path[i] - s.path[i - 1]) * (k / 20.0))).free);
    EXPECT_LE(t.goal_distance(rp.to_full(s.path.back())), tol);
    which = "search";
    std::cout << "[trap] freed by the search: " << s.cells_visited << " cells visited, " << s.cells_checked
              << " checked of " << s.grid_cells << "\n";
  } else {
    std::cout << "[trap] freed by the random walk after " << w.walks << " walks\n";
  }
  EXPECT_FALSE(which.empty());
}

TEST(EscapeTrap, SameSeedSameWalk) {
  Trap t;
  BodyProximity body(t.figure, &t.scene, t.options(), &t.moving, &t.q0);
  const DescentResult stuck = descend(body, t.q0, t.q0, &t.mask, reach_descent(), t.goal_term());
  RandomWalkOptions wo;
  wo.max_walks = 3;
  wo.amplitude = 0.3;
  wo.descent = reach_descent();
  wo.descent.max_iterations = 40;
  wo.seed = 11;
  const RandomWalkResult a = random_walk(body, stuck.q, stuck.q, &t.mask, wo, {}, {}, t.goal_term());
  const RandomWalkResult b = random_walk(body, stuck.q, stuck.q, &t.mask, wo, {}, {}, t.goal_term());
  EXPECT_EQ(a.walks, b.walks);
  EXPECT_EQ((a.best.q - b.best.q).cwiseAbs().maxCoeff(), 0.0);
  wo.seed = 12;
  const RandomWalkResult c = random_walk(body, stuck.q, stuck.q, &t.mask, wo, {}, {}, t.goal_term());
  EXPECT_GT((a.best.q - c.best.q).cwiseAbs().maxCoeff(), 0.0);
}


TEST(EscapeTrap, WalkReturnsTheCheckedPathItTook) {
  Trap t;
  BodyProximity body(t.figure, &t.scene, t.options(), &t.moving, &t.q0);
  // The walk starts from the free start pose inside the box (the descent's stuck pose grazes the
  // lid, and every move from a colliding pose would be refused). Segments are checked every
  // 0.05 rad while walking; verified here again, and every 0.01 rad.
  DescentResult stuck;
  stuck.q = t.q0;
  ASSERT_TRUE(body.evaluate(t.q0).free);
  auto segment_free = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, double resolution) {
    return motion_free(body, a, b, resolution);
  };
  RandomWalkOptions wo = trap_walks();
  wo.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return segment_free(a, b, 0.05); };
  const double tol = 0.05;
  auto escaped = [&](const DescentResult& r) { return r.free && t.goal_distance(r.q) <= tol; };
  auto score = [&](const DescentResult& r) { return t.goal_distance(r.q) + (r.free ? 0.0 : 1.0); };
  const RandomWalkResult w = random_walk(body, stuck.q, stuck.q, &t.mask, wo, escaped, score, t.goal_term());
  ASSERT_GE(w.path.size(), 2u);
  EXPECT_EQ((w.path.front() - stuck.q).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((w.path.back() - w.best.q).cwiseAbs().maxCoeff(), 0.0);
  int bad = 0;
  for (std::size_t i = 1; i < w.path.size(); ++i) {
    // Only the walked DOFs move.
    for (int k = 0; k < t.figure.dof_count(); ++k)
      if (!t.mask[std::size_t(k)]) {
        EXPECT_EQ(w.path[i][k], stuck.q[k]);
      }
    EXPECT_TRUE(segment_free(w.path[i - 1], w.path[i], 0.05)) << "segment " << i;
    bad += segment_free(w.path[i - 1], w.path[i], 0.01) ? 0 : 1;
  }
  if (w.success) {
    EXPECT_LE(t.goal_distance(w.best.q), tol);
  }
  std::cout << "[trap] walk path: " << w.path.size() << " poses, " << w.walks << " walks, " << w.truncated_walks
            << " cut at a colliding segment, escaped: " << (w.success ? "yes" : "no") << "; segments grazing at 0.01 rad: "
            << bad << "\n";
}

// DescentOptions::visit sees the start and every accepted iterate, and stops the descent where it
// says so: the iterates before are those of the descent without it.
TEST(EscapeTrap, DescentVisitStopsWhereToldAndChangesNothingBefore) {
  Trap t;
  BodyProximity body(t.figure, &t.scene, t.options(), &t.moving, &t.q0);
  DescentOptions o = reach_descent();
  o.max_iterations = 40;
  std::vector<Eigen::VectorXd> plain_trace;
  o.trace = &plain_trace;
  const DescentResult plain = descend(body, t.q0, t.q0, &t.mask, o, t.goal_term());
  ASSERT_GE(plain_trace.size(), 6u);
  EXPECT_FALSE(plain.stopped);

  std::vector<Eigen::VectorXd> seen, trace;
  o.trace = &trace;
  o.visit = [&](const Eigen::VectorXd& q, const TracedMeasure& m) {
    EXPECT_EQ(m.free, body.evaluate(q).free);  // the descent's own measure of q
    seen.push_back(q);
    return true;
  };
  const DescentResult all = descend(body, t.q0, t.q0, &t.mask, o, t.goal_term());
  ASSERT_EQ(seen.size(), plain_trace.size() + 1);
  EXPECT_EQ((seen.front() - t.figure.clamp(t.q0)).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(trace.size(), plain_trace.size());
  for (std::size_t k = 0; k < trace.size(); ++k) {
    EXPECT_EQ((trace[k] - plain_trace[k]).cwiseAbs().maxCoeff(), 0.0) << k;
    EXPECT_EQ((seen[k + 1] - plain_trace[k]).cwiseAbs().maxCoeff(), 0.0) << k;
  }
  EXPECT_EQ((all.q - plain.q).cwiseAbs().maxCoeff(), 0.0);

  // Told to stop at the third iterate: the first three, and it ends there.
  seen.clear();
  trace.clear();
  o.visit = [&](const Eigen::VectorXd& q, const TracedMeasure&) {
    seen.push_back(q);
    return seen.size() < 4;
  };
  const long before = body.evaluations();
  const DescentResult cut = descend(body, t.q0, t.q0, &t.mask, o, t.goal_term());
  const long used = body.evaluations() - before;
  EXPECT_TRUE(cut.stopped);
  ASSERT_EQ(trace.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ((trace[k] - plain_trace[k]).cwiseAbs().maxCoeff(), 0.0) << k;
  EXPECT_EQ((cut.q - plain_trace[2]).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(cut.iterations, 3);
  EXPECT_LT(used, long(plain_trace.size()));  // fewer evaluations than the whole descent's iterates
  // Told to stop at the start: no iteration.
  o.visit = [](const Eigen::VectorXd&, const TracedMeasure&) { return false; };
  trace.clear();
  const DescentResult none = descend(body, t.q0, t.q0, &t.mask, o, t.goal_term());
  EXPECT_TRUE(none.stopped);
  EXPECT_EQ(none.iterations, 0);
  EXPECT_TRUE(trace.empty());
}

// A walk whose motions are checked with the descent's measures (motion_valid_measured) checks
// each segment as the descent makes it and stops the descent at the first blocked one: the same
// walks, path and end as checking the finished descent's path (motion_valid), with fewer
// evaluations when a walk is cut.
TEST(EscapeTrap, WalkStopsEachDescentAtItsFirstBlockedSegment) {
  Trap t;
  auto run = [&](bool measured, long& evaluations) {
    BodyProximity body(t.figure, &t.scene, t.options(), &t.moving, &t.q0);
    auto segment_free = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return motion_free(body, a, b, 0.05); };
    RandomWalkOptions wo = trap_walks();
    wo.descent.max_iterations = 30;
    if (measured)
      wo.motion_valid_measured = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, const TracedMeasure&) {
        return segment_free(a, b);
      };
    else
      wo.motion_valid = segment_free;
    auto escaped = [&](const DescentResult& r) { return r.free && t.goal_distance(r.q) <= 0.05; };
    auto score = [&](const DescentResult& r) { return t.goal_distance(r.q) + (r.free ? 0.0 : 1.0); };
    RandomWalkResult w = random_walk(body, t.q0, t.q0, &t.mask, wo, escaped, score, t.goal_term());
    evaluations = body.evaluations();
    return w;
  };
  long after_n = 0, checked_n = 0;
  const RandomWalkResult after = run(false, after_n), checked = run(true, checked_n);
  EXPECT_EQ(checked.success, after.success);
  EXPECT_EQ(checked.walks, after.walks);
  EXPECT_EQ(checked.truncated_walks, after.truncated_walks);
  ASSERT_GT(after.truncated_walks, 0);
  ASSERT_EQ(checked.path.size(), after.path.size());
  for (std::size_t i = 0; i < after.path.size(); ++i)
    EXPECT_EQ((checked.path[i] - after.path[i]).cwiseAbs().maxCoeff(), 0.0) << i;
  EXPECT_EQ((checked.best.q - after.best.q).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT(checked_n, after_n);
  std::cout << "[trap] walk with segments checked as made: " << checked_n << " evaluations, after each descent: " << after_n
            << " (" << after.walks << " walks, " << after.truncated_walks << " cut)\n";
}
