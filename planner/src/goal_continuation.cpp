#include "posture/goal_continuation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "posture/behaviour_state.hpp"
#include "posture/motion_check.hpp"
#include "posture/site_travel.hpp"

namespace posture {

namespace {

// m: the first trust region of a frame solved again (shrinks) when no site bound is set.
constexpr double kShrinkTravel = 0.05;

// The rotation `s` of the way from a to b (about the one axis taking a to b).
Eigen::Matrix3d turned(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double s) {
  const Eigen::AngleAxisd d(a.transpose() * b);
  return a * Eigen::AngleAxisd(s * d.angle(), d.axis()).toRotationMatrix();
}

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// The note run_arcs writes for an arc that misses its posture, with this check.
std::string miss_note(const std::string& arc, const PostureCheck& c, const std::string& posture) {
  std::ostringstream s;
  s << "arc " << arc << " ends " << c.contact_error << " m (contacts, " << c.worst << "), " << c.pelvis_error
    << " m (pelvis), " << c.angle_error << " rad from posture '" << posture << "'; ";
  return s.str();
}

// traj.note with the arc's sentence replaced by what `check` says now (dropped if it passes).
void renote(Trajectory& traj, const std::string& arc, const PostureCheck& check, const std::string& posture) {
  const std::string head = "arc " + arc + " ends ";
  const std::size_t at = traj.note.find(head);
  if (at == std::string::npos) return;
  const std::size_t end = traj.note.find("; ", at);
  const std::size_t len = end == std::string::npos ? std::string::npos : end + 2 - at;
  traj.note.replace(at, len, check.ok() ? std::string() : miss_note(arc, check, posture));
  if (check.ok() && traj.note.find(" ends ") == std::string::npos) traj.goal_reached = true;
}

}  // namespace

GoalContinuationResult continue_toward_goal(const Figure& figure, const BodyMap& body, const Seat& seat,
                                            const PostureGoal& goal, BodyProximity& checker, Trajectory& traj,
                                            ArcReport* report, const GoalContinuationOptions& options) {
  if (checker.options().near_within < options.clearance.activation)
    throw std::invalid_argument("continue_toward_goal: the checker's near_within (" +
                                std::to_string(checker.options().near_within) +
                                " m) is below the clearance activation; set BodyProximityOptions::near_within");
  GoalContinuationResult r;
  if (traj.frames.empty()) {
    r.stop = "no frames";
    return r;
  }
  const TrajectoryFrame last = traj.frames.back();
  Eigen::VectorXd q = figure.clamp(last.q);
  const double heading = q[3];
  KinematicsData data(figure);
  forward_kinematics(figure, data, q);
  r.before = r.after = check_posture(figure, data, body, goal, seat, heading);
  if (r.before.ok()) {
    r.stop = "goal met";
    return r;
  }
  if (r.before.contact_error > 0.01) {  // the goal's contacts must be where the stage holds them
    r.stop = "not planted";
    return r;
  }
  BodyEvaluation e = checker.evaluate(q);
  ++r.evaluations;
  if (!e.free) {
    r.stop = "colliding";
    return r;
  }
  r.min_clearance = e.clearance;

  // 0: the supports, where the last frame has them.
  std::vector<IkConstraint> base;
  std::vector<Eigen::Vector3d> planted;
  std::vector<Eigen::Vector2d> feet;
  std::vector<BodyPoint> points;
  for (const GoalContact& c : goal.contacts)
    for (const BodyPoint& p : body.contacts[std::size_t(c.group)].points) {
      IkConstraint k;
      k.type = IkConstraint::Type::PointToPoint;
      k.name = "continue: hold " + body.contacts[std::size_t(c.group)].name;
      k.point = p;
      k.target = world_point(data, p.segment, p.local);
      k.priority = 0;
      k.is_support = true;
      base.push_back(k);
      planted.push_back(k.target);
      points.push_back(p);
      feet.push_back(k.target.head<2>());
    }
  const std::vector<Eigen::Vector2d> support = convex_hull_2d(feet);
  if (goal.balance) {
    IkConstraint b = IkConstraint::balance(support, options.balance_margin, JointSet::all(), 0);
    b.name = "continue: balance";
    b.is_support = true;
    base.push_back(b);
  }
  // 2 and 3: the goal's own pose goals; the pelvis height held where it is (or, from outside the
  // posture's tolerance, raised or lowered into it), the orientations turned along the family.
  std::vector<IkConstraint> goals;
  append_pose_goals(figure, body, goal, seat, heading, 1.0, "continue: ", goals);
  std::vector<Eigen::Matrix3d> from, to;
  double span = 0.0;
  double pelvis_move = 0.0;  // m the held height moves, at pelvis_rate per frame
  double pelvis_low = 0.0;   // m it moves to the bottom of the posture's band (ContinuationVariant::low)
  for (IkConstraint& g : goals) {
    if (g.type == IkConstraint::Type::Orientation) {
      g.priority = 3;
      g.weight = 1.0;  // the check takes the larger of the two angles: they weigh the same
      from.push_back(data.world[std::size_t(g.point.segment)].linear());
      to.push_back(g.rotation);
      span = std::max(span, angle_between(from.back(), to.back()));
    } else {
      g.priority = 2;
      if (g.type == IkConstraint::Type::PointToPlane) {
        const double want = g.target.z(), at = data.world[0].translation().z();
        const double within = std::max(0.0, options.pelvis_tolerance - options.pelvis_margin);
        if (std::abs(at - want) > options.pelvis_tolerance) pelvis_move = std::clamp(at, want - within, want + within) - at;
        pelvis_low = want - within - at;
        g.target = data.world[0].translation();
      }
    }
  }
  // The fingers are moved by nothing here (as in the timeline).
  std::vector<bool> free_dofs(std::size_t(figure.dof_count()), true);
  for (int s = 0; s < figure.segment_count(); ++s)
    for (const ArmBinding& arm : body.arms) {
      const int hand = figure.segment_index(arm.hand);
      if (hand >= 0 && s != hand && figure.is_ancestor(hand, s))
        for (int k = 0; k < figure.segments[std::size_t(s)].dof_count(); ++k)
          free_dofs[std::size_t(figure.segments[std::size_t(s)].first_dof + k)] = false;
    }

  // The planes' margin: what the last frame keeps. A plane the start is already inside of (the
  // filter's 3 mm margin where it settled 2 mm from the beam, or a sensor witness off the true
  // closest point) would hold the lower levels still: the IK accepts no step that leaves it
  // further in. So the margin is lowered, once for the whole stage, until the start meets every
  // plane (a margin following the pose each step would let it creep into the obstacle).
  ClearanceConstraintOptions clearance = options.clearance;
  {
    std::vector<IkConstraint> planes;
    append_clearance_constraints(e, clearance, planes);
    double inside = 0.0;
    for (const IkConstraint& c : planes)
      inside = std::max(inside, -c.normal.dot(world_point(data, c.point.segment, c.point.local) - c.target));
    if (inside > 0.0) clearance.margin -= inside + 1e-4;
  }
  const int max_frames = std::max(0, int(std::floor(options.max_seconds * traj.fps + 1e-9)));
  const double dt = 1.0 / traj.fps;
  const Eigen::VectorXd q_start = q;
  const bool start_ends = r.before.pelvis_error <= options.pelvis_tolerance;
  const BodyEvaluation e_start = e;
  // The arms' DOFs, which a rest pull brings toward the standing pose: the body map's arm chains,
  // each from its hand up to its "to shoulder" segment (the clavicles, for the shipped figure).
  std::vector<bool> in_arm(std::size_t(figure.segment_count()), false);
  for (const ArmBinding& arm : body.arms) {
    const int top = figure.segment_index(arm.shoulder);
    for (int s = figure.segment_index(arm.hand); s >= 0; s = figure.segments[std::size_t(s)].parent) {
      in_arm[std::size_t(s)] = true;
      if (s == top) break;
    }
  }
  std::vector<std::string> arm_dofs;
  for (int s = 0; s < figure.segment_count(); ++s)
    if (in_arm[std::size_t(s)])
      for (int k = 0; k < figure.segments[std::size_t(s)].dof_count(); ++k)
        arm_dofs.push_back(figure.dof_names()[std::size_t(figure.segments[std::size_t(s)].first_dof + k)]);
  const JointSet arms = JointSet::list(arm_dofs);
  const int head = figure.segment_index("head");
  const Eigen::Matrix3d head_from = head >= 0 ? Eigen::Matrix3d(data.world[std::size_t(head)].linear()) : Eigen::Matrix3d::Identity();
  // One continuation of the family with `variant` from the last frame: its frames up to its
  // straightest one (among those within the posture's pelvis tolerance), that frame's check,
  // why it ended, and how many steps it solved.
  struct Run {
    std::vector<TrajectoryFrame> added;
    PostureCheck check;
    std::string stop = "time";
  };
  auto run_variant = [&](const ContinuationVariant& variant) {
    Run run;
    run.check = r.before;
    Eigen::VectorXd q = q_start;
    BodyEvaluation e = e_start;
    const double step = variant.step > 0 ? variant.step : options.step;
    const int ramp = std::max(1, int(std::ceil(span / step)));
    // A start outside the pelvis tolerance is no end: any end within it is better.
    double best = start_ends ? r.before.angle_error : std::numeric_limits<double>::infinity();
    std::size_t best_count = 0;  // frames up to the straightest
    double window_start = best;  // the error `patience` frames ago (at s = 1)
    int held = 0;
    // One solve of the family at s from q with the planes of `planes`; on success `next` and `en`
    // are the new frame and its evaluation, else `failed` says why (and en, for a collision, what).
    std::vector<IkConstraint> constraints;
    Eigen::VectorXd next;
    BodyEvaluation en;
    IkResult ik;
    PostureCheck check;
    Eigen::Vector3d com;
    double lowered = 0.0;  // m below the held pelvis height, this frame (a dip; or, negative, the rise)
    bool dipping = false;   // still going down or coming back up
    bool moving = false;    // the held pelvis height still moving (a dip, or the start's rise)
    // The site bound: the sites of the frame before, and how far an answer moves the farthest.
    const double bound = options.max_site_speed > 0.0 ? options.max_site_speed * dt : 0.0;
    std::vector<Eigen::Vector3d> sites_before(bound > 0.0 ? figure.sites.size() : 0);
    std::size_t held_count = 0;  // constraints' supports, balance and planes (the rest: the goals)
    const auto site_step = [&](const Eigen::VectorXd& to) {
      forward_kinematics(figure, data, to);
      return largest_site_move(figure, data, sites_before);
    };
    const auto note_sites = [&](const Eigen::VectorXd& at) {
      if (bound <= 0.0) return;
      forward_kinematics(figure, data, at);
      site_positions(figure, data, sites_before);
    };
    // The checks of a frame `to` reached from `from`: free, the feet planted, balanced, the move
    // free; sets en, com and check, or `failed`.
    auto verify = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to, std::string& failed) {
      en = checker.evaluate(to);
      ++r.evaluations;
      if (!en.free) {
        failed = "collision (" + en.closest_pair + ", " + std::to_string(en.clearance) + " m)";
        return false;
      }
      forward_kinematics(figure, data, to);
      double slip = 0.0;
      for (std::size_t i = 0; i < points.size(); ++i)
        slip = std::max(slip, (world_point(data, points[i].segment, points[i].local) - planted[i]).norm());
      if (slip > options.support_tolerance) {
        failed = "support";
        return false;
      }
      com = data.com;
      if (goal.balance && polygon_inside_distance(support, com.head<2>()) < 0.0) {
        failed = "balance";
        return false;
      }
      check = check_posture(figure, data, body, goal, seat, heading);
      // The move from the frame before, every motion_step rad (motion_sample's poses).
      MotionCheck m = check_motion(checker, from, to, options.motion_step);
      r.evaluations += m.checked;
      if (!m.free) {
        en = std::move(m.hit);
        failed = "motion (" + en.closest_pair + ", " + std::to_string(en.clearance) + " m)";
        return false;
      }
      return true;
    };
    auto attempt = [&](double s, const ClearancePlanes& planes, std::string& failed, double travel = 0.0) {
      constraints = base;
      const std::size_t first_plane = constraints.size();
      planes.append_to(constraints);
      for (std::size_t i = first_plane; i < constraints.size(); ++i) constraints[i].tolerance = options.plane_tolerance;
      held_count = constraints.size();
      std::size_t o = 0;
      for (IkConstraint g : goals) {
        if (g.type == IkConstraint::Type::Orientation) {
          g.rotation = turned(from[o], to[o], s);
          ++o;
        } else if (g.type == IkConstraint::Type::PointToPlane) {
          g.target.z() -= lowered;
        }
        constraints.push_back(g);
      }
      if (variant.head_pitch && head >= 0 && dipping) {
        IkConstraint h;
        h.type = IkConstraint::Type::Orientation;
        h.name = "continue: head down";
        h.point = {head, Eigen::Vector3d::Zero()};
        h.rotation = turned(head_from, heading_rotation(heading, 0.0, *variant.head_pitch), s);
        h.priority = variant.head_priority;
        h.weight = variant.head_weight;
        constraints.push_back(h);
      }
      if (variant.rest > 0) {
        IkConstraint j = IkConstraint::toward_joints(q_start + s * (figure.neutral() - q_start), arms,
                                                     variant.rest_priority, variant.rest);
        j.name = "continue: arms down";
        constraints.push_back(j);
      }
      IkOptions ik_options = options.ik;
      ik_options.reference = q;
      ik_options.max_site_travel = travel;
      ik = solve_ik(figure, data, q, constraints, ik_options, &free_dofs);
      ++r.steps;
      next = figure.clamp(ik.q);
      if (bound > 0.0 && site_step(next) > bound) {  // split below
        failed = "speed";
        return false;
      }
      return verify(q, next, failed);
    };
    // The pelvis: lowered by the dip over the ramp, then back up at dip_rate; a start outside the
    // posture's pelvis tolerance moves its held height into it meanwhile, at pelvis_rate.
    const int down = ramp;
    const int up = variant.dip > 0 ? int(std::ceil(variant.dip / variant.dip_rate - 1e-9)) : 0;
    const double moves = variant.low ? pelvis_low : pelvis_move;
    const int rise = moves != 0.0 ? int(std::ceil(std::abs(moves) / options.pelvis_rate - 1e-9)) : 0;
    // One appended frame (q, e, com, check set): its straightness counted; true if the goal is met.
    const auto append = [&](int iterations) {
      TrajectoryFrame f = last;
      f.t = last.t + double(run.added.size() + 1) * dt;
      f.q = q;
      f.motions = {"continue toward " + goal.name};
      f.com = com;
      f.balanced = true;
      f.clearance = en.clearance;
      f.potential = en.potential;
      f.iterations = iterations;
      f.escape.clear();
      f.closest_pair = en.closest_pair;
      run.added.push_back(std::move(f));
      if (check.angle_error < best && check.pelvis_error <= options.pelvis_tolerance) {
        best = check.angle_error;
        best_count = run.added.size();
        run.check = check;
      }
      return check.ok();
    };
    for (int k = 1; k <= max_frames && int(run.added.size()) < max_frames; ++k) {
      note_sites(q);
      const double s = std::min(1.0, double(k) / ramp);
      dipping = variant.dip > 0 && k <= down + up;
      moving = dipping || k <= rise;
      lowered = rise > 0 ? -moves * std::min(1.0, double(k) / rise) : 0.0;
      if (variant.dip > 0)
        lowered += k <= down ? variant.dip * k / down : std::max(0.0, variant.dip * (1.0 - double(k - down) / up));
      // The planes of what the frame before has near; a solve that closes another pair is solved
      // again with that pair's planes from where it hit too (up to `retries` times).
      ClearancePlanes planes(clearance);
      planes.update(e);
      std::string failed;
      bool ok = attempt(s, planes, failed);
      for (int retry = 0; !ok && failed != "speed" && retry < options.retries && !en.near.empty(); ++retry) {
        planes.update(en);
        ok = attempt(s, planes, failed);
      }
      bool met = false;
      if (!ok && failed == "speed") {
        // The answer moves a site farther than the bound: the step is split, the same answer
        // reached over n frames (n the fewest keeping every site within the bound). The frames
        // between are the joint motion's points toward it with the feet and balance (and the
        // planes) solved again, regularised toward each point; each is checked like a frame.
        const Eigen::VectorXd far = next;
        const int iterations = ik.iterations;
        const std::vector<IkConstraint> hold(constraints.begin(), constraints.begin() + std::ptrdiff_t(held_count));
        const int n = int(std::ceil(site_step(far) / (0.9 * bound)));
        ok = n <= options.max_splits;
        Eigen::VectorXd from = q;
        for (int j = 1; ok && j <= n && !met; ++j) {
          Eigen::VectorXd p = far;
          if (j < n) {
            const Eigen::VectorXd point = q + (double(j) / n) * (far - q);
            IkOptions hold_options = options.ik;
            hold_options.reference = point;
            p = figure.clamp(solve_ik(figure, data, point, hold, hold_options, &free_dofs).q);
            ++r.steps;
          }
          if (site_step(p) > bound || !verify(from, p, failed)) {
            if (site_step(p) > bound) failed = "speed";
            ok = false;
            break;
          }
          ++r.splits;
          from = p;
          note_sites(p);
          if (j == n) break;  // the answer itself: appended below
          const Eigen::VectorXd keep = q;
          q = p;
          e = en;
          met = append(0);
          q = keep;
          if (int(run.added.size()) >= max_frames) ok = false, failed = "time";
        }
        next = far;
        ik.iterations = iterations;
        if (!ok && from != q) {  // some of its frames appended: the continuation goes on from the last
          q = from;
          e = checker.evaluate(q);
          ++r.evaluations;
          continue;
        }
      }
      // Still failing: solved again within a trust region, halved each time (a shorter move stays
      // nearer where the planes were measured), with the planes of what the failed answer hit.
      for (int h = 1; !ok && !met && failed != "time" && h <= options.shrinks; ++h) {
        if (!en.near.empty()) planes.update(en);
        ok = attempt(s, planes, failed, (bound > 0.0 ? bound : kShrinkTravel) * std::pow(0.5, h));
        r.shrunk += ok;
      }
      if (met) {
        run.stop = "goal met";
        break;
      }
      if (!ok) {
        run.stop = failed;
        break;
      }
      q = next;
      e = en;
      if (append(ik.iterations)) {
        run.stop = "goal met";
        break;
      }
      if (s >= 1.0 && !moving) {
        if (++held >= options.patience) {
          if (!(window_start - best >= options.stationary)) {  // (no end yet in the window either)
            run.stop = "stationary";
            break;
          }
          window_start = best;
          held = 0;
        }
      } else {
        window_start = best;
      }
    }
    run.added.resize(best_count);
    return run;
  };
  // Each variant from the same start; the straightest end is kept (the first of equals).
  std::vector<TrajectoryFrame> added;
  PostureCheck best_check = r.before;
  r.stop = "time";
  const std::vector<ContinuationVariant> variants =
      options.variants.empty() ? std::vector<ContinuationVariant>{ContinuationVariant{}} : options.variants;
  // The groups after the plain ones: the rest pulls, the variants held low, the other dips;
  // whether each runs is decided at its first variant, from the ends before it.
  const auto group = [](const ContinuationVariant& c) { return c.low ? 2 : c.dip > 0 ? 3 : c.rest > 0 ? 1 : 0; };
  const double above[] = {0.0, options.rest_above, options.low_above, options.dip_above};
  std::optional<bool> runs_group[4];
  for (std::size_t v = 0; v < variants.size(); ++v) {
    // The dips only when no end before them is within dip_above of the posture (what a dip leaves
    // is a basin whose ends are far from it); then all of them. The rest pulls and the low ones likewise.
    if (const int g = group(variants[v]); v > 0 && g > 0) {
      std::optional<bool>& runs = runs_group[g];
      if (!runs) runs = (added.empty() && !start_ends) || best_check.angle_error > above[g];
      if (!*runs) {
        ++r.variants_skipped;
        continue;
      }
    }
    Run run = run_variant(variants[v]);
    ++r.variants_run;
    if (v == 0 || (!run.added.empty() && ((added.empty() && !start_ends) ||
                                          run.check.angle_error < best_check.angle_error - options.stationary))) {
      added = std::move(run.added);
      best_check = run.check;
      r.stop = run.stop;
      r.variant = int(v);
    }
    if (best_check.ok()) break;
  }
  r.frames_added = int(added.size());
  for (const TrajectoryFrame& f : added) r.min_clearance = std::min(r.min_clearance, f.clearance);
  traj.frames.insert(traj.frames.end(), added.begin(), added.end());
  r.after = best_check;
  if (report && r.frames_added > 0) {
    report->check = r.after;
    report->frames += r.frames_added;
    renote(traj, report->arc, r.after, goal.name);
  }
  return r;
}

}  // namespace posture
