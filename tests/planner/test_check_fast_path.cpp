// A collision check's fast path against the straightforward one (ProximityOptions::
// full_recompute): the same pairs measured, in the same order, with the same distances,
// potentials, forces and gradient to the last bit, on seeded random poses of the shipped figure
// in shipped scenes (moving DOFs with the rest frozen, the whole figure, the sensor model, support
// touches allowed); and update_kinematics against forward_kinematics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>

#include "posture/avoidance_model.hpp"
#include "posture/kinematics_update.hpp"

using namespace posture;

namespace {

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
template <class M>
bool same(const M& a, const M& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same(a.data()[i], b.data()[i])) return false;
  return true;
}
bool same(const Pose& a, const Pose& b) { return same(a.matrix(), b.matrix()); }

// Every field of the two evaluations and reports, bit for bit; the first difference, or "".
std::string difference(const BodyEvaluation& a, const BodyEvaluation& b, const ProximityReport& ra,
                       const ProximityReport& rb) {
  if (!same(a.potential, b.potential)) return "potential";
  if (!same(a.clearance, b.clearance)) return "clearance";
  if (a.free != b.free) return "free";
  if (a.closest_pair != b.closest_pair) return "closest_pair";
  if (a.near.size() != b.near.size()) return "near count";
  for (std::size_t i = 0; i < a.near.size(); ++i) {
    const NearPair &x = a.near[i], &y = b.near[i];
    if (x.kind != y.kind || !same(x.distance, y.distance) || !same(x.point, y.point) ||
        !same(x.other_point, y.other_point) || x.obstacle != y.obstacle || x.part.segment != y.part.segment ||
        x.other.segment != y.other.segment || !same(x.part.segment_pose, y.part.segment_pose) ||
        !same(x.part.shape.pose, y.part.shape.pose) || !same(x.other.shape.pose, y.other.shape.pose))
      return "near pair " + std::to_string(i);
  }
  if (!same(ra.potential, rb.potential) || !same(ra.min_distance, rb.min_distance)) return "report totals";
  if (ra.narrow_phase_calls != rb.narrow_phase_calls) return "narrow_phase_calls";
  if (ra.shape_potential != rb.shape_potential) return "shape_potential";
  if (ra.shape_min_distance != rb.shape_min_distance) return "shape_min_distance";
  if (ra.terms.size() != rb.terms.size()) return "term count";
  for (std::size_t i = 0; i < ra.terms.size(); ++i) {
    const ProximityTerm &x = ra.terms[i], &y = rb.terms[i];
    if (x.kind != y.kind || x.shape != y.shape || x.other != y.other || !same(x.distance, y.distance) ||
        !same(x.potential, y.potential) || !same(x.point, y.point) || !same(x.other_point, y.other_point) ||
        !same(x.potential_point, y.potential_point))
      return "term " + std::to_string(i);
  }
  if (ra.forces.size() != rb.forces.size()) return "force count";
  for (std::size_t i = 0; i < ra.forces.size(); ++i)
    if (ra.forces[i].shape != rb.forces[i].shape || !same(ra.forces[i].point, rb.forces[i].point) ||
        !same(ra.forces[i].force, rb.forces[i].force))
      return "force " + std::to_string(i);
  return "";
}

struct Case {
  std::string scene;
  std::vector<std::string> dofs;  // moving DOFs; empty: the whole figure
  std::string distance = "analytic";
  int poses = 400;
  bool touches = false;           // the chair allowed under the pelvis and thighs
};

// Compares `c.poses` evaluations (every third with the gradient); returns the share of poses
// whose check measured at least one pair (so the comparison is not of empty reports).
double compare(const Case& c, std::uint64_t seed) {
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Scene scene = load_scene(POSTURE_DATA_DIR "/scenes/" + c.scene);
  std::vector<int> dofs;
  for (const auto& n : c.dofs) dofs.push_back(f.dof_id(n));
  BodyProximityOptions o;
  o.distance = c.distance;
  o.moving_dofs = dofs;
  o.penetration_weight = 100.0;
  o.near_within = 0.01;
  BodyProximityOptions ref = o;
  ref.proximity.full_recompute = true;
  const std::vector<bool> moving = moving_segments(f, dofs);
  const Eigen::VectorXd q0 = f.neutral();
  const bool part = !dofs.empty();
  BodyProximity fast(f, &scene, o, part ? &moving : nullptr, part ? &q0 : nullptr);
  BodyProximity slow(f, &scene, ref, part ? &moving : nullptr, part ? &q0 : nullptr);
  if (c.touches) {
    std::vector<AllowedTouch> t;
    for (const char* s : {"pelvis", "left_thigh", "right_thigh"}) t.push_back({f.segment(s), "chair", 0.015});
    fast.set_allowed_touches(t);
    slow.set_allowed_touches(t);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<std::string> body = {"left_shoulder_flex", "left_shoulder_abduct", "left_elbow_flex",
                                         "right_shoulder_flex", "right_shoulder_abduct", "right_elbow_flex",
                                         "lumbar_lower_flex", "neck_flex", "right_index_mcp_flex"};
  Eigen::VectorXd q = q0;
  int measured = 0;
  for (int k = 0; k < c.poses; ++k) {
    if (k % 5 != 4) {  // every fifth pose is the last one again
      if (part) {
        for (int d : dofs) q[d] = f.q_min()[d] + u(rng) * (f.q_max()[d] - f.q_min()[d]);
        if (k % 7 == 3) q[f.dof_id("lumbar_lower_flex")] = 0.2 * u(rng);  // a frozen DOF moves: its shapes do not
      } else {
        q = q0;
        if (c.touches) q[2] = -0.05;  // lowered a little: the thighs and pelvis meet the chair
        for (const auto& n : body) q[f.dof_id(n)] += 0.6 * (u(rng) - 0.5);
        q = f.clamp(q);
      }
    }
    BodyEvaluation a, b;
    Eigen::VectorXd ga, gb;
    if (k % 3 == 0) {
      a = fast.evaluate(q, ga);
      b = slow.evaluate(q, gb);
    } else {
      a = fast.evaluate(q);
      b = slow.evaluate(q);
    }
    const std::string d = difference(a, b, fast.report(), slow.report());
    EXPECT_EQ(d, "") << c.scene << " pose " << k;
    if (!d.empty()) return 0.0;
    EXPECT_TRUE(same(ga, gb)) << c.scene << " gradient, pose " << k;
    for (int s = 0; s < f.segment_count(); ++s)
      EXPECT_TRUE(same(fast.kinematics().world[std::size_t(s)], slow.kinematics().world[std::size_t(s)]));
    EXPECT_TRUE(same(fast.kinematics().com, slow.kinematics().com));
    for (std::size_t i = 0; i < fast.report().terms.size(); ++i)
      EXPECT_TRUE(same(fast.shape(fast.report().terms[i].shape).pose, slow.shape(slow.report().terms[i].shape).pose));
    measured += fast.report().narrow_phase_calls > 0 ? 1 : 0;  // pairs measured (since session 16 those beyond the horizon give no term)
  }
  EXPECT_EQ(fast.evaluations(), slow.evaluations());
  return double(measured) / c.poses;
}

const std::vector<std::string> kArm4 = {"right_shoulder_flex", "right_shoulder_abduct", "right_shoulder_rotate",
                                        "right_elbow_flex"};

}  // namespace

TEST(CheckFastPath, TrapArmFourDofsMatchesFullRecompute) {
  EXPECT_GT(compare({"trap_box.json", kArm4, "analytic", 1500}, 1), 0.3);
}

TEST(CheckFastPath, TrapArmFiveDofsMatchesFullRecompute) {
  std::vector<std::string> d = kArm4;
  d.push_back("right_forearm_pronate");
  EXPECT_GT(compare({"trap_box.json", d, "analytic", 1000}, 2), 0.3);
}

TEST(CheckFastPath, WholeFigureMatchesFullRecompute) {
  EXPECT_GT(compare({"trap_box.json", {}, "analytic", 300}, 3), 0.9);
  EXPECT_GT(compare({"table_reach.json", {}, "analytic", 300}, 4), 0.9);
}

TEST(CheckFastPath, SeatedWithAllowedTouchesMatchesFullRecompute) {
  EXPECT_GT(compare({"chair_low_beam.json", {}, "analytic", 40, true}, 5), 0.9);
}

TEST(CheckFastPath, SensorModelMatchesFullRecompute) {
  EXPECT_GT(compare({"trap_box.json", kArm4, "sensor", 300}, 6), 0.3);
}

TEST(CheckFastPath, UpdateKinematicsMatchesForwardKinematics) {
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  KinematicsData full(f), part(f);
  std::vector<char> scratch;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> dof(0, f.dof_count() - 1);
  Eigen::VectorXd q = f.neutral();
  forward_kinematics(f, part, q);
  for (int k = 0; k < 2000; ++k) {
    const int moves = 1 + k % 4;  // a few DOFs at a time, anywhere in the tree (the root's too)
    for (int m = 0; m < moves; ++m) {
      const int d = dof(rng);
      q[d] = f.q_min()[d] + u(rng) * (f.q_max()[d] - f.q_min()[d]);
    }
    if (k % 11 == 0) q[dof(rng)] = -0.0;  // a signed zero is a change of bits
    forward_kinematics(f, full, q);
    update_kinematics(f, part, q, scratch);
    for (int s = 0; s < f.segment_count(); ++s) {
      ASSERT_TRUE(same(full.world[std::size_t(s)], part.world[std::size_t(s)])) << "pose " << k << " segment " << s;
      ASSERT_TRUE(same(full.com_world[std::size_t(s)], part.com_world[std::size_t(s)]));
    }
    for (int d = 0; d < f.dof_count(); ++d) {
      ASSERT_TRUE(same(full.axis[std::size_t(d)], part.axis[std::size_t(d)]));
      ASSERT_TRUE(same(full.anchor[std::size_t(d)], part.anchor[std::size_t(d)]));
    }
    ASSERT_TRUE(same(full.com, part.com));
    ASSERT_TRUE(same(full.q, part.q));
  }
}

// BodyProximity::check against evaluate on poses near the walls of the trap scene (bisected
// between a free and a colliding random pose, so most lie within a few mm of contact): the same
// free verdict on every pose (a loose answer within its tolerance of the verdict is measured
// again), never free below -tolerance, and, when free, a lower bound on every measured pair's
// distance (floor included) that is at most `tolerance` (+ the solvers' 1e-5) below the smaller
// of that distance and `need`; and against a check that measures every pair in full
// (check_stop_above off): the same verdict, calls and bound to the bit, while some of the pairs'
// narrow phase stops once they are certified farther apart than the bound wants.
namespace {

struct NearWall {
  int poses = 0, near = 0, ambiguous = 0;  // near: |clearance| < 5 mm; ambiguous: within the band of the verdict
  std::size_t calls = 0, stopped = 0;       // the checks' narrow-phase calls, and those stopped above the bound
};

std::vector<int> dof_ids(const Figure& f, const std::vector<std::string>& names) {
  std::vector<int> dofs;
  for (const auto& n : names) dofs.push_back(f.dof_id(n));
  return dofs;
}

NearWall check_near_walls(const std::vector<std::string>& dof_names, std::uint64_t seed, int pairs) {
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Scene scene = load_scene(POSTURE_DATA_DIR "/scenes/trap_box.json");
  const std::vector<int> dofs = dof_ids(f, dof_names);
  BodyProximityOptions o;
  o.moving_dofs = dofs;
  o.penetration_tolerance = 1e-3;
  const std::vector<bool> moving = moving_segments(f, dofs);
  const Eigen::VectorXd q0 = f.neutral();
  BodyProximityOptions o_full = o;
  o_full.check_stop_above = false;
  BodyProximity exact(f, &scene, o, &moving, &q0), loose(f, &scene, o, &moving, &q0), full(f, &scene, o_full, &moving, &q0);
  const double tol = o.check_tolerance, slack = tol + 2e-5;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_pose = [&] {
    Eigen::VectorXd q = q0;
    for (int d : dofs) q[d] = f.q_min()[d] + u(rng) * (f.q_max()[d] - f.q_min()[d]);
    return q;
  };
  NearWall out;
  const double needs[] = {std::numeric_limits<double>::infinity(), 0.03, 0.01, 0.002, 0.0};
  auto compare = [&](const Eigen::VectorXd& q) {
    const BodyEvaluation e = exact.evaluate(q);
    double d = std::min(e.clearance, o.proximity.horizon);
    for (const ProximityTerm& t : exact.report().terms) d = std::min(d, t.distance);
    ++out.poses;
    out.near += std::fabs(e.clearance) < 5e-3 ? 1 : 0;
    out.ambiguous += std::fabs(e.clearance + o.penetration_tolerance) < slack ? 1 : 0;
    for (const double need : needs) {
      const BodyCheck c = loose.check(q, need);
      out.calls += c.narrow_phase_calls;
      out.stopped += c.stopped_calls;
      EXPECT_LE(c.stopped_calls, c.narrow_phase_calls);
      const BodyCheck m = full.check(q, need);  // every pair measured: the same verdict and bound to the bit
      EXPECT_EQ(m.stopped_calls, 0u);
      EXPECT_EQ(m.narrow_phase_calls, c.narrow_phase_calls);
      EXPECT_EQ(c.free, m.free);
      EXPECT_TRUE(same(c.lower_bound, m.lower_bound)) << c.lower_bound << " vs " << m.lower_bound << ", need " << need;
      EXPECT_EQ(c.free, e.free) << "clearance " << e.clearance << ", need " << need;
      if (e.clearance < -o.penetration_tolerance) {
        EXPECT_FALSE(c.free) << "clearance " << e.clearance;
      }
      if (!c.free || !e.free) continue;
      EXPECT_LE(c.lower_bound, d + 1e-12) << "need " << need;
      EXPECT_GE(c.lower_bound, std::min(d, need) - slack) << "need " << need;
    }
    return e.free;
  };
  for (int k = 0; k < pairs; ++k) {
    Eigen::VectorXd a = random_pose(), b = random_pose();
    bool fa = compare(a), fb = compare(b);
    if (fa == fb) continue;
    if (!fa) std::swap(a, b);
    for (int step = 0; step < 14; ++step) {  // a free, b colliding
      const Eigen::VectorXd m = 0.5 * (a + b);
      (compare(m) ? a : b) = m;
    }
  }
  EXPECT_EQ(loose.evaluations(), exact.evaluations() * long(std::size(needs)));
  return out;
}

}  // namespace

TEST(CheckFastPath, LooseCheckGivesTheExactVerdictNearWalls) {
  const NearWall w = check_near_walls(kArm4, 11, 300);
  EXPECT_GT(w.near, w.poses / 4);  // the comparison is mostly of poses near contact
  EXPECT_GT(w.ambiguous, 0);       // and some within the tolerance band of the verdict
  // The narrow phase stopped (DistanceRequest::stop_above) on pairs certified farther apart than
  // the bound wants, the verdicts and bounds above unchanged by it.
  EXPECT_GT(w.stopped, w.calls / 10);
  std::cout << "[stop_above] " << w.poses << " poses, narrow-phase calls " << w.calls << ", stopped " << w.stopped << "\n";
}

TEST(CheckFastPath, LooseCheckGivesTheExactVerdictNearWallsFiveDofs) {
  std::vector<std::string> d = kArm4;
  d.push_back("right_forearm_pronate");
  const NearWall w = check_near_walls(d, 12, 200);
  EXPECT_GT(w.near, w.poses / 4);
  EXPECT_GT(w.stopped, w.calls / 10);
  std::cout << "[stop_above] " << w.poses << " poses, narrow-phase calls " << w.calls << ", stopped " << w.stopped << "\n";
}

// BodyProximity::evaluate with `within` (the descent's measure_within) against evaluate on poses
// near the walls of the trap scene (bisected between a free and a colliding random pose, so
// many penetrate or lie within the part–part potential's reach): the same potential, gradient
// and verdict to the bit, the clearance capped at `within` (raised to pair_margin), and fewer
// narrow-phase calls.
TEST(CheckFastPath, EvaluateWithinKeepsPotentialGradientAndVerdict) {
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Scene scene = load_scene(POSTURE_DATA_DIR "/scenes/trap_box.json");
  const std::vector<int> dofs = dof_ids(f, kArm4);
  BodyProximityOptions o;
  o.moving_dofs = dofs;
  o.penetration_weight = 100.0;
  const std::vector<bool> moving = moving_segments(f, dofs);
  std::vector<bool> mask(std::size_t(f.dof_count()), false);
  for (int d : dofs) mask[std::size_t(d)] = true;
  const Eigen::VectorXd q0 = f.neutral();
  BodyProximity all(f, &scene, o, &moving, &q0), near(f, &scene, o, &moving, &q0);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_pose = [&] {
    Eigen::VectorXd q = q0;
    for (int d : dofs) q[d] = f.q_min()[d] + u(rng) * (f.q_max()[d] - f.q_min()[d]);
    return q;
  };
  const double withins[] = {0.0, 0.003, 0.01, 0.02, 0.05};
  int poses = 0, pushed = 0;
  std::size_t calls_all = 0, calls_near = 0;
  auto compare = [&](const Eigen::VectorXd& q) {
    Eigen::VectorXd g, gw;
    const BodyEvaluation e = all.evaluate(q, g, &mask);
    const std::size_t n_all = all.report().narrow_phase_calls;
    ++poses;
    pushed += e.potential > 0 ? 1 : 0;
    for (const double within : withins) {
      const BodyEvaluation w = near.evaluate(q, gw, &mask, within);
      EXPECT_TRUE(same(w.potential, e.potential)) << "within " << within;
      EXPECT_EQ(w.free, e.free) << "within " << within;
      EXPECT_TRUE(same(gw, g)) << "within " << within;
      const double cap = std::max(within, o.proximity.pair_margin);
      EXPECT_TRUE(same(w.clearance, std::min(e.clearance, cap))) << "within " << within << ": " << w.clearance << " vs " << e.clearance;
      EXPECT_LE(near.report().narrow_phase_calls, n_all);
      calls_all += n_all;
      calls_near += near.report().narrow_phase_calls;
    }
    return e.free;
  };
  for (int k = 0; k < 150; ++k) {
    Eigen::VectorXd a = random_pose(), b = random_pose();
    const bool fa = compare(a), fb = compare(b);
    if (fa == fb) continue;
    if (!fa) std::swap(a, b);
    for (int step = 0; step < 12; ++step) {  // a free, b colliding
      const Eigen::VectorXd m = 0.5 * (a + b);
      (compare(m) ? a : b) = m;
    }
  }
  EXPECT_GT(pushed, poses / 10);  // many poses with a potential (penetrating or part–part close)
  EXPECT_LT(double(calls_near), 0.8 * double(calls_all));
  std::cout << "[within] " << poses << " poses, " << pushed << " with a potential; narrow-phase calls " << calls_near
            << " of " << calls_all << "\n";
}
