#include "posture/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <sstream>
#include <stdexcept>

#include "posture/behaviour_state.hpp"
#include "posture/contact_layout.hpp"
#include "posture/site_travel.hpp"

namespace posture {

namespace {

void init_behaviours(const MotionLibrary& lib, const PostureGoal& from, const KinematicsData& data,
                     BehaviourState& state) {
  const BodyMap& body = lib.body();
  state.contacts.assign(body.contacts.size(), ContactState{});
  for (const GoalContact& c : from.contacts) {
    ContactState& s = state.contacts[c.group];
    s.phase = ContactState::Phase::Planted;
    s.surface = c.surface;
    s.surface_z = surface_height(c.surface, lib.seat());
    s.planted.clear();
    for (const BodyPoint& p : body.contacts[c.group].points) s.planted.push_back(world_point(data, p.segment, p.local));
  }
  state.pelvis = PelvisBehaviour{};
  state.torso = OrientationBehaviour{};
  state.head = OrientationBehaviour{};
  state.arms[0] = state.arms[1] = ArmBehaviour{};
  state.balance = from.balance;
  state.balance_margin = 0.01;
  state.landing.clear();
  state.heading = data.q.size() > 3 ? data.q[3] : 0.0;
}

// Over the last kSettle of an arc the target posture's own goals (pelvis height and orientation,
// torso) join in with a weight rising from 0 to kWeightGoal: the arc ends in its posture even when
// it started from a perturbed pose (the posture is a goal, not the end of an interpolation).
// With TimelineOptions::rest_pull, over the same interval the joints no behaviour decides are
// drawn toward the target posture's reference pose (a "natural pose" pull at the lowest priority,
// in the null space of every behaviour; its target moves from where settling began to the
// reference pose with the same easing): each arc then leaves fewer redundant joints (hip
// abduction, spine, pelvis roll, arms) wherever the solver put them.
constexpr double kSettle = 0.3;
constexpr int kPriorityRest = kPriorityGoals + 1;

double settle_share(double progress) {
  if (progress <= 1.0 - kSettle) return 0.0;
  const double u = std::min(1.0, (progress - (1.0 - kSettle)) / kSettle);
  return u * u * (3.0 - 2.0 * u);
}

void add_settling_goals(const Figure& figure, const BodyMap& body, const PostureGoal& goal, const Seat& seat,
                        double heading, double progress, std::vector<IkConstraint>& out) {
  if (progress <= 1.0 - kSettle) return;
  append_pose_goals(figure, body, goal, seat, heading, std::max(0.05, kWeightGoal * settle_share(progress)),
                    "settle: ", out);
}

// The per-frame IK's regulariser (IkOptions::regularization, e.g. TimelineOptions::regularized_ik;
// off in default_ik) pulls every joint toward the previous frame's pose: among the poses that
// meet the behaviours equally well, the solve takes the nearest one, so the joints no behaviour decides keep a
// unique, continuous answer instead of drifting wherever the iterations left them (a rounding
// change of the inputs then changes the motion by rounding-sized amounts). It resists fast
// motion a little (a goal lags by about regularization / (weight * sensitivity^2) of its
// per-frame travel), so over the settling interval it fades to kSettleRegularization of its
// value and the arc still ends in its posture.
constexpr double kSettleRegularization = 0.1;

// With the trust region on (TimelineOptions::max_site_speed): a frame the region decided
// (IkResult::bounded) stops the sequence's clock only when the figure really moves at the bound's
// speed, its answer carrying some site at least kHoldProgress of the travel from the frame's start.
// A bounded answer that moves less sits at a local minimum inside the region while the unbounded
// solve jumps elsewhere (another basin): holding the clock does not bring it nearer, and such waits
// never ended (session 15: arc f held 16 frames at 1.13 s of its data, each 40 iterations, its
// fingers 1-2 cm to and fro; h after d 60 frames without moving, 2 iterations each).
constexpr double kHoldProgress = 0.5;
// Settling after the data's end stops when a frame moves no site farther than this (m): the
// figure is at rest, and waiting longer would not bring it into its posture.
constexpr double kSettleStill = 1e-4;

struct RunningMotion {
  std::unique_ptr<Motion> motion;
  bool started = false, finished = false, pending_post = false;
  int behind = 0;  // frames its clock is behind the arc's: the sequence's pauses before it started, its own waits
};

}  // namespace

Trajectory run_arcs(const MotionLibrary& lib, const std::vector<std::size_t>& arcs, const Eigen::VectorXd& q_start,
                    const TimelineOptions& options, PoseFilter* filter, std::vector<ArcReport>* reports) {
  const Figure& figure = lib.figure();
  const BodyMap& body = lib.body();
  const PostureGraph& graph = lib.graph();
  if (q_start.size() != figure.dof_count()) throw std::invalid_argument("run_arcs: q_start has the wrong size");
  if (!(options.fps > 0)) throw std::invalid_argument("run_arcs: fps must be positive");
  if (!(options.max_site_speed >= 0) || !std::isfinite(options.max_site_speed))
    throw std::invalid_argument("run_arcs: max_site_speed must be a speed in m/s >= 0 (0 = off)");
  if (!(options.hold_wait >= 0) || !std::isfinite(options.hold_wait) || !(options.settle_wait >= 0) ||
      !std::isfinite(options.settle_wait))
    throw std::invalid_argument("run_arcs: hold_wait and settle_wait must be times in s >= 0");
  // The per-frame IK (with the trust region of max_site_speed, if on).
  IkOptions frame_ik = options.ik;
  if (options.max_site_speed > 0) {
    frame_ik.max_site_travel = options.max_site_speed / options.fps;
    frame_ik.trust_pursuit = true;  // the region's frames pursue the unbounded answer (ik.hpp)
  }
  const bool bounded = frame_ik.max_site_travel > 0;
  const int hold_cap = bounded ? static_cast<int>(std::lround(options.hold_wait * options.fps)) : 0;
  const int settle_cap = bounded ? static_cast<int>(std::lround(options.settle_wait * options.fps)) : 0;
  KinematicsData start_data(figure);           // a frame's start pose (bounded frames, settling frames)
  std::vector<Eigen::Vector3d> start_sites;    // its sites
  PassThroughFilter pass;
  PoseFilter& hook = filter ? *filter : pass;

  Trajectory traj;
  traj.figure = figure.source;
  traj.dof_names = figure.dof_names();
  traj.fps = options.fps;

  KinematicsData data(figure);
  Eigen::VectorXd q = figure.clamp(q_start);
  forward_kinematics(figure, data, q);
  hook.begin(figure, q);

  BehaviourState state;
  std::vector<IkConstraint> constraints;
  // The fingers (segments below the arms' hand segments) are not moved by any behaviour: keeping
  // them out of the IK halves its size for the shipped figure.
  std::vector<bool> still(figure.dof_count(), false);
  for (int s = 0; s < figure.segment_count(); ++s)
    for (const ArmBinding& arm : body.arms) {
      const int hand = figure.segment_index(arm.hand);
      if (hand >= 0 && s != hand && figure.is_ancestor(hand, s))
        for (int k = 0; k < figure.segments[s].dof_count(); ++k) still[figure.segments[s].first_dof + k] = true;
    }
  std::vector<bool> free_dofs(figure.dof_count(), true);
  // The rest-pose pull moves every joint but the root's position and heading.
  std::vector<std::string> rest_dofs;
  for (int d = 0; d < figure.dof_count(); ++d)
    if (d >= 6 || d == 4 || d == 5) rest_dofs.push_back(figure.dof_names()[static_cast<std::size_t>(d)]);
  IkConstraint rest = IkConstraint::toward_joints(Eigen::VectorXd(), JointSet::list(rest_dofs), kPriorityRest);
  rest.name = "settle: rest pose";
  double t0 = 0.0;
  std::ostringstream notes;
  Stepper stepper(figure, body, options.stepping);

  auto record = [&](double t, const std::string& arc, std::vector<std::string> motions, const FrameVerdict* v) {
    TrajectoryFrame f;
    f.t = t;
    f.q = q;
    f.arc = arc;
    f.motions = std::move(motions);
    f.contacts = support_names(body, state);
    f.com = data.com;
    f.balanced = !state.balance || balance_margin(figure, data, body, state) >= -1e-3;
    if (v) {
      f.clearance = v->clearance;
      f.potential = v->potential;
      f.iterations = v->iterations;
      f.escape = v->escape;
      f.closest_pair = v->closest_pair;
    }
    traj.frames.push_back(std::move(f));
  };

  for (std::size_t k = 0; k < arcs.size(); ++k) {
    const ArcInfo& arc = graph.arcs().at(arcs[k]);
    if (k > 0 && graph.arcs()[arcs[k - 1]].to != arc.from)
      throw std::invalid_argument("run_arcs: arcs are not consecutive");
    const MotionSequence& seq = lib.sequence(arcs[k]);
    init_behaviours(lib, lib.goal(arc.from), data, state);
    state.landing_model = options.landing;
    // How the arc's contacts are turned at its start relative to its initial posture's reference
    // pose: landing layouts with a single anchor group keep it (contact_layout.hpp).
    const std::optional<double> start_turn =
        layout_turn(figure, body, lib.goal(arc.from), lib.reference_pose(arc.from), state);
    if (k == 0) record(0.0, arc.letter, {}, nullptr);

    std::vector<RunningMotion> running;
    struct GoalRange {
      const Motion* motion;
      std::size_t first, count;  // the motion's goals in BehaviourState::goals this frame
    };
    std::vector<GoalRange> goal_ranges;
    std::vector<IkConstraint> final_constraints;  // constraints with the goals' targets at their motions' ends
    for (const MotionSpec& spec : seq.motions) running.push_back({make_motion(spec), false, false, false, 0});
    const int steps = std::max(1, static_cast<int>(std::lround(seq.duration * options.fps)));
    const double dt = seq.duration / steps;
    ArcReport report;
    report.arc = arc.letter;
    const Eigen::VectorXd* rest_pose = options.rest_pull ? &lib.reference_pose(arc.to) : nullptr;
    Eigen::VectorXd settle_from;  // the pose where settling began
    // While a motion waits (Motion::waiting: a measured release whose COM has not followed yet),
    // the sequence's clock stands still: the motions that have not started and the settling wait
    // with it; the motions in progress go on. `paused` frames so far; the arc runs steps + paused.
    int paused = 0;
    int late_frames = 0;  // settling frames after the data's end (at most settle_cap)
    bool at_rest = false;  // the last settling frame moved no site farther than kSettleStill
    for (int step = 1;; ++step) {
      // After the data's end, with the trust region on: settling frames while the posture is not
      // met (the sequence's clock stands at its end, as in a pause).
      const bool late = step - paused > steps;
      if (late) {
        if (late_frames >= settle_cap || at_rest ||
            check_posture(figure, data, body, lib.goal(arc.to), lib.seat(), q[3]).ok())
          break;
        forward_kinematics(figure, start_data, q);
        site_positions(figure, start_data, start_sites);
        ++paused;
        ++late_frames;
        ++report.settle_frames;
      }
      const double t = (step - paused) * dt;  // the sequence's time
      state.reset_frame(figure.dof_count());
      Eigen::VectorXd q_frame = q;
      MotionContext ctx{figure, body, lib.seat(), data, state, q_frame, dt};
      std::vector<std::string> active;
      goal_ranges.clear();
      bool waits = false;
      for (RunningMotion& r : running) {
        const MotionSpec& spec = r.motion->spec();
        if (r.finished || t + 1e-9 < spec.start) continue;
        if (!r.started) {
          if (waits) continue;  // a motion due now waits for the one that waits (it may need its part)
          r.behind = paused;
          if (options.contact_layout && spec.kind == MotionSpec::Kind::Contact)
            state.landing = landing_layout(figure, body, lib.goal(arc.to), lib.reference_pose(arc.to), seq, state,
                                           spec.start, start_turn);
          r.motion->preaction(ctx);
          r.started = true;
        }
        const double t_motion = (step - r.behind) * dt;  // its own clock
        const double u = spec.duration > 0 ? std::min(1.0, (t_motion - spec.start) / spec.duration) : 1.0;
        const std::size_t first_goal = state.goals.size();
        r.motion->apply(ctx, u);
        goal_ranges.push_back({r.motion.get(), first_goal, state.goals.size() - first_goal});
        active.push_back(spec.name);
        if (r.motion->waiting()) {
          ++r.behind;
          waits = true;
        } else if (u >= 1.0 - 1e-9) {
          r.finished = true;
          r.pending_post = true;
        }
      }
      for (std::size_t i = 0; i < free_dofs.size(); ++i) free_dofs[i] = !state.locked[i] && !still[i];
      build_constraints(figure, data, body, state, constraints);
      const std::size_t goals_at = constraints.size() - state.goals.size();  // state.goals come last
      add_settling_goals(figure, body, lib.goal(arc.to), lib.seat(), state.heading, t / seq.duration, constraints);
      // The rest pull (not shown to the filter: it is not a behaviour the filter must keep).
      const double share = settle_share(t / seq.duration);
      const bool settling = options.rest_pull && share > 0.0;
      if (settling) {
        if (settle_from.size() == 0) settle_from = q;
        rest.joint_target = settle_from + share * (*rest_pose - settle_from);
        constraints.push_back(rest);
      }
      IkOptions ik_options = frame_ik;
      ik_options.regularization *= 1.0 - (1.0 - kSettleRegularization) * share;
      IkResult ik = solve_ik(figure, data, q_frame, constraints, ik_options, &free_dofs);
      // The trust region held the figure back: the sequence's clock stands still for a frame (all
      // its motions with it) so that the figure catches up with its goals at the bound's speed
      // (if it moves at that speed: kHoldProgress; data holds the forward kinematics of ik.q).
      bool hold = ik.bounded && !late && report.hold_frames < hold_cap;
      if (hold) {
        forward_kinematics(figure, start_data, q_frame);
        site_positions(figure, start_data, start_sites);
        hold = largest_site_move(figure, data, start_sites) >= kHoldProgress * frame_ik.max_site_travel;
      }
      if (settling) constraints.pop_back();
      Eigen::VectorXd proposed = ik.q;
      // What the filter may aim at beyond this frame: the goals where their motions end.
      bool copied = false, ends_differ = false;
      for (const GoalRange& g : goal_ranges) {
        if (g.count == 0) continue;
        if (!copied) final_constraints = constraints;
        copied = true;
        ends_differ = g.motion->end_goals(std::span(final_constraints).subspan(goals_at + g.first, g.count)) ||
                      ends_differ;
      }
      FrameVerdict verdict;
      for (int round = 0; round < std::max(1, options.filter_rounds); ++round) {
        ProposedFrame pf;
        pf.frame = static_cast<int>(traj.frames.size());
        pf.t = t0 + step * dt;
        pf.round = round;
        pf.figure = &figure;
        pf.proposed = &proposed;
        pf.previous = &q;
        pf.constraints = &constraints;
        pf.final_constraints = ends_differ ? &final_constraints : &constraints;
        pf.free_dofs = &free_dofs;
        verdict = hook.accept(pf);
        if (!verdict.changed || round + 1 == options.filter_rounds) break;
        if (settling) constraints.push_back(rest);
        proposed = solve_ik(figure, data, verdict.q, constraints, ik_options, &free_dofs).q;  // behaviours again
        if (settling) constraints.pop_back();
      }
      q = figure.clamp(verdict.q);
      forward_kinematics(figure, data, q);
      if (late) at_rest = largest_site_move(figure, data, start_sites) <= kSettleStill;
      // Postactions see the accepted pose (a landed contact is planted where it really is).
      for (RunningMotion& r : running)
        if (r.pending_post) {
          r.motion->postaction(ctx);
          r.pending_post = false;
        }
      if (options.stepping.enabled) {
        // Automatic stepping: a step starts at this frame's time and runs like the arc's motions.
        const std::vector<bool> reserved = reserved_contacts(body, seq, t, t + options.stepping.duration);
        if (t + options.stepping.duration <= seq.duration + 1e-9)
          if (auto planned = stepper.check(t0 + step * dt, data, state, constraints, q_frame, options.ik, &free_dofs,
                                           reserved)) {
            running.push_back({make_motion(stepper.motion(*planned, t)), false, false, false, 0});
            ++report.steps;
          }
      }
      record(t0 + step * dt, arc.letter, std::move(active), &verdict);
      ++report.frames;
      if (!traj.frames.back().balanced) ++report.unbalanced_frames;
      if (hold) {
        for (RunningMotion& r : running)
          if (r.started && !r.finished && !r.motion->waiting()) ++r.behind;
        ++report.hold_frames;
        ++report.settle_frames;
      }
      if ((waits || hold) && !late) ++paused;
    }
    t0 += seq.duration + paused * dt;
    // The posture's pelvis and torso tilt are checked relative to the heading the arc ends with
    // (which way a figure faces is not part of a posture).
    report.check = check_posture(figure, data, body, lib.goal(arc.to), lib.seat(), q[3]);
    if (!report.check.ok()) {
      traj.goal_reached = false;
      notes << "arc " << arc.letter << " ends " << report.check.contact_error << " m (contacts, " << report.check.worst
            << "), " << report.check.pelvis_error << " m (pelvis), " << report.check.angle_error
            << " rad from posture '" << lib.goal(arc.to).name << "'; ";
    }
    if (reports) reports->push_back(report);
  }
  traj.note = notes.str();
  return traj;
}

}  // namespace posture
