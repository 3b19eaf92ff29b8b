// The escape and reach suites: seeded problem generators and the planning methods on them.
#include "posture/bench_planning.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <iterator>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>
#include <time.h>
#include <unordered_map>
#include <limits>

#include "posture/avoidance_model.hpp"
#include "posture/bench_clearance.hpp"
#include "posture/bench_sweep.hpp"
#include "posture/bench_witness.hpp"
#include "posture/descent.hpp"
#include "posture/grid_search.hpp"
#include "posture/kinematics.hpp"
#include "posture/link_retreat.hpp"
#include "posture/random_walk.hpp"
#include "posture/statics.hpp"
#include "posture/support.hpp"

namespace posture::bench {
namespace {

using Clock = std::chrono::steady_clock;

/// This thread's CPU time (s): a run's cost apart from the other threads and processes sharing
/// the machine (results.csv `cpu_time_s`).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

const char* const kFamilies[] = {"box", "pillar", "shelf", "bars", "back"};

}  // namespace

BodyProximityOptions checker_options(const std::vector<int>& dofs) {
  BodyProximityOptions o;
  o.moving_dofs = dofs;
  o.distance = "analytic";
  o.penetration_tolerance = 1e-3;
  o.penetration_weight = 100.0;  // descent: keep penetrations well below the 1 mm tolerance
  return o;
}

namespace {

/// The shared checker of a problem: BodyProximity over the moving segments, the rest frozen.
/// With `certify` (the planning runs; never the generator), states are checked by GroupProximity
/// (bench_clearance.hpp: BodyProximity::check's verdict, with a clearance per certificate group
/// and one for the moving pairs), a state measured once is recalled instead of checked again (the
/// same pose gives the same answer), and segment_free proves samples free by the per-group swept
/// bound (bench_sweep.hpp) where a measured neighbour leaves room.
struct Checker {
  Checker(const Figure& f, const PlanningProblem& p, bool certify_motions = false)
      : problem(&p), moving(posture::moving_segments(f, p.dofs)), body(f, &p.scene, checker_options(p.dofs), &moving, &p.q_base),
        certify(certify_motions) {
    if (certify) {
      const CertificateGroups groups = certificate_groups(f, p.dofs, moving);
      sweep = sweep_bound(f, p.dofs, moving, groups);
      if (sweep.entries() == 0) sweep.levers = Eigen::MatrixXd::Constant(groups.count + 1, Eigen::Index(p.dofs.size()),
                                                                          std::numeric_limits<double>::infinity());
      grouped = std::make_unique<GroupProximity>(f, &p.scene, checker_options(p.dofs), moving, p.q_base, groups);
    }
  }
  /// Free or not. Uncertified (the generator's witnesses, path_free): BodyProximity::check with
  /// need 0, evaluate()'s verdict without its potential, forces or any distance beyond what the
  /// verdict needs (pairs whose boxes are apart are not measured, a pair certified farther than
  /// the band around -tolerance stops early).
  bool valid(const Eigen::VectorXd& x) { return certify ? measure(x).first : body.check(problem->full(x), 0.0).free; }
  double clearance(const Eigen::VectorXd& x) { return body.evaluate(problem->full(x)).clearance; }
  static std::string key(const Eigen::VectorXd& x) {  // the state bit for bit
    return std::string(reinterpret_cast<const char*>(x.data()), std::size_t(x.size()) * sizeof(double));
  }
  int entries() const { return grouped ? grouped->entries() : 1; }
  Clearances everything() const { return Clearances::Constant(entries(), std::numeric_limits<double>::infinity()); }
  /// {free, certificate}: per group the smallest signed distance of its measured pairs (the floor's
  /// included), then the moving pairs', each capped at the horizon and at `need` (m; pairs farther
  /// apart are not measured). Recalled when x was measured before (with the bounds it was
  /// measured with).
  std::pair<bool, Clearances> measure(const Eigen::VectorXd& x) { return measure(x, everything()); }
  std::pair<bool, Clearances> measure(const Eigen::VectorXd& x, const Clearances& need) {
    const std::string k = key(x);
    if (auto it = seen.find(k); it != seen.end()) return it->second;
    // Every entry asked for the most any entry wants (the moving pairs' need: their step is the
    // largest): each entry's bound is then at least the single bound the same need would give, so
    // the groups prove every sample the single certificate proves, also on the later motions that
    // start from x (its bounds are kept as measured).
    const GroupCheck c = grouped->check(problem->full(x), Clearances::Constant(need.size(), need.maxCoeff()));
    return seen[k] = {c.free, c.lower};
  }
  /// A state the body measured outside measure() (the descent's own evaluations): recalled from
  /// now on as if measured here, its single bound a certificate of every entry for the motions
  /// from it (same pose, same answer; a state measured before keeps its entry).
  void remember(const Eigen::VectorXd& x, const TracedMeasure& m) {
    if (!certify) return;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double b = m.free ? (std::isnan(m.bound) ? -std::numeric_limits<double>::infinity() : m.bound) : nan;
    seen.emplace(key(x), std::pair<bool, Clearances>{m.free, Clearances::Constant(entries(), b)});
  }
  /// The certificate of a state measured before (NaN entries: not measured).
  Clearances known(const Eigen::VectorXd& x) const {
    const auto it = seen.find(key(x));
    if (it == seen.end() || !it->second.first) return Clearances::Constant(entries(), std::numeric_limits<double>::quiet_NaN());
    return it->second.second;
  }
  /// Collision checks so far: the body's evaluations (the descent's, the walks', the generator's)
  /// and the grouped checks.
  long evaluations() const { return body.evaluations() + (grouped ? grouped->evaluations() : 0); }
  const PlanningProblem* problem;
  std::vector<bool> moving;
  BodyProximity body;
  bool certify = false;
  SweepBound sweep;
  std::unique_ptr<GroupProximity> grouped;
  std::unordered_map<std::string, std::pair<bool, Clearances>> seen;
};

/// The straight motion a -> b sampled every `resolution` (max-norm): b (unless !check_b), a
/// (when `ends`), then the samples between in bisection order (the middle first, then the
/// quarters, ...; as OMPL's DiscreteMotionValidator does, a collision is met after fewer checks
/// than walking from one end, and a free motion costs the same). `more`, when set, is asked
/// before every check: false ends the test as "not free" (a spent budget).
bool segment_free(Checker& c, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double resolution,
                  bool ends = true, bool check_b = true, const std::function<bool()>& more = {}) {
  const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / resolution)));
  if (c.certify) {  // the same samples, those a measured neighbour proves free skipped
    const Clearances unknown = Clearances::Constant(c.entries(), std::numeric_limits<double>::quiet_NaN());
    return certified_motion(n, c.sweep.displacement(b - a) / double(n), ends ? unknown : c.known(a), check_b ? unknown : c.known(b),
                            ends, check_b, [&](int i, const Clearances& need) -> std::pair<bool, Clearances> {
                              if (more && !more()) return {false, Clearances::Zero(c.entries())};
                              return c.measure(a + (b - a) * (double(i) / n), need);
                            });
  }
  auto ok = [&](int i) { return (!more || more()) && c.valid(a + (b - a) * (double(i) / n)); };
  if (check_b && !ok(n)) return false;
  if (ends && !ok(0)) return false;
  std::vector<std::pair<int, int>> spans{{0, n}};
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const auto [lo, hi] = spans[k];
    if (hi - lo < 2) continue;
    const int mid = (lo + hi) / 2;
    if (!ok(mid)) return false;
    spans.push_back({lo, mid});
    spans.push_back({mid, hi});
  }
  return true;
}

Eigen::VectorXd uniform_state(std::mt19937_64& rng, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);

bool polyline_free(Checker& c, const std::vector<Eigen::VectorXd>& path, double resolution) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    if (!segment_free(c, path[i], path[i + 1], resolution, /*ends=*/i == 0)) return false;
  return path.size() > 1 || (path.size() == 1 && c.valid(path[0]));
}

/// A witness that problem `p` can be solved: a checked collision-free path start -> goal, or
/// empty. The straight way; else up to 48 paths through one or two random via states (the second
/// via near the first's segment to the goal); else, while `long_runs` lasts, OMPL's RRTConnect
/// with a large budget (100000 checks) on its own seed stream.
std::vector<Eigen::VectorXd> find_witness(Checker& c, const PlanningProblem& p, std::mt19937_64& rng,
                                          std::uint64_t seed, int& long_runs, std::string& kind) {
  if (segment_free(c, p.start, p.goal, 0.05)) {
    kind = "straight";
    return {p.start, p.goal};
  }
  for (int k = 0; k < 48; ++k) {
    const Eigen::VectorXd v1 = uniform_state(rng, p.lower, p.upper);
    std::vector<Eigen::VectorXd> path{p.start, v1, p.goal};
    if (k % 2 == 1) {  // two vias: the second between the first and the goal, perturbed
      Eigen::VectorXd v2 = 0.5 * (v1 + p.goal) + 0.5 * (uniform_state(rng, p.lower, p.upper) - 0.5 * (p.lower + p.upper));
      v2 = v2.cwiseMax(p.lower).cwiseMin(p.upper);
      path.insert(path.begin() + 2, v2);
    }
    // Cheap rejections first: the vias themselves, then the segments.
    bool ok = true;
    for (std::size_t i = 1; ok && i + 1 < path.size(); ++i) ok = c.valid(path[i]);
    if (ok && polyline_free(c, path, 0.05)) {
      kind = "via";
      return path;
    }
  }
  if (have_ompl() && long_runs > 0) {
    --long_runs;
    PlanningBudget b;
    b.checks = 100000;
    b.seconds = 1e9;  // the check budget decides, so generation stays deterministic
    const OmplOutcome o = run_ompl("RRTConnect", p.lower, p.upper, p.start, p.goal,
                                   [&](const Eigen::VectorXd& x) { return c.valid(x); }, seed ^ 0x77697467ULL, b);
    if (o.solved && polyline_free(c, o.path, 0.05)) {
      kind = "RRTConnect";
      return o.path;
    }
  }
  return {};
}

Eigen::VectorXd sub(const Eigen::VectorXd& q, const std::vector<int>& dofs) {
  Eigen::VectorXd x(Eigen::Index(dofs.size()));
  for (std::size_t i = 0; i < dofs.size(); ++i) x[Eigen::Index(i)] = q[dofs[i]];
  return x;
}

Eigen::VectorXd uniform_state(std::mt19937_64& rng, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd x(lo.size());
  for (Eigen::Index i = 0; i < lo.size(); ++i) x[i] = lo[i] + u(rng) * (hi[i] - lo[i]);
  return x;
}

Obstacle box_obstacle(const std::string& name, const Eigen::Vector3d& c, const Eigen::Vector3d& size) {
  return {name, Shape{Box{size}, make_pose(c)}};
}

std::vector<int> dof_list(const Figure& f, const std::vector<std::string>& names) {
  std::vector<int> out;
  for (const auto& n : names) out.push_back(f.dof_id(n));
  return out;
}

}  // namespace

Eigen::VectorXd PlanningProblem::full(const Eigen::VectorXd& x) const {
  Eigen::VectorXd q = q_base;
  for (std::size_t i = 0; i < dofs.size(); ++i) q[dofs[i]] = x[Eigen::Index(i)];
  return q;
}

PlanningProblem make_escape_problem(const Figure& figure, int index, std::uint64_t seed, long neutral_checks) {
  PlanningProblem p;
  p.family = kFamilies[index % 5];
  p.difficulty = (index / 5) % 5;
  std::vector<std::string> names = {"right_shoulder_flex", "right_shoulder_abduct", "right_shoulder_rotate",
                                    "right_elbow_flex"};
  if (p.difficulty >= 3) names.push_back("right_forearm_pronate");
  p.dofs = dof_list(figure, names);
  p.q_base = figure.neutral();
  p.lower = sub(figure.q_min(), p.dofs);
  p.upper = sub(figure.q_max(), p.dofs);
  const int palm = figure.site_index(p.effector);
  const int elbow = figure.site_index("right_elbow");
  const int pelvis = figure.site_index("pelvis");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  KinematicsData kd(figure);
  auto hand_at = [&](const Eigen::VectorXd& x) {
    forward_kinematics(figure, kd, p.full(x));
    return site_position(figure, kd, palm);
  };
  const double level = double(p.difficulty);
  PlanningProblem best;
  bool have = false;
  int long_runs = 3;  // long RRTConnect witness runs allowed for this problem
  for (int attempt = 0; attempt < 2000; ++attempt) {
    PlanningProblem c = p;
    c.start = uniform_state(rng, p.lower, p.upper);
    c.goal = uniform_state(rng, p.lower, p.upper);
    const Eigen::Vector3d hs = hand_at(c.start), hg = hand_at(c.goal);
    forward_kinematics(figure, kd, c.full(c.start));
    const Eigen::Vector3d es = site_position(figure, kd, elbow), pel = site_position(figure, kd, pelvis);
    const Eigen::Vector3d hm = hand_at(0.5 * (c.start + c.goal));
    if ((hs - hg).norm() < 0.25) continue;
    c.scene = Scene{};
    c.scene.floor_height = 0.0;
    if (c.family == "box") {
      if (hs.x() < pel.x() + 0.25) continue;  // the box sits in front of the figure
      // A box around the hand, open on the forearm's side: frame Z runs from the hand towards
      // the elbow; the back wall is beyond the fingertips, the side walls reach `depth` along
      // the forearm.
      const Eigen::Vector3d axis = (es - hs).normalized();
      const Eigen::Vector3d up = std::fabs(axis.z()) > 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
      Pose frame = pose_from_axis(hs, hs + axis, up);
      frame.translation() = hs;
      const double w = 0.12 - 0.008 * level, t = 0.02, back = 0.15, depth = 0.04 + 0.05 * level;
      auto wall = [&](const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
        Pose pose = frame;
        pose.translation() = frame * centre;
        c.scene.obstacles.push_back({name, Shape{Box{size}, pose}});
      };
      wall("back", Eigen::Vector3d(0, 0, -back - t / 2), Eigen::Vector3d(2 * w + 2 * t, 2 * w + 2 * t, t));
      const double len = back + depth, mid = (depth - back) / 2;
      wall("side_xp", Eigen::Vector3d(w + t / 2, 0, mid), Eigen::Vector3d(t, 2 * w + 2 * t, len));
      wall("side_xn", Eigen::Vector3d(-w - t / 2, 0, mid), Eigen::Vector3d(t, 2 * w + 2 * t, len));
      wall("side_yp", Eigen::Vector3d(0, w + t / 2, mid), Eigen::Vector3d(2 * w, t, len));
      wall("side_yn", Eigen::Vector3d(0, -w - t / 2, mid), Eigen::Vector3d(2 * w, t, len));
    } else if (c.family == "pillar") {
      const double r = 0.03 + 0.02 * level;
      c.scene.obstacles.push_back({"pillar", Shape{Cylinder{r, 2.0}, make_pose(Eigen::Vector3d(hm.x(), hm.y(), 1.0))}});
    } else if (c.family == "shelf") {
      if (std::fabs(hs.z() - hg.z()) < 0.2) continue;
      const double w = 0.25 + 0.1 * level;
      c.scene.obstacles.push_back(box_obstacle("shelf", Eigen::Vector3d(hm.x(), hm.y(), 0.5 * (hs.z() + hg.z())),
                                               Eigen::Vector3d(w, w, 0.02)));
    } else if (c.family == "bars") {
      const double gap = 0.20 - 0.02 * level;
      const Eigen::Vector3d along = (hg - hs).normalized();
      Eigen::Vector3d side = along.cross(Eigen::Vector3d::UnitZ());
      if (side.norm() < 0.3) side = along.cross(Eigen::Vector3d::UnitX());
      side.normalize();
      for (double s : {0.0, 1.0}) {
        const Eigen::Vector3d centre = hm + s * gap * along.cross(side).normalized();
        c.scene.obstacles.push_back({s == 0 ? "bar_a" : "bar_b",
                                     Shape{Capsule{0.015, 0.7}, pose_from_axis(centre - side * 0.35, centre + side * 0.35)}});
      }
    } else {  // back: goal hand behind the back
      if (hg.x() > pel.x() - 0.05 || hs.x() < pel.x() + 0.15) continue;
      if (p.difficulty >= 2)
        c.scene.obstacles.push_back(box_obstacle("side_panel", Eigen::Vector3d(pel.x(), pel.y() - 0.45 + 0.03 * level, 1.0),
                                                 Eigen::Vector3d(0.6, 0.02, 0.8)));
    }
    Checker checker(figure, c);
    if (!checker.valid(c.start) || !checker.valid(c.goal)) continue;
    c.straight_line_blocked = !segment_free(checker, c.start, c.goal, 0.05);
    if (!c.straight_line_blocked) {
      if (!have) {  // kept in case no trap with a witness turns up
        c.witness = {c.start, c.goal};
        c.witness_kind = "straight";
        best = c;
        have = true;
      }
      continue;
    }
    c.witness = find_witness(checker, c, rng, seed + std::uint64_t(attempt), long_runs, c.witness_kind);
    if (c.witness.empty()) continue;  // probably infeasible: resample
    best = c;
    have = true;
    break;
  }
  if (!have) throw std::runtime_error("escape problem " + std::to_string(index) + ": no free start/goal found");
  if (neutral_checks > 0 && best.witness_kind == "RRTConnect") {
    Checker checker(figure, best);
    // Coarse lattices first (0.2 rad, then 0.1, each step checked every 0.05 rad), finer only
    // when a coarser one is exhausted (no lattice path at all, or its point at the goal
    // collides), each with the checks left: the
    // 0.05 rad lattice alone reached about 0.5 rad from the start within 200 000 checks.
    LatticeWitness w;
    best.witness_checks = 0;
    for (const int edge_samples : {4, 2, 1}) {
      w = lattice_witness(
          [&](const Eigen::VectorXd& x) { return checker.valid(x); },
          [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return segment_free(checker, a, b, 0.05); }, best.lower,
          best.upper, best.start, best.goal, 0.05 * edge_samples, neutral_checks - best.witness_checks, edge_samples);
      best.witness_checks += w.checks;
      // A lattice with no free point at the goal (w.points == 0) or no path at all: the next, finer.
      if (!w.path.empty() || (!w.exhausted && w.points > 0) || best.witness_checks >= neutral_checks) break;
    }
    if (!w.path.empty() && polyline_free(checker, w.path, 0.05)) {
      best.witness = w.path;
      best.witness_kind = "lattice";
    }
  }
  return best;
}

PlanningProblem make_reach_problem(const Figure& figure, int index, std::uint64_t seed) {
  PlanningProblem p;
  // 7, 8, 9 or 10 DOFs in turn: the right arm (shoulder 3, elbow, pronation, wrist flex) and the
  // lumbar flexion, then + thorax twist, + wrist deviation, + lumbar lateral bend.
  const int extra = index % 4;
  p.family = "reach" + std::to_string(7 + extra);
  std::vector<std::string> names = {"right_shoulder_flex", "right_shoulder_abduct", "right_shoulder_rotate",
                                    "right_elbow_flex",    "right_forearm_pronate", "right_wrist_flex",
                                    "lumbar_lower_flex"};
  const char* const more[] = {"thorax_lower_twist", "right_wrist_deviate", "lumbar_lower_lateral"};
  for (int k = 0; k < extra; ++k) names.push_back(more[k]);
  p.difficulty = (index / 4) % 4;
  p.dofs = dof_list(figure, names);
  p.q_base = figure.neutral();
  p.lower = sub(figure.q_min(), p.dofs);
  p.upper = sub(figure.q_max(), p.dofs);
  const int palm = figure.site_index(p.effector);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  KinematicsData kd(figure);
  const int clutter = 6 + 6 * p.difficulty;
  for (int attempt = 0; attempt < 300; ++attempt) {
    PlanningProblem c = p;
    c.start = sub(figure.neutral(), p.dofs);
    c.goal = uniform_state(rng, p.lower, p.upper);
    forward_kinematics(figure, kd, c.full(c.goal));
    const Eigen::Vector3d hg = site_position(figure, kd, palm);
    if (hg.x() < 0.25) continue;  // reaches in front of the body
    c.scene = Scene{};
    c.scene.floor_height = 0.0;
    for (int k = 0; k < clutter; ++k) {
      const Eigen::Vector3d centre(0.15 + 0.55 * u(rng), -0.65 + 0.75 * u(rng), 0.6 + 1.0 * u(rng));
      const double s = 0.03 + 0.05 * u(rng);
      if (k % 3 == 0)
        c.scene.obstacles.push_back({std::to_string(k).insert(0, 1, 'o'), Shape{Sphere{s}, make_pose(centre)}});
      else if (k % 3 == 1)
        c.scene.obstacles.push_back(box_obstacle(std::to_string(k).insert(0, 1, 'o'), centre, Eigen::Vector3d(s, s, s) * 2));
      else
        c.scene.obstacles.push_back(
            {std::to_string(k).insert(0, 1, 'o'),
             Shape{Capsule{0.02, 0.4}, make_pose(centre, Eigen::Vector3d(u(rng) * M_PI, u(rng) * M_PI, 0))}});
    }
    Checker checker(figure, c);
    if (!checker.valid(c.start) || !checker.valid(c.goal)) continue;
    c.straight_line_blocked = !segment_free(checker, c.start, c.goal, 0.05);
    return c;
  }
  throw std::runtime_error("reach problem " + std::to_string(index) + ": no free start/goal found");
}

bool path_free(const Figure& figure, const PlanningProblem& problem, const std::vector<Eigen::VectorXd>& path,
               double resolution) {
  Checker c(figure, problem);
  return polyline_free(c, path, resolution);
}

namespace {

/// A* ordering in the suites: weighted A* (key g + 3·h). With weight 1 the coarse levels spend
/// the budget on cells whose cost so far is low but lead nowhere (36 % solved).
constexpr double kAStarWeight = 3.0;
/// Checks a solved path's shortcutting may spend (on top of what planning used).
constexpr long kShortcutChecks = 300;
/// Rounds of random walks in `full` and `descent+walk` (each up to 8 walks), and the checks all
/// of them may spend together: bounded, so that the walks do not spend the checks the search
/// needs (and, on the easy problems the walks seldom solve, the time; before 2026-12-14 the walks
/// had no check limit of their own and cost 130-420 checks where the search then needed 50-250).
constexpr int kWalkRounds = 2;
constexpr long kWalkChecks = 200;
/// In `full` the walks come before the search, and get one walk's checks: measured 2026-12-14
/// (loaded) on the full escape suite, full's walks cost a median 120 checks of its 374 on the
/// problems it and RRTConnect both solve, and even where the walks solved a problem,
/// descent+search mostly needed fewer checks. With 60, full's median fell to 264 checks and it
/// solved shelf 72 too (97 %); the checks went to the search.
constexpr long kWalkChecksBeforeSearch = 60;
/// The grid search's levels, cells per DOF. Each level may spend all the checks left: the search
/// goes on to a finer grid only when the coarser one has proved that it has no path (its open
/// list drained), never because it ran out of a share while still improving (a finer level starts
/// over and needs more checks; shelf 72 needed 14600 checks at 10 cells and was lost with the
/// shares 50 / 50 / 100 % of the checks left used before 2026-12-14 session 7, 30 / 50 / 100 %
/// before that). The box problems end the coarse levels early, with no path.
constexpr int kLevels[] = {10, 20, 40};
/// Bidirectional search (best-first): the goal tree starts after this many expansions of the
/// start tree in a row without coming closer to the goal. With 0 (both trees from the start) easy
/// problems took about twice the checks (median 422 against 245 for descent+search); 20 keeps
/// them at 228 and still solves shelf 47, whose start side is one basin under the board.
constexpr long kGoalTreeAfter = 20;
/// The search tries the straight motion to the goal from every expanded cell that comes closer to
/// it than any before, within this (max-norm, rad; 0.6 until 2026-12-14: 1.2 saves 5-8 % of the
/// checks on easy problems, e.g. 351 -> 327, 275 -> 261, 226 -> 209, and changes none of the
/// hard ones; 2.0 is no better).
constexpr double kConnectRadius = 1.2;

/// The grid search's extra step directions and the retreat (link_retreat.hpp) for a problem:
/// its effector's straight lines over the searched DOFs, towards where the effector is at the
/// goal. For the escape suite's right palm with the wrist frozen the link joint is the elbow: out
/// along the forearm (the way out of a box open on the forearm's side) and back in, the palm
/// alone and with the elbow following, and towards the goal's palm. In joint space these are
/// diagonals, which steps along one DOF at a time follow only at a much finer grid.
LinkLines effector_lines(const Figure& f, const PlanningProblem& p) {
  const int site = f.site_index(p.effector);
  KinematicsData kd(f);
  forward_kinematics(f, kd, p.full(p.goal));
  return LinkLines(f, p.q_base, p.dofs, site, site_position(f, kd, site));
}

/// The retreat along the effector's link (the search methods), tried once a grid level has
/// proved it has no path from the search's start: link_retreat's steps of 0.01 rad (max-norm;
/// each pose checked, so each step is a checked motion at well under the suite's 0.05 rad), up
/// to 150, from the problem's start; the search then starts over from where it ended. The way
/// out of a box open on the forearm's side is a curve in joint space that one-cell steps, even
/// along the forearm's direction, cut through the walls.
constexpr LinkRetreatOptions kRetreat{0.01, 150};

/// Lazy shortcutting: a shortcut is checked only if it would shorten the path by more than this
/// share of the path's length (joint-space length, as results.csv's path_length). 3 % since
/// 2026-12-15 (1 % before): on the full escape suite (seed 1, the 95 problems full and RRTConnect
/// both solve) shortcutting took 35 checks instead of 44, the median path the same (3.825 rad),
/// the mean +1.5 % (up to +10 % on one problem), still shorter than RRTConnect's on 81 of the 95
/// (83 with 1 %); 5 % saved 13 more checks for a mean path +5 % (up to +35 %). docs/bench.md.
constexpr double kShortcutMinGain = 0.03;

/// The descent's line search (our methods, the walks' descents included) gives up below this
/// step (rad, max-norm; DescentOptions::min_step, 1e-5 before 2026-12-15): pressed against a wall
/// it halved its step from up to 0.1 rad down to 1e-5, some 14 evaluations at every stall, for
/// steps far below the 0.05 rad at which every motion is checked. Measured on the full escape
/// suite (seed 1, session 14): see docs/bench.md.
constexpr double kDescentMinStep = 2e-2;
/// The descent's evaluations measure only the pairs whose boxes are within this (m;
/// DescentOptions::measure_within): the same potential and gradient, so the same descent, as the
/// potential reaches only 3 mm (pair_margin) past contact; its traced certificates are capped
/// here instead of at the 5 cm horizon.
constexpr double kDescentMeasureWithin = 0.01;

/// Greedy shortcutting (as goal_escape.hpp's shortcut_path: from each pose the straight motion
/// to the farthest later pose that is free, trying spans n, n/2, n/4, ...) with each motion
/// checked every 0.05 rad (its ends are path poses, known free), lazily: where the longest span
/// not yet found blocked would save no more than kShortcutMinGain of the path's length, the
/// path's own poses along it are kept without a check (a shorter span from the same pose saves
/// no more, by the triangle inequality).
/// `more` bounds the checks (when it says no, the rest of the path is kept as it is).
std::vector<Eigen::VectorXd> shortcut_path(Checker& c, const std::vector<Eigen::VectorXd>& path,
                                           const std::function<bool()>& more) {
  if (path.size() < 3) return path;
  std::vector<double> along(path.size(), 0.0);  // length from the start to each pose
  for (std::size_t k = 1; k < path.size(); ++k) along[k] = along[k - 1] + (path[k] - path[k - 1]).norm();
  const double min_gain = kShortcutMinGain * along.back();
  std::vector<Eigen::VectorXd> out{path.front()};
  const std::size_t last = path.size() - 1;
  for (std::size_t i = 0; i < last;) {
    std::size_t next = i + 1;
    bool keep = false;  // the path's own poses to `next`: nearly as short as the shortcut
    for (std::size_t span = last - i; span >= 2 && more(); span /= 2) {
      if (!(along[i + span] - along[i] - (path[i + span] - path[i]).norm() > min_gain)) {
        next = i + span;
        keep = true;
        break;
      }
      if (segment_free(c, path[i], path[i + span], 0.05, /*ends=*/false, /*check_b=*/false, more)) {
        next = i + span;
        break;
      }
    }
    if (keep)
      out.insert(out.end(), path.begin() + std::ptrdiff_t(i) + 1, path.begin() + std::ptrdiff_t(next) + 1);
    else
      out.push_back(path[next]);
    i = next;
  }
  return out;
}

}  // namespace

void run_planning_method(const Figure& figure, const PlanningProblem& problem, const std::string& method,
                         std::uint64_t seed, const PlanningBudget& budget, BenchRow& row) {
  // Every method, ours and OMPL's, checks states and motions through the same certified checker.
  Checker checker(figure, problem, /*certify_motions=*/true);
  const double goal_tol = 0.02;  // rad (max-norm) for the descent methods to count as arrived
  std::vector<Eigen::VectorXd> path{problem.start};
  long checks = 0;
  long cells = -1, grid_cells = -1, cells_checked = -1;
  bool solved = false;
  const auto t0 = Clock::now();
  const double cpu0 = thread_cpu_seconds();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

  if (method == "RRTConnect" || method == "PRM" || method == "KPIECE1") {
    OmplCertifier cert;
    cert.measure = [&](const Eigen::VectorXd& x, const Clearances& need) { return checker.measure(x, need); };
    cert.known = [&](const Eigen::VectorXd& x) { return checker.known(x); };
    cert.evaluations = [&] { return checker.evaluations(); };
    cert.bound = checker.sweep;
    const OmplOutcome o = run_ompl(method, problem.lower, problem.upper, problem.start, problem.goal,
                                   [&](const Eigen::VectorXd& x) { return checker.valid(x); }, seed, budget, &cert);
    solved = o.solved;
    checks = o.checks;
    if (!o.path.empty()) path = o.path;
  } else {
    const bool descent = method != "search";
    const bool walk = method == "descent+walk" || method == "full";
    const bool search = method == "descent+search" || method == "full" || method == "astar" || method == "search";
    if (!descent && !search && !walk) throw std::invalid_argument("unknown method '" + method + "'");
    std::vector<bool> mask(std::size_t(figure.dof_count()), false);
    for (int d : problem.dofs) mask[std::size_t(d)] = true;
    const Eigen::VectorXd q_goal = problem.full(problem.goal);
    DescentOptions dopt;
    dopt.max_iterations = 8;
    dopt.pose_weight = 1e-3;
    dopt.stop_when_free = false;
    dopt.max_step = 0.1;
    dopt.min_step = kDescentMinStep;
    dopt.measure_within = kDescentMeasureWithin;
    Eigen::VectorXd x = problem.start;
    Eigen::VectorXd x_free = problem.start;  // last free pose reached (the search starts there)
    auto arrived = [&](const Eigen::VectorXd& y) { return (y - problem.goal).lpNorm<Eigen::Infinity>() <= goal_tol; };
    auto out_of_budget = [&] {
      return checker.evaluations() >= budget.checks || elapsed() > budget.seconds;
    };
    // Descends towards the goal in chunks of 8 iterations, following every iterate as a motion
    // checked at 0.05 rad: stuck (a local minimum) when the descent stalls, stops moving, or its
    // next step would collide. The path grows by the free iterates only.
    auto descend_until_stuck = [&]() {
      for (;;) {
        if (out_of_budget()) return false;
        DescentOptions o = dopt;
        const Eigen::VectorXd before = x;
        bool blocked = false;
        // The descent's path followed as it is made, each iterate by a motion checked at 0.05 rad:
        // the descent stops at the first blocked step (its later iterates would be thrown away).
        // Its measures are certificates for these motions (and recalled if a later motion or the
        // search comes back to these poses).
        bool first = true;
        o.visit = [&](const Eigen::VectorXd& q, const TracedMeasure& m) {
          const Eigen::VectorXd y = sub(q, problem.dofs);
          if (first) {  // the start, as the descent measured it
            first = false;
            if (y == x) checker.remember(x, m);
            return true;
          }
          checker.remember(y, m);
          // The descent measured y (the same pose, the same answer): only the samples between.
          if (!m.free || !segment_free(checker, x, y, 0.05, /*ends=*/false, /*check_b=*/false)) {
            blocked = true;
            return false;
          }
          path.push_back(y);
          x = y;
          return true;
        };
        const DescentResult r = descend(checker.body, problem.full(x), q_goal, &mask, o);
        x_free = x;
        const bool moved = (x - before).lpNorm<Eigen::Infinity>() > 1e-4;
        if (arrived(x)) return true;
        if (blocked || r.stalled || !moved) return false;
      }
    };
    if (descent) solved = descend_until_stuck();
    if (!solved && walk) {
      RandomWalkOptions wopt;
      wopt.seed = seed;
      wopt.descent = dopt;
      // The walk's own path is the motion: every perturbation and descent step is checked at
      // the suite's 0.05 rad resolution as it is made.
      const long walk_limit = std::min(budget.checks, checker.evaluations() + (search ? kWalkChecksBeforeSearch : kWalkChecks));
      auto walks_spent = [&] { return out_of_budget() || checker.evaluations() >= walk_limit; };
      // The walk's descent measured b (the same pose, the same answer): only the samples between.
      wopt.motion_valid_measured = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, const TracedMeasure& mb) {
        if (mb.free) checker.remember(sub(b, problem.dofs), mb);
        return !walks_spent() && mb.free &&
               segment_free(checker, sub(a, problem.dofs), sub(b, problem.dofs), 0.05, /*ends=*/false, /*check_b=*/false);
      };
      wopt.exhausted = walks_spent;
      for (int round = 0; round < kWalkRounds && !solved && !walks_spent(); ++round) {
        // A walk (perturbation, 8 descent iterations, their motion checks) costs some 30-50
        // checks: no more walks than the walks' checks left pay for.
        wopt.max_walks = int(std::min<long>(8, (walk_limit - checker.evaluations()) / 50));
        if (wopt.max_walks < 1) break;
        while (path.size() > 1 && (path.back() - x_free).lpNorm<Eigen::Infinity>() > 1e-12) path.pop_back();
        x = x_free;  // walk from the last free pose
        const double before = (x - problem.goal).norm();
        const RandomWalkResult w = random_walk(
            checker.body, problem.full(x), q_goal, &mask, wopt, [&](const DescentResult& r) {
              // Escaped: free and closer to the goal (the path there is checked by the walk).
              return r.free && (sub(r.q, problem.dofs) - problem.goal).norm() < before - 0.05;
            });
        wopt.seed = wopt.seed * 6364136223846793005ULL + 1442695040888963407ULL;
        if (!w.success) break;
        for (std::size_t i = 1; i < w.path.size(); ++i) path.push_back(sub(w.path[i], problem.dofs));
        x = sub(w.best.q, problem.dofs);
        x_free = x;
        solved = (arrived(x) && w.best.free) || descend_until_stuck();
      }
    }
    if (!solved && search && !out_of_budget()) {
      CSpaceProblem cp;
      cp.lower = problem.lower;
      cp.upper = problem.upper;
      // Back to the last free pose of the path, then search from it.
      while (path.size() > 1 && (path.back() - x_free).lpNorm<Eigen::Infinity>() > 1e-12) path.pop_back();
      cp.start = x_free;
      // Past the budget every state is refused without a check, so the search stops within it.
      auto in_budget = [&] { return checker.evaluations() < budget.checks; };
      cp.valid = [&](const Eigen::VectorXd& y) { return in_budget() && checker.valid(y); };
      cp.goal_distance = [&](const Eigen::VectorXd& y) { return (y - problem.goal).norm(); };
      cp.goal_tolerance = 0.0;
      cp.motion_valid = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
        return segment_free(checker, a, b, 0.05, /*ends=*/false, /*check_b=*/false, in_budget);
      };
      cp.goal_state = problem.goal;
      LinkLines lines = effector_lines(figure, problem);
      cp.step_directions = [&](const Eigen::VectorXd& y) { return lines.all(y); };
      // Multi-resolution: a coarse grid first (10 cells per DOF), then finer ones (20, 40) while
      // the budget lasts, each anchored at the search's start (so its first steps leave it by
      // one cell along one DOF) and trying the straight way to the goal from every cell that
      // comes closer to it than any before (within kConnectRadius).
      cells = grid_cells = cells_checked = 0;
      bool retreated = false;
      for (std::size_t level = 0; level < std::size(kLevels); ++level) {
        const int resolution = kLevels[level];
        if (solved || checker.evaluations() >= budget.checks || elapsed() > budget.seconds) break;
        GridSearchOptions gopt;
        gopt.cells = resolution;
        gopt.anchor_at_start = true;
        gopt.connect_radius = kConnectRadius;
        gopt.order = method == "astar" ? SearchOrder::AStar : SearchOrder::BestFirst;
        gopt.astar_weight = kAStarWeight;
        gopt.lazy = true;  // cells and steps checked when expanded
        // Best-first grows a goal tree too once the start side is stuck (A* does not: with it, on
        // the full escape suite, A* lost box 45 and 95 and shelf 72).
        gopt.bidirectional = method != "astar";
        gopt.bidirectional_after = kGoalTreeAfter;
        gopt.termination.max_checks = budget.checks - checker.evaluations();
        gopt.termination.max_expansions = 0;
        gopt.termination.max_seconds = std::max(1e-3, budget.seconds - elapsed());
        gopt.termination.exhausted = [&] { return !in_budget(); };  // checks spent in motion checks too
        const GridSearchResult g = grid_search(cp, gopt);
        cells += g.cells_visited;
        cells_checked += g.cells_checked;
        grid_cells = std::max(grid_cells, g.grid_cells);
        solved = g.status == GridSearchResult::Status::Solved && !g.path.empty() &&
                 (g.path.back() - problem.goal).lpNorm<Eigen::Infinity>() <= 1e-9;
        if (solved)
          for (std::size_t i = 1; i < g.path.size(); ++i) path.push_back(g.path[i]);
        if (!solved && !retreated && g.status == GridSearchResult::Status::NoPath) {
          // Once: out along the effector's link from the problem's start (from where the descent
          // got stuck, the palm is against a wall and scrapes it), then the levels again from there.
          retreated = true;
          const std::vector<Eigen::VectorXd> back = link_retreat(
              lines, problem.lower, problem.upper, problem.start, [&](const Eigen::VectorXd& y) { return checker.valid(y); },
              [&] { return in_budget() && elapsed() <= budget.seconds; }, kRetreat);
          if (!back.empty()) {
            path.resize(1);
            path.insert(path.end(), back.begin(), back.end());
            cp.start = back.back();
            level = std::size_t(-1);
          }
        }
      }
    }
    // Shortcut the path found (timed and counted): straight checked motions over as many of its
    // poses as are free, within a share of the budget left.
    if (solved) {
      const long cap = std::min(budget.checks, checker.evaluations() + kShortcutChecks);
      path = shortcut_path(checker, path, [&] { return checker.evaluations() < cap && elapsed() <= budget.seconds; });
    }
    checks = checker.evaluations();
  }
  row.time_s = elapsed();
  row.cpu_time_s = thread_cpu_seconds() - cpu0;
  row.solved = solved;
  row.collision_checks = double(checks);
  if (cells >= 0) row.cells_visited = double(cells);
  if (grid_cells > 0) row.cells_checked_share = double(cells_checked) / double(grid_cells);
  // Path metrics (outside the timed part; not counted as checks).
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  row.path_length = length;
  Checker measure(figure, problem);
  KinematicsData kd(figure);
  double clearance = 1e9, comfort = 0;
  int samples = 0;
  for (std::size_t i = 0; i + 1 < path.size() || (i == 0 && path.size() == 1); ++i) {
    const Eigen::VectorXd& a = path[i];
    const Eigen::VectorXd& b = path.size() == 1 ? path[0] : path[i + 1];
    const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / 0.05)));
    for (int k = (i == 0 ? 0 : 1); k <= n; ++k) {
      const Eigen::VectorXd y = a + (b - a) * (double(k) / n);
      clearance = std::min(clearance, measure.clearance(y));
      const Eigen::VectorXd tau = static_torques(figure, kd, problem.full(y));
      const Eigen::VectorXd ratio = torque_ratio(figure, tau);
      double worst = 0;
      for (int d : problem.dofs) worst = std::max(worst, ratio[d]);
      comfort += 1.0 - std::min(1.0, worst);
      ++samples;
    }
  }
  row.min_clearance = clearance;
  // A solution counts only if its path is collision-free at the checker's tolerance, sampled
  // every 0.05 rad (OMPL's motion-check resolution here): descent steps and walks are not
  // motion-checked while planning.
  if (row.solved && clearance < -checker_options(problem.dofs).penetration_tolerance) row.solved = false;
  row.comfort = samples ? comfort / samples : kNaN;

}

namespace {

class PlanningSuite final : public Suite {
 public:
  PlanningSuite(std::string name, const SuiteOptions& o)
      : name_(std::move(name)), options_(o), figure_(load_figure(o.figure)) {
    const bool escape = name_ == "escape";
    count_ = escape ? (o.quick ? 10 : 100) : (o.quick ? 4 : 40);
    budget_.checks = o.check_budget > 0 ? o.check_budget : (o.quick ? 3000 : 20000);
    budget_.seconds = o.time_limit * 10;
    if (escape)
      methods_ = {"descent", "descent+walk", "descent+search", "full", "astar"};
    else
      methods_ = {"search", "astar"};
    if (have_ompl())
      for (const char* m : {"RRTConnect", "PRM", "KPIECE1"}) methods_.push_back(m);
    if (!o.methods.empty()) {
      for (const auto& m : o.methods)
        if (std::find(methods_.begin(), methods_.end(), m) == methods_.end()) {
          std::string known;
          for (const auto& k : methods_) known += (known.empty() ? "" : ", ") + k;
          throw std::invalid_argument("the " + name_ + " suite has no method '" + m + "'; use some of " + known);
        }
      std::vector<std::string> kept;
      for (const auto& m : methods_)
        if (std::find(o.methods.begin(), o.methods.end(), m) != o.methods.end()) kept.push_back(m);
      methods_ = kept;
    }
    // Problems are generated on the run's threads (each from its own seed: the same problems
    // with any thread count).
    // Only the problems this run selects (shard, --problems) are generated.
    problems_.resize(std::size_t(count_));
    const std::vector<int> todo = selected_problems(o, count_);
    generated_ = int(todo.size());
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    std::exception_ptr error;
    auto generate = [&] {
      for (std::size_t k; (k = next.fetch_add(1)) < todo.size();) {
        const int i = todo[k];
        // Quick escape: the first two problems of each family at difficulties 0 and 3.
        const int index = escape && o.quick ? (i % 5) + 5 * (i < 5 ? 0 : 3) : i;
        const std::uint64_t s = derive_seed(o.seed, std::uint64_t(index), 0xe5c);
        try {
          problems_[std::size_t(i)] = escape ? make_escape_problem(figure_, index, s, o.neutral_witness_checks)
                                             : make_reach_problem(figure_, index, s);
        } catch (...) {
          std::lock_guard lock(mutex);
          if (!error) error = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, o.threads); ++t) pool.emplace_back(generate);
    generate();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  }
  std::string name() const override { return name_; }
  int problem_count() const override { return count_; }
  const std::vector<std::string>& methods() const override { return methods_; }
  int runs() const override { return 1; }
  double time_limit() const override { return options_.time_limit; }
  std::string describe() const override {
    std::ostringstream o;
    int blocked = 0;
    for (const auto& p : problems_) blocked += p.straight_line_blocked ? 1 : 0;  // not generated: false
    std::map<std::string, int> witnesses;
    for (const auto& p : problems_)
      if (!p.witness_kind.empty()) ++witnesses[p.witness_kind];
    o << name_ << " suite: figure " << options_.figure << ", " << count_ << " problems (";
    if (generated_ < count_) o << generated_ << " selected and generated, ";
    o << blocked << " with the straight joint-space path blocked";
    if (!witnesses.empty()) {
      o << "; witness paths:";
      for (const auto& [kind, n] : witnesses) o << " " << kind << " " << n;
      // Which problems a planner proved solvable (they lean towards that planner): by index.
      std::string proved;
      for (std::size_t i = 0; i < problems_.size(); ++i)
        if (problems_[i].witness_kind == "RRTConnect") proved += (proved.empty() ? "" : ",") + std::to_string(i);
      if (!proved.empty()) o << " (RRTConnect witnesses: problems " << proved << ")";
      // The planner-neutral lattice searches (--neutral-witness): problem:checks, '+' when found.
      std::string lattice;
      for (std::size_t i = 0; i < problems_.size(); ++i)
        if (problems_[i].witness_checks > 0)
          lattice += (lattice.empty() ? "" : ",") + std::to_string(i) + ":" + std::to_string(problems_[i].witness_checks) +
                     (problems_[i].witness_kind == "lattice" ? "+" : "");
      if (!lattice.empty()) o << " (lattice searches, problem:checks, + found: " << lattice << ")";
    }
    o << "); budget " << budget_.checks
      << " collision checks per run, wall-clock cap " << budget_.seconds << " s; checker: BodyProximity analytic, "
      << "free = no penetration deeper than 1 mm";
    return o.str();
  }
  BenchRow run(int p, int m, int r, std::uint64_t seed) const override {
    const PlanningProblem& prob = problems_[std::size_t(p)];
    BenchRow row;
    row.suite = name_;
    row.problem = p;
    row.family = prob.family;
    row.difficulty = prob.difficulty;
    row.method = methods_[std::size_t(m)];
    row.run = r;
    row.seed = seed;
    row.dofs = int(prob.dofs.size());
    row.obstacles = double(prob.scene.obstacles.size());
    row.witness = prob.witness_kind;
    run_planning_method(figure_, prob, row.method, seed, budget_, row);
    return row;
  }

 private:
  std::string name_;
  SuiteOptions options_;
  Figure figure_;
  int count_ = 0;
  PlanningBudget budget_;
  std::vector<std::string> methods_;
  std::vector<PlanningProblem> problems_;  // those not selected stay empty
  int generated_ = 0;
};

}  // namespace

std::unique_ptr<Suite> make_escape_suite(const SuiteOptions& options) {
  return std::make_unique<PlanningSuite>("escape", options);
}
std::unique_ptr<Suite> make_reach_suite(const SuiteOptions& options) {
  return std::make_unique<PlanningSuite>("reach", options);
}

}  // namespace posture::bench
