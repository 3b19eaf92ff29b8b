#include "posture/collision_filter.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "posture/behaviour_state.hpp"
#include "posture/distance.hpp"
#include "posture/local_minimum.hpp"
#include "posture/motion_check.hpp"  // passable: the one criterion for a pose inside a motion
#include "posture/sensor_margin.hpp"
#include "posture/support.hpp"
#include "posture/same_values.hpp"
#include "posture/site_travel.hpp"

namespace posture {
namespace {

// Adds the seconds of its lifetime to `total` (AvoidanceTimes).
class Stopwatch {
 public:
  explicit Stopwatch(double& total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

AvoidMode parse_avoid_mode(const std::string& s) {
  if (s == "off") return AvoidMode::Off;
  if (s == "reactive") return AvoidMode::Reactive;
  if (s == "full") return AvoidMode::Full;
  throw std::invalid_argument("avoid mode must be off, reactive or full, got '" + s + "'");
}
std::string to_string(AvoidMode m) {
  switch (m) {
    case AvoidMode::Off: return "off";
    case AvoidMode::Reactive: return "reactive";
    case AvoidMode::Full: return "full";
  }
  return "?";
}

CollisionFilter::CollisionFilter(const Figure& figure, const Scene* scene, AvoidanceOptions options)
    : figure_(&figure),
      options_(with_sensor_margins(figure, with_near_pairs(std::move(options)))),
      body_(figure, scene, options_.body),
      ik_data_(figure) {
  // Pose-independent reach of every segment's subtree from its joint origin: the farthest corner
  // of its shapes' boxes (segment frame), and each child's offset plus the child's reach.
  const int segs = figure.segment_count();
  std::vector<double> reach(std::size_t(segs), 0.0);
  for (int s = segs - 1; s >= 0; --s) {  // children come after their parents
    const Segment& g = figure.segments[std::size_t(s)];
    for (const Shape& sh : g.shapes) {
      const Aabb b = world_aabb(sh);
      reach[std::size_t(s)] = std::max(reach[std::size_t(s)], b.min.cwiseAbs().cwiseMax(b.max.cwiseAbs()).norm());
    }
    if (g.parent >= 0)
      reach[std::size_t(g.parent)] =
          std::max(reach[std::size_t(g.parent)], g.origin.translation().norm() + reach[std::size_t(s)]);
  }
  // Per segment: its own shapes' extent from its origin, and the DOFs of it and its ancestors
  // with the distance bound from each DOF's anchor (the DOF's segment origin) to its shapes.
  segment_dofs_.assign(std::size_t(segs), {});
  for (int s = 0; s < segs; ++s) {
    double extent = 0.0;
    for (const Shape& sh : figure.segments[std::size_t(s)].shapes) {
      const Aabb b = world_aabb(sh);
      extent = std::max(extent, b.min.cwiseAbs().cwiseMax(b.max.cwiseAbs()).norm());
    }
    std::vector<std::pair<int, double>> chain;
    double lever = extent;
    for (int a = s; a >= 0; a = figure.segments[std::size_t(a)].parent) {
      const Segment& g = figure.segments[std::size_t(a)];
      for (int k = g.dof_count() - 1; k >= 0; --k)
        chain.emplace_back(g.first_dof + k, g.joint.dofs[std::size_t(k)].type == Dof::Type::Prismatic ? 1.0 : lever);
      lever += g.origin.translation().norm();
    }
    std::reverse(chain.begin(), chain.end());
    segment_dofs_[std::size_t(s)] = std::move(chain);
  }
  dof_reach_.assign(std::size_t(figure.dof_count()), 0.0);
  for (int s = 0; s < segs; ++s) {
    const Segment& g = figure.segments[std::size_t(s)];
    for (int k = 0; k < g.dof_count(); ++k)
      dof_reach_[std::size_t(g.first_dof + k)] =
          g.joint.dofs[std::size_t(k)].type == Dof::Type::Prismatic ? 1.0 : reach[std::size_t(s)];
  }
}

AvoidanceOptions CollisionFilter::with_near_pairs(AvoidanceOptions o) {
  o.body.near_within = std::max(o.body.near_within, o.clearance.activation);
  return o;
}

AvoidanceOptions CollisionFilter::with_sensor_margins(const Figure& figure, AvoidanceOptions o) {
  if (o.sensor_gap_margins && o.body.distance == "sensor" && o.body.obstacle_margins.empty())
    o.body.obstacle_margins = segment_sensor_gaps(figure, o.body.sensor_spacing);
  return o;
}

void CollisionFilter::begin(const Figure& /*figure*/, const Eigen::VectorXd& /*q_start*/) {
  stats_ = {};
  walk_counter_ = 0;
  plan_ = {};
  holds_.clear();
  retry_at_.clear();
  last_t_ = 0.0;
  touches_.clear();
  start_.reset();
  last_answer_ = {};
  repeat_ = {};
  held_frame_ = waiting_frame_ = yielded_frame_ = -1;
}

DescentResult CollisionFilter::escape(const Eigen::VectorXd& stuck, const Eigen::VectorXd& proposed,
                                      const std::vector<bool>& mask, std::string& which, int& iterations) {
  // 1. Random walk, seeded per escape so a run repeats exactly.
  RandomWalkOptions wo = options_.walk;
  wo.seed = options_.walk.seed + 0x9e3779b97f4a7c15ULL * (++walk_counter_);
  wo.descent = options_.descent;
  std::optional<Stopwatch> clock;
  clock.emplace(stats_.times.walks);
  RandomWalkResult w = random_walk(body_, stuck, proposed, &mask, wo);
  ++stats_.random_walks;
  iterations += w.iterations;
  which = "random_walk";
  if (w.success) return w.best;

  // 2. Lazy grid search over the DOFs with the largest potential gradient.
  clock.emplace(stats_.times.searches);
  Eigen::VectorXd grad;
  const BodyEvaluation e0 = body_.evaluate(stuck, grad, &mask);
  std::vector<int> order;
  for (int i = 6; i < figure_->dof_count(); ++i)
    if (mask[std::size_t(i)] && grad[i] != 0.0) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(grad[a]) > std::abs(grad[b]); });
  if (order.size() > std::size_t(options_.search_dofs)) order.resize(std::size_t(options_.search_dofs));
  which = "search";
  ++stats_.searches;
  DescentResult best = w.best;
  if (order.empty()) return best;
  CSpaceProblem p = box_around(*figure_, stuck, order, options_.search_span);
  auto full = [&](const Eigen::VectorXd& x) { return with_state(stuck, order, x); };
  const double depth0 = std::max(0.0, -e0.clearance);
  const double tol = options_.body.penetration_tolerance;
  p.valid = [&](const Eigen::VectorXd& x) { return std::max(0.0, -body_.evaluate(full(x)).clearance) <= depth0 + tol; };
  p.goal_distance = [&](const Eigen::VectorXd& x) {
    const BodyEvaluation e = body_.evaluate(full(x));
    return e.free ? 0.0 : std::max(0.0, -e.clearance);
  };
  p.goal_tolerance = 0.0;
  GridSearchOptions go;
  go.cells = options_.search_cells;
  go.weights = {0.0, 1.0, 0.0};
  go.termination = options_.search_budget;
  const GridSearchResult s = grid_search(p, go);
  stats_.cells_searched += s.cells_checked;
  if (s.status == GridSearchResult::Status::Solved) {
    // Settle the found pose with a short descent near the proposal.
    DescentResult r = descend(body_, full(s.path.back()), proposed, &mask, options_.descent);
    iterations += r.iterations;
    if (r.free) return r;
    const BodyEvaluation e = body_.evaluate(full(s.path.back()));
    if (e.free) {
      r.q = full(s.path.back());
      r.free = true;
      r.potential = e.potential;
      r.clearance = e.clearance;
      r.closest_pair = e.closest_pair;
      r.evaluation = e;
      return r;
    }
  }
  return best;
}

std::vector<AllowedTouch> CollisionFilter::support_touches(const ProposedFrame& frame) const {
  std::vector<AllowedTouch> out;
  const Scene* scene = body_.scene();
  if (!scene || !frame.constraints) return out;
  for (const IkConstraint& c : *frame.constraints) {
    if (c.type != IkConstraint::Type::PointToPoint || !c.is_support || c.point.segment < 0) continue;
    // The contact's segment and its children rest on the support (the buttocks contact is on
    // the pelvis, the thighs carry the sitter's weight beside it).
    std::vector<int> resting{c.point.segment};
    for (int s = 0; s < figure_->segment_count(); ++s)
      if (figure_->segments[std::size_t(s)].parent == c.point.segment) resting.push_back(s);
    for (const Obstacle& o : scene->obstacles) {
      if (std::abs(point_distance(o.shape, c.target)) > options_.support_gap) continue;
      for (int seg : resting) {
        const bool known = std::any_of(out.begin(), out.end(),
                                       [&](const AllowedTouch& a) { return a.segment == seg && a.obstacle == o.name; });
        if (!known) out.push_back({seg, o.name, options_.support_depth});
      }
    }
  }
  return out;
}

std::vector<AllowedTouch> CollisionFilter::frame_touches(const ProposedFrame& frame) {
  const std::vector<AllowedTouch> now = support_touches(frame);
  std::vector<Released> next;
  for (const AllowedTouch& a : now) next.push_back({a, frame.t + options_.support_release});
  for (const Released& r : touches_) {
    const bool held = std::any_of(now.begin(), now.end(), [&](const AllowedTouch& a) {
      return a.segment == r.touch.segment && a.obstacle == r.touch.obstacle;
    });
    if (!held && frame.t <= r.until) next.push_back(r);
  }
  touches_ = next;
  std::vector<AllowedTouch> out;
  for (const Released& r : touches_) out.push_back(r.touch);
  return out;
}

FrameVerdict CollisionFilter::accept(const ProposedFrame& frame) {
  body_.set_allowed_touches(frame_touches(frame));
  if (!start_ && frame.previous) {
    const Stopwatch clock(stats_.times.checks);
    start_ = body_.evaluate(*frame.previous);
    ++stats_.evaluations;
  }
  const int n = figure_->dof_count();
  std::vector<bool> mask(std::size_t(n), true);
  if (frame.free_dofs && frame.free_dofs->size() == std::size_t(n)) mask = *frame.free_dofs;
  else
    for (int i = 0; i < std::min(6, n); ++i) mask[std::size_t(i)] = false;
  if (frame.round == 0) {
    if (frame.t > last_t_) frame_dt_ = frame.t - last_t_;
    last_t_ = frame.t;
  }

  if (plan_.poses.empty() || options_.mode != AvoidMode::Full) {
    if (std::optional<FrameVerdict> again = repeated(frame, mask)) {
      if (options_.mode != AvoidMode::Off) watch_goals(frame, mask, *again);
      return *again;
    }
    const std::array<int, 7> before{stats_.frames_corrected,  stats_.frames_colliding,    stats_.answers_swept,
                                    stats_.answers_cut_back,   stats_.frames_held_back,    stats_.frames_held_waiting,
                                    stats_.frames_limit_yielded};
    FrameVerdict v = avoid(frame, *frame.proposed, mask);
    if (frame.round == 0 && options_.mode != AvoidMode::Off && v.escape.empty() && frame.proposed && frame.previous) {
      repeat_ = {true, *frame.proposed, *frame.previous,
                 frame.constraints ? *frame.constraints : std::vector<IkConstraint>{}, mask,
                 body_.allowed_touches(), v, last_answer_.free, {}};
      const std::array<int, 7> after{stats_.frames_corrected,  stats_.frames_colliding,    stats_.answers_swept,
                                     stats_.answers_cut_back,   stats_.frames_held_back,    stats_.frames_held_waiting,
                                     stats_.frames_limit_yielded};
      for (std::size_t i = 0; i < after.size(); ++i) repeat_.counted[i] = after[i] - before[i];
    } else if (frame.round == 0) {
      repeat_.set = false;
    }
    if (frame.round == 0 && options_.mode != AvoidMode::Off) watch_goals(frame, mask, v);
    return v;
  }
  repeat_.set = false;
  // Following an escape path: its DOFs take the path's next pose, the rest of the body keeps its
  // behaviours (re-solved around them if a support or balance slipped) and its clearance.
  if (frame.round == 0) plan_.next = std::min(plan_.next + 1, plan_.poses.size() - 1);
  const Eigen::VectorXd& target = plan_.poses[plan_.next];
  Eigen::VectorXd proposed = *frame.proposed;
  std::vector<bool> rest = mask;
  for (int k : plan_.dofs) {
    proposed[k] = target[k];
    rest[std::size_t(k)] = false;
  }
  if (frame.constraints && !frame.constraints->empty()) {
    const Stopwatch clock(stats_.times.following);
    if (!supports_hold(proposed, *frame.constraints))
      proposed = solve_ik(*figure_, ik_data_, proposed, *frame.constraints, options_.ik, &rest).q;
  }
  FrameVerdict v = avoid(frame, proposed, rest);
  v.escape = plan_.which;  // the frame's pose comes from that escape
  if (frame.round == 0) ++stats_.frames_following;
  double off = 0.0;
  for (int k : plan_.dofs) off = std::max(off, std::abs(v.q[k] - target[k]));
  if (off > 1e-6 && frame.round == 0) {
    // Not followed (the figure waited): try the same pose next frame, give up after a few. Held
    // back by the speed limit, the figure went part of the way: no miss.
    plan_.next = plan_.next > 0 ? plan_.next - 1 : 0;
    if (!v.held_back && ++plan_.misses > 3) plan_ = {};
  } else if (plan_.next + 1 >= plan_.poses.size()) {
    plan_ = {};  // arrived: the behaviours take over from the far side of the obstacle
  }
  return v;
}

std::optional<FrameVerdict> CollisionFilter::repeated(const ProposedFrame& frame, const std::vector<bool>& mask) {
  const Repeat& r = repeat_;
  if (!r.set || frame.round != 0 || !frame.proposed || !frame.previous || !same_values(*frame.proposed, r.proposed) ||
      !same_values(*frame.previous, r.previous) || mask != r.mask)
    return std::nullopt;
  const std::size_t count = frame.constraints ? frame.constraints->size() : 0;
  if (count != r.constraints.size()) return std::nullopt;
  for (std::size_t i = 0; i < count; ++i)
    if (!((*frame.constraints)[i] == r.constraints[i])) return std::nullopt;  // every field (ik.hpp)
  const std::vector<AllowedTouch>& touches = body_.allowed_touches();
  if (touches.size() != r.touches.size()) return std::nullopt;
  for (std::size_t i = 0; i < touches.size(); ++i)
    if (touches[i].segment != r.touches[i].segment || touches[i].obstacle != r.touches[i].obstacle ||
        touches[i].depth != r.touches[i].depth)
      return std::nullopt;
  ++stats_.frames;
  ++stats_.frames_repeated;
  stats_.frames_corrected += r.counted[0];
  stats_.frames_colliding += r.counted[1];
  stats_.answers_swept += r.counted[2];
  stats_.answers_cut_back += r.counted[3];
  stats_.frames_held_back += r.counted[4];
  stats_.frames_held_waiting += r.counted[5];
  stats_.frames_limit_yielded += r.counted[6];
  last_answer_ = {r.verdict.q, r.free};
  FrameVerdict v = r.verdict;
  v.iterations = 0;  // nothing was done this frame
  return v;
}

CollisionFilter::SegmentSpeeds CollisionFilter::segment_speeds(const Eigen::VectorXd& from,
                                                               const Eigen::VectorXd& to) const {
  const std::size_t segs = segment_dofs_.size();
  const int root_dofs = figure_->segments.empty() ? 0 : figure_->segments[0].dof_count();
  SegmentSpeeds out;
  out.all.assign(segs, 0.0);
  for (std::size_t s = 0; s < segs; ++s) {
    double relative = 0.0;
    for (const auto& [k, lever] : segment_dofs_[s]) {
      const double v = std::abs(to[k] - from[k]) * lever;
      out.all[s] += v;
      if (k >= root_dofs) relative += v;
    }
    out.fastest_obstacle = std::max(out.fastest_obstacle, out.all[s]);
    out.fastest_relative = std::max(out.fastest_relative, relative);
  }
  return out;
}

int CollisionFilter::passable_samples(const Eigen::VectorXd& from, const Eigen::VectorXd& to, int steps,
                                      const SegmentSpeeds& speeds) {
  const double tol = options_.body.penetration_tolerance;
  auto samples = [&](double distance, double speed) {
    if (!(speed > 0)) return steps;
    return int(std::min(double(steps), std::floor(0.999 * (distance + tol) / speed * steps)));
  };
  // Pairs not measured are at least the horizon apart.
  int skip = samples(options_.body.proximity.horizon, std::max(speeds.fastest_obstacle, 2.0 * speeds.fastest_relative));
  for (const ProximityTerm& t : body_.report().terms) {
    if (t.kind == ProximityTerm::Kind::Floor) continue;  // the floor never makes a pose impassable
    const std::size_t a = std::size_t(body_.shape_segment(t.shape));
    double speed = speeds.all[a];
    if (t.kind == ProximityTerm::Kind::Part) {
      const std::size_t b = std::size_t(body_.shape_segment(t.other));
      const auto& ca = segment_dofs_[a];
      const auto& cb = segment_dofs_[b];
      std::size_t common = 0;  // the shared ancestors' DOFs move both parts rigidly
      while (common < ca.size() && common < cb.size() && ca[common].first == cb[common].first) ++common;
      speed = 0.0;
      for (std::size_t i = common; i < ca.size(); ++i) speed += std::abs(to[ca[i].first] - from[ca[i].first]) * ca[i].second;
      for (std::size_t i = common; i < cb.size(); ++i) speed += std::abs(to[cb[i].first] - from[cb[i].first]) * cb[i].second;
    }
    skip = std::min(skip, samples(t.distance, speed));
    if (skip <= 0) return 0;
  }
  return skip;
}

std::optional<Eigen::VectorXd> CollisionFilter::blocked_motion(const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                                                               double to_clearance) {
  // The samples of the motion as goal_escape.hpp cuts one (a zero motion has one step and,
  // below, no sample checked).
  const int steps = motion_steps(from, to, options_.motion_step);
  // Conservative advancement over the same samples: from a measured sample, each pair it measured
  // closes at most at its own speed (passable_samples: only the DOFs of its parts' chains, not
  // the ones moving both rigidly), every other pair is at least the horizon apart, so the samples
  // that cannot bring any pair deeper than the tolerance are skipped unmeasured. A skip never
  // passes the first impassable sample, so the answer is the one every sample would give, with
  // one gap (which the whole-body bound before had too): a pair within its allowed touch is not
  // in the report, so it counts as the horizon apart and could sink past its allowance unseen.
  // Near `to`, whose pairs are not at hand, the whole body's bound: no point moves farther than
  // `speed` per unit of the motion's parameter (a part-part pair closes at most twice that).
  // (Allowed touches are not in the clearance: their depth is not bounded.)
  double speed = 0.0;
  for (int k = 0; k < int(dof_reach_.size()) && k < from.size(); ++k)
    speed += std::abs(to[k] - from[k]) * dof_reach_[std::size_t(k)];
  speed *= 2.0;
  const double tol = options_.body.penetration_tolerance;
  // Samples within (to_clearance + tolerance) / speed of `to` are passable too: the motion is
  // free once it reaches them.
  auto passable_after = [&](double c) { return int(std::floor(0.999 * (c + tol) / speed * steps)); };
  int end = steps;
  if (speed > 0 && to_clearance + tol > 0)
    end = std::max(1, steps - passable_after(to_clearance));
  else if (speed == 0)
    end = 1;
  Eigen::VectorXd last = from;
  std::optional<SegmentSpeeds> speeds;  // passable_samples' bounds, once the first skip is tried
  for (int i = 1; i < end; ++i) {
    const Eigen::VectorXd q = motion_sample(from, to, i, steps);
    ++stats_.evaluations;
    const BodyEvaluation e = body_.evaluate(q);
    if (passable(e, tol)) {
      last = q;
      if (speed > 0 && e.clearance + tol > 0) {
        if (!speeds) speeds = segment_speeds(from, to);
        const int skip = passable_samples(from, to, steps, *speeds);
        if (skip > 0) {
          i = std::min(end - 1, i + skip);
          last = motion_sample(from, to, i, steps);
        }
      }
      continue;
    }
    // Close in on where the motion first hits, so the pose returned lies next to what it hits
    // (its near pairs then give clearance planes there).
    double lo = double(i - 1) / steps, hi = double(i) / steps;
    for (int b = 0; b < options_.motion_bisections; ++b) {
      const double mid = 0.5 * (lo + hi);
      const Eigen::VectorXd m = from + mid * (to - from);
      ++stats_.evaluations;
      if (passable(body_.evaluate(m), options_.body.penetration_tolerance)) {
        lo = mid;
        last = m;
      } else {
        hi = mid;
      }
    }
    return last;
  }
  return std::nullopt;
}

ClearanceConstraintOptions CollisionFilter::clearance_options() const {
  ClearanceConstraintOptions c = options_.clearance;
  if (options_.rank_supports) c.priority = 1;  // below the supports' level 0, above every goal
  return c;
}

std::vector<IkConstraint> CollisionFilter::ranked_for_resolve(const std::vector<IkConstraint>& behaviours) const {
  std::vector<IkConstraint> out = behaviours;
  if (!options_.rank_supports) return out;
  // Supports in level 0, the clearance planes in level 1, then the goals' own levels in their
  // order, each split into its position goals and (below them) its orientation goals.
  std::vector<int> levels;
  for (const IkConstraint& c : behaviours)
    if (!c.is_support) levels.push_back(c.priority);
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  for (IkConstraint& c : out) {
    if (c.is_support) {
      c.priority = 0;
      continue;
    }
    const int rank = int(std::lower_bound(levels.begin(), levels.end(), c.priority) - levels.begin());
    const bool below = options_.rank_positions && c.type == IkConstraint::Type::Orientation;
    c.priority = 2 + 2 * rank + (below ? 1 : 0);
  }
  return out;
}

bool CollisionFilter::supports_hold(const Eigen::VectorXd& q, const std::vector<IkConstraint>& constraints) {
  forward_kinematics(*figure_, ik_data_, q);
  for (const IkConstraint& c : constraints) {
    if (!c.is_support) continue;
    const double limit = c.type == IkConstraint::Type::Balance ? c.margin + 1e-3 : options_.support_tolerance;
    if (constraint_residual(*figure_, ik_data_, c) > limit) return false;
  }
  return true;
}

FrameVerdict CollisionFilter::avoid(const ProposedFrame& frame, const Eigen::VectorXd& proposed,
                                    const std::vector<bool>& mask) {
  FrameVerdict v;
  if (frame.round == 0) ++stats_.frames;
  std::optional<Stopwatch> clock;
  clock.emplace(stats_.times.checks);
  // Without the gradient: most proposals are free, and a correction's first descent measures
  // the proposal with its gradient itself.
  const BodyEvaluation e0 = body_.evaluate(proposed);
  ++stats_.evaluations;
  v.q = proposed;
  v.clearance = e0.clearance;
  v.potential = e0.potential;
  v.closest_pair = e0.closest_pair;
  const bool have_previous = frame.previous && frame.previous->size() == proposed.size();
  // A free proposal must also be reachable from the last accepted pose: a hand must not jump
  // through a shelf board between two frames. `cut` is the last free pose of the straight
  // joint-space motion when that motion collides.
  // Only a motion from a free pose is checked (from a colliding one every motion would fail).
  std::optional<Eigen::VectorXd> cut;
  clock.reset();  // was_free times its own measurement (into checks): not twice
  if (options_.mode != AvoidMode::Off && e0.free && have_previous && was_free(*frame.previous)) {
    clock.emplace(stats_.times.motion_checks);
    const long before = stats_.evaluations;
    cut = blocked_motion(*frame.previous, proposed, e0.clearance);
    stats_.motion_evaluations += stats_.evaluations - before;
  }
  clock.reset();
  if (options_.mode == AvoidMode::Off || (e0.free && !cut)) {
    const BodyEvaluation* e = &e0;
    const std::optional<Held> held = held_back(frame, mask, v.q);
    if (held) {
      e = &held->e;
      v.q = held->q;
      v.clearance = e->clearance;
      v.potential = e->potential;
      v.closest_pair = e->closest_pair;
      v.held_back = true;
    }
    if ((frame.round == 0 || e->free) && e->clearance < stats_.min_clearance) {
      stats_.min_clearance = e->clearance;
      stats_.min_clearance_pair = e->closest_pair;
    }
    if (!e->free) ++stats_.frames_colliding;
    last_answer_ = {v.q, e->free};
    return v;
  }

  // The behaviours' constraints (ranked for the re-solve), then one set of clearance planes per
  // body pair, each pair's replaced by its newest measurement.
  const std::size_t behaviour_count = frame.constraints ? frame.constraints->size() : 0;
  const std::vector<IkConstraint> behaviours =
      frame.constraints ? ranked_for_resolve(*frame.constraints) : std::vector<IkConstraint>{};
  ClearancePlanes planes(clearance_options());
  std::vector<IkConstraint> constraints;
  bool previous_free = false;
  Eigen::VectorXd previous, g_prev;
  BodyEvaluation e_prev;
  if (have_previous) {
    const Stopwatch measure(stats_.times.checks);
    previous = figure_->clamp(*frame.previous);
    e_prev = body_.evaluate(previous, g_prev, &mask);  // with the gradient a descent from it starts with
    ++stats_.evaluations;
    previous_free = e_prev.free;
    // What was apart on the last accepted frame stays apart.
    if (behaviour_count > 0) planes.update(e_prev);
  }

  int iterations = 0;
  std::string escape_run;
  struct Candidate {
    bool set = false;
    Eigen::VectorXd q;
    BodyEvaluation e;
  };
  Candidate met;         // free, behaviours kept: the answer
  Candidate free_only;   // free, but a contact or balance is off
  Candidate least;       // least penetrating
  auto offer = [&](Candidate& c, const Eigen::VectorXd& q, const BodyEvaluation& e) {
    if (!c.set || e.clearance > c.e.clearance) c = {true, q, e};
  };
  // Descent and behaviours alternating from q, until a free pose keeps the behaviours. `at`: q as
  // measured with its gradient (each round's re-solved pose), so the descent does not measure it
  // again.
  struct Measured {
    Eigen::VectorXd q;
    BodyEvaluation e;
    Eigen::VectorXd g;
  };
  auto correct = [&](Eigen::VectorXd q) {
    std::optional<Measured> at;
    for (int round = 0; round < std::max(1, options_.rounds) && !met.set; ++round) {
      // 1. Avoidance: the pose of least potential near the proposal.
      std::optional<Stopwatch> phase;
      phase.emplace(stats_.times.descent);
      DescentResult d = descend(body_, q, proposed, &mask, options_.descent, {},
                                at ? MeasuredPose{&at->q, &at->e, &at->g} : MeasuredPose{});
      iterations += d.iterations;
      if (!d.free && have_previous) {
        // Approach the proposal from the last accepted pose instead: minimise the same objective
        // starting from that side of the obstacle (it stops where the potential starts).
        DescentOptions from_prev = options_.descent;
        from_prev.stop_when_free = false;
        DescentResult p = descend(body_, previous, proposed, &mask, from_prev, {}, {&previous, &e_prev, &g_prev});
        iterations += p.iterations;
        if (p.free || p.clearance > d.clearance) d = p;
      }
      phase.reset();  // escape() times its walk and search itself
      if (!d.free && options_.mode == AvoidMode::Full && stuck_in_collision(d)) {
        std::string which;
        DescentResult esc = escape(d.q, proposed, mask, which, iterations);
        if (escape_run.empty() || which == "search") escape_run = which;
        if (esc.free) d = esc;
      }
      const BodyEvaluation& ed = d.evaluation;
      if (ed.free) offer(free_only, d.q, ed);
      else offer(least, d.q, ed);
      if (behaviour_count == 0) {
        if (ed.free) met = {true, d.q, ed};
        return;
      }
      // 2. Back through the behaviours, keeping what the avoidance moved apart apart.
      phase.emplace(stats_.times.resolve);
      planes.update(ed);
      constraints = behaviours;
      planes.append_to(constraints);
      const IkResult ik = solve_ik(*figure_, ik_data_, d.q, constraints, options_.ik, &mask);
      ++stats_.resolves;
      stats_.resolve_iterations += ik.iterations;
      // The descended pose unchanged (nothing to re-solve, or the solve did not move it) was measured.
      at.reset();
      if (!(ik.q == d.q)) {
        at = Measured{ik.q, {}, {}};
        at->e = body_.evaluate(ik.q, at->g, &mask);
        ++stats_.evaluations;
      }
      const BodyEvaluation& e = at ? at->e : ed;
      const bool kept = supports_hold(ik.q, behaviours);
      if (e.free && kept) met = {true, ik.q, e};
      else if (e.free) offer(free_only, ik.q, e);
      else offer(least, ik.q, e);
      // Planes for what came close or penetrates in the re-solved pose, for the next round.
      planes.update(e);
      q = ik.q;
    }
  };
  // A free pose that keeps the behaviours; else the last accepted pose (free, it kept them: the
  // figure waits a frame rather than let go of a contact or its balance); else a free pose;
  // else the least penetrating one. `settled`: the behaviours need no re-solve from the answer.
  Candidate hold;
  if (previous_free && behaviour_count > 0) hold = {true, previous, e_prev};
  bool settled = false;
  auto choose = [&]() -> const Candidate* {
    settled = met.set || hold.set;
    if (met.set) return &met;
    if (hold.set) return &hold;
    return free_only.set ? &free_only : &least;
  };
  // The supports and the clearance of `q` re-solved without the goals; the pose if it is free,
  // keeps the supports and is reachable from the last accepted pose.
  auto replant = [&](const Eigen::VectorXd& q, const BodyEvaluation& eq, const std::vector<IkConstraint>& all,
                     ClearancePlanes held, const Eigen::VectorXd& from,
                     const std::vector<bool>& dofs) -> std::optional<Candidate> {
    const Stopwatch phase(stats_.times.cut_backs);
    std::vector<IkConstraint> keep;
    for (const IkConstraint& c : all)
      if (c.is_support) keep.push_back(c);
    held.update(eq);
    held.append_to(keep);
    const IkResult ik = solve_ik(*figure_, ik_data_, q, keep, options_.ik, &dofs);
    iterations += ik.iterations;
    const BodyEvaluation e = body_.evaluate(ik.q);
    ++stats_.evaluations;
    if (!e.free || !supports_hold(ik.q, all) || blocked_motion(from, ik.q, e.clearance)) return std::nullopt;
    return Candidate{true, ik.q, e};
  };
  correct(cut ? *cut : proposed);
  const Candidate* chosen = choose();
  // The answer's own motion from the last accepted pose must be free too (a correction must not
  // jump a thin obstacle between two frames). When it hits, correct again from the last free
  // point of that motion, keeping what is near there apart; after sweep_retries such attempts,
  // take that last free point itself if it keeps the supports (the figure moves up to the
  // obstacle), else wait on the last accepted pose.
  if (previous_free && options_.mode != AvoidMode::Off && options_.sweep_retries >= 0 && chosen != &hold) {
    for (int attempt = 0; chosen != &hold; ++attempt) {
      std::optional<Stopwatch> sweep;
      sweep.emplace(stats_.times.sweeps);
      const long before = stats_.evaluations;
      const std::optional<Eigen::VectorXd> hit = blocked_motion(previous, chosen->q, chosen->e.clearance);
      stats_.sweep_evaluations += stats_.evaluations - before;
      if (!hit) break;
      if (attempt == 0 && frame.round == 0) ++stats_.answers_swept;
      const BodyEvaluation eh = body_.evaluate(*hit);
      ++stats_.evaluations;
      sweep.reset();
      if (attempt >= options_.sweep_retries) {
        met = free_only = least = {};
        // (mid-motion a planted foot may dip into the floor: then that pose is not free)
        if (eh.free && (behaviour_count == 0 || supports_hold(*hit, behaviours))) met = {true, *hit, eh};
        else if (eh.free) free_only = {true, *hit, eh};
        else least = {true, *hit, eh};
        // Mid-motion the interpolated legs let the planted feet slide: re-plant them from there
        // (the supports and the clearance only, no goals, so the pose stays where the motion got).
        if (!met.set && behaviour_count > 0) {
          if (const std::optional<Candidate> r = replant(*hit, eh, behaviours, planes, previous, mask)) met = *r;
        }
        chosen = choose();
        if (frame.round == 0) ++stats_.answers_cut_back;
        break;
      }
      if (behaviour_count > 0) planes.update(eh);
      met = free_only = least = {};
      correct(*hit);
      chosen = choose();
    }
  }
  // The speed limit: an answer moving some site too fast is taken only part of the way (the pose
  // between keeps the supports: the timeline need not re-solve it).
  Candidate limited;
  if (std::optional<Held> held = held_back(frame, mask, chosen->q)) {
    limited = {true, std::move(held->q), std::move(held->e)};
    chosen = &limited;
    settled = true;
    v.held_back = true;
  }
  v.q = chosen->q;
  v.changed = !settled;
  v.clearance = chosen->e.clearance;
  v.potential = chosen->e.potential;
  v.closest_pair = chosen->e.closest_pair;
  v.iterations = iterations;
  v.escape = escape_run;
  stats_.iterations += iterations;
  if (frame.round == 0) ++stats_.frames_corrected;
  if (chosen->e.clearance < stats_.min_clearance) {
    stats_.min_clearance = chosen->e.clearance;
    stats_.min_clearance_pair = chosen->e.closest_pair;
  }
  if (!chosen->e.free) ++stats_.frames_colliding;
  last_answer_ = {v.q, chosen->e.free};
  return v;
}

double CollisionFilter::site_step(const Eigen::VectorXd& q) {
  forward_kinematics(*figure_, ik_data_, q);
  return largest_site_move(*figure_, ik_data_, step_from_);
}

std::optional<CollisionFilter::Held> CollisionFilter::held_back(const ProposedFrame& frame,
                                                                const std::vector<bool>& mask,
                                                                const Eigen::VectorXd& answer) {
  if (options_.mode == AvoidMode::Off || !(options_.max_site_speed > 0) || !frame.previous ||
      frame.previous->size() != answer.size() || figure_->sites.empty())
    return std::nullopt;
  const double bound = options_.max_site_speed * frame_dt_;
  const Eigen::VectorXd previous = figure_->clamp(*frame.previous);
  forward_kinematics(*figure_, ik_data_, previous);
  site_positions(*figure_, ik_data_, step_from_);
  const double wanted = site_step(answer);
  if (wanted <= bound) return std::nullopt;

  const Stopwatch clock(stats_.times.held_back);
  const std::vector<IkConstraint> none;
  const std::vector<IkConstraint>& behaviours = frame.constraints ? *frame.constraints : none;
  std::vector<IkConstraint> supports;
  for (const IkConstraint& c : ranked_for_resolve(behaviours))
    if (c.is_support) supports.push_back(c);
  // Supports the pose before does not keep (a contact planted anew this frame, balance over a new
  // support) are the motion's to meet, and no pose between keeps them: the limit yields.
  const bool keep_supports = !supports.empty();
  if (keep_supports && !supports_hold(previous, behaviours)) {
    if (frame.frame != yielded_frame_) {
      ++stats_.frames_limit_yielded;
      yielded_frame_ = frame.frame;
    }
    return std::nullopt;
  }
  if (frame.frame != held_frame_) {
    ++stats_.frames_held_back;
    held_frame_ = frame.frame;
  }
  stats_.largest_step_wanted = std::max(stats_.largest_step_wanted, wanted);
  // The pose between: each DOF taken part of its way to the answer, a DOF that alone would move
  // some site farther (an arm swinging) less than one that moves every site a little (the pelvis
  // rising), so the figure's slow parts keep up with the motion while its fast ones are held back:
  // DOF k moves min(1, tau / reach_k) of its way, reach_k the farthest a site moves when DOF k
  // alone moves all the way, tau the largest (bisected) that keeps every site within a little
  // less than the bound. If a planted contact slid or dipped there (or balance is off, or
  // something penetrates), the supports and clearance are re-solved without the goals (as a
  // cut-back answer's, so the pose stays where the motion got). Accepted if it is free and its
  // motion from the pose before passes (checked), it keeps the supports and it moves no site more
  // than the bound; else tau shrinks; last, the figure waits on the pose before.
  const BodyEvaluation e_prev = body_.evaluate(previous);
  ++stats_.evaluations;
  ClearancePlanes planes(clearance_options());
  planes.update(e_prev);
  const double target = 0.98 * bound;
  const Eigen::Index n = answer.size();
  const Eigen::VectorXd delta = answer - previous;
  Eigen::VectorXd reach = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < n; ++k)
    if (delta[k] != 0.0) {
      Eigen::VectorXd one = previous;
      one[k] = answer[k];
      reach[k] = site_step(one);
    }
  auto between = [&](double tau) {
    Eigen::VectorXd q = previous;
    for (Eigen::Index k = 0; k < n; ++k)
      if (reach[k] > 0) q[k] += std::min(1.0, tau / reach[k]) * delta[k];
    return figure_->clamp(q);
  };
  double lo = 0.0, hi = reach.maxCoeff();
  for (int b = 0; b < 12; ++b) {
    const double mid = 0.5 * (lo + hi);
    (site_step(between(mid)) <= target ? lo : hi) = mid;
  }
  double tau = lo;
  for (int attempt = 0; attempt < options_.hold_back_tries && tau > 0; ++attempt) {
    Eigen::VectorXd q = between(tau);
    BodyEvaluation e = body_.evaluate(q);
    ++stats_.evaluations;
    if (keep_supports && (!e.free || !supports_hold(q, behaviours))) {
      planes.update(e);
      std::vector<IkConstraint> keep = supports;
      planes.append_to(keep);
      // Regularised toward the pose between (well-posed: it stays near it instead of wherever an
      // unregularised solve's iterations go).
      IkOptions near = options_.ik;
      near.regularization = 1e-2;
      near.reference = q;
      q = solve_ik(*figure_, ik_data_, q, keep, near, &mask).q;
      e = body_.evaluate(q);
      ++stats_.evaluations;
    }
    const double step = site_step(q);
    bool ok = step <= bound && (!keep_supports || supports_hold(q, behaviours));
    if (ok && e_prev.free) ok = e.free && !blocked_motion(previous, q, e.clearance);
    else if (ok) ok = e.clearance >= std::min(e_prev.clearance, 0.0);  // from a colliding pose: no deeper
    if (ok) return Held{std::move(q), std::move(e)};
    tau *= step > bound ? target / step : 0.5;
  }
  if (frame.frame != waiting_frame_) {
    ++stats_.frames_held_waiting;
    waiting_frame_ = frame.frame;
  }
  return Held{previous, e_prev};
}

bool CollisionFilter::was_free(const Eigen::VectorXd& q) {
  if (last_answer_.q.size() == q.size() && last_answer_.q == q) return last_answer_.free;
  const Stopwatch clock(stats_.times.checks);
  ++stats_.evaluations;
  return body_.evaluate(q).free;
}

void CollisionFilter::watch_goals(const ProposedFrame& frame, const std::vector<bool>& mask, FrameVerdict& v) {
  if (!frame.constraints || !frame.proposed) return;
  const Figure& fig = *figure_;
  const int n = fig.dof_count();
  // The limb goals of this frame's motions: point goals (not supports) moving a few DOFs.
  // Each escape aims at its goal where the goal's motion ends (ProposedFrame::final_constraints):
  // a reach still moving through an obstacle has its final point beyond it.
  const std::vector<IkConstraint>* ends =
      options_.escape_to_final_goal && frame.final_constraints &&
              frame.final_constraints->size() == frame.constraints->size()
          ? frame.final_constraints
          : nullptr;
  struct Goal {
    const IkConstraint* c;
    std::vector<bool> dofs;
    const IkConstraint* aim;  // what an escape aims at: c, or c where its motion ends
  };
  std::vector<Goal> goals;
  for (std::size_t i = 0; i < frame.constraints->size(); ++i) {
    const IkConstraint& c = (*frame.constraints)[i];
    if (c.is_support || c.type != IkConstraint::Type::PointToPoint || c.point.segment < 0) continue;
    std::vector<bool> d = c.joints.resolve(fig, c.point.segment);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      d[std::size_t(i)] = d[std::size_t(i)] && mask[std::size_t(i)] && i >= 6;
      count += d[std::size_t(i)] ? 1 : 0;
    }
    const IkConstraint* aim = &c;
    if (ends) {
      const IkConstraint& e = (*ends)[i];
      if (e.type == c.type && e.name == c.name && e.point.segment == c.point.segment) aim = &e;
    }
    if (count > 0 && count <= options_.goal_max_dofs) goals.push_back({&c, std::move(d), aim});
  }
  if (goals.empty()) return;
  std::vector<double> proposed_error(goals.size()), accepted_error(goals.size());
  forward_kinematics(fig, ik_data_, *frame.proposed);
  for (std::size_t g = 0; g < goals.size(); ++g) proposed_error[g] = constraint_residual(fig, ik_data_, *goals[g].c);
  forward_kinematics(fig, ik_data_, v.q);
  for (std::size_t g = 0; g < goals.size(); ++g) accepted_error[g] = constraint_residual(fig, ik_data_, *goals[g].c);
  bool any_held = false;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    const IkConstraint& c = *goals[g].c;
    GoalHold& hold = holds_.try_emplace(c.name, options_.goal_hold, options_.goal_patience).first->second;
    const bool stuck = hold.update(accepted_error[g], proposed_error[g]);
    any_held = any_held || hold.held();
    if (!stuck || options_.mode != AvoidMode::Full || !plan_.poses.empty() || !v.escape.empty()) continue;
    auto retry = retry_at_.find(c.name);
    if (retry != retry_at_.end() && frame.frame < retry->second) continue;
    // A local minimum of this goal: escape it over the DOFs its motion moves.
    GoalEscapeOptions eo = options_.goal_escape;
    // The path is played one pose a frame, at most escape_speed: the escape checks it (and returns
    // its poses) at least that finely, so every pose played is one it checked.
    const double frame_step = std::max(1e-3, options_.escape_speed * frame_dt_);
    if (eo.motion_step <= 0 || eo.motion_step > frame_step) eo.motion_step = frame_step;
    eo.walk.seed = options_.walk.seed + 0x9e3779b97f4a7c15ULL * (++walk_counter_);
    const double seconds_before = stats_.times.goal_escapes;
    std::optional<Stopwatch> clock;
    clock.emplace(stats_.times.goal_escapes);
    // Towards where the goal's motion ends if the limb can get there free from here, else (an end
    // the rest of the body has yet to move towards) towards this frame's target.
    const double tolerance = proposed_error[g] + 0.5 * options_.goal_hold;
    const bool two_aims = goals[g].aim != &c && goals[g].aim->target != c.target;
    const GoalEscapeResult r = two_aims ? escape_goal(body_, v.q, {*goals[g].aim, c}, goals[g].dofs, tolerance, eo)
                                        : escape_goal(body_, v.q, c, goals[g].dofs, tolerance, eo);
    clock.reset();
    ++stats_.goal_escapes;
    stats_.goal_escape_log.push_back({frame.frame, c.name, two_aims && r.aim == 0, r.success, r.which, r.checks,
                                      r.search_checks, r.cells_checked, r.goal_configuration_checks,
                                      r.goal_configuration.size() > 0, r.path.size(), r.start_error, r.goal_error,
                                      stats_.times.goal_escapes - seconds_before});
    stats_.random_walks += r.walks > 0 ? 1 : 0;
    stats_.searches += r.searches;
    stats_.cells_searched += r.cells_checked;
    stats_.iterations += r.iterations;
    v.escape = r.which;
    hold.reset();
    if (r.success && r.path.size() > 1) {
      ++stats_.goal_escapes_succeeded;
      plan_ = {};
      for (int i = 0; i < n; ++i)
        if (goals[g].dofs[std::size_t(i)]) plan_.dofs.push_back(i);
      plan_.poses = r.path;
      plan_.which = r.which;
    } else {
      retry_at_[c.name] = frame.frame + options_.goal_retry;
    }
  }
  if (any_held) ++stats_.frames_goal_held;
}

std::unique_ptr<PoseFilter> make_avoidance_filter(const Figure& figure, const Scene* scene, AvoidanceOptions options) {
  if (options.mode == AvoidMode::Off) return std::make_unique<PassThroughFilter>();
  return std::make_unique<CollisionFilter>(figure, scene, std::move(options));
}

}  // namespace posture
