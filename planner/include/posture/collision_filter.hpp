#pragma once
// The collision-avoidance PoseFilter (paper Fig. 5). Each proposed pose is checked against the
// figure itself and the scene; a free pose is accepted unchanged. A colliding one is replaced by
// a pose of minimal potential close to it (descent.hpp, over the DOFs the active motions move),
// which is handed back through the behaviour constraints (solve_ik) and checked again; the two
// alternate until the pose is free and the constraints hold, or `rounds` runs out.
//
// The re-solve keeps what the avoidance moved apart apart: every pair the free pose (and the
// last accepted pose) measured closer than clearance.activation becomes one-sided plane
// constraints (clearance_constraints.hpp; one set per body pair, the newest measurement's), in
// a priority level below the supports and above the motion's goals (rank_supports), so balance
// and planted contacts are kept exactly, then clearance, and only the goals give way: a goal
// that cannot be met without collision is met as nearly as collision allows. A corrected answer
// cut back to where its motion first hits gets its feet re-planted there (supports and
// clearance re-solved without the goals).
//
// The answer, in order: a free pose that keeps the planted contacts and balance (within
// support_tolerance); else the last accepted pose, if it was free (the figure waits a frame
// rather than let go of a contact or its balance); else a free pose; else the least
// penetrating one. FrameVerdict::changed is false when the answer already went through the
// behaviours (the timeline need not re-solve them).
//
// Modes: off (accept everything), reactive (descent only), full (descent, then on a local
// minimum a seeded random walk, then a lazy grid search over the <= search_dofs DOFs with the
// largest potential gradient, for a cell no deeper in collision than now, until a free one).
//
// A local minimum of a motion's goal (local_minimum.hpp, GoalHold): a limb goal (a reach, a
// contact travelling) that the accepted pose misses by more than goal_hold beyond what the
// behaviours' own proposal misses, and that has not been approached for goal_patience frames.
// In mode full the filter then runs escape_goal (goal_escape.hpp: seeded random walk, then lazy
// grid search over the <= 5 DOFs of that motion that move its effector most) and plays the
// collision-free path it returns over the following frames, at most escape_speed rad/s in any DOF
// (those frames record the escape's name too): those DOFs follow the path while the
// rest of the body keeps its behaviours and its clearance. A failed escape is retried for the
// same goal after goal_retry frames at the earliest.
#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/clearance_constraints.hpp"
#include "posture/descent.hpp"
#include "posture/goal_escape.hpp"
#include "posture/grid_search.hpp"
#include "posture/ik.hpp"
#include "posture/local_minimum.hpp"
#include "posture/pose_filter.hpp"
#include "posture/random_walk.hpp"
#include "posture/scene.hpp"

namespace posture {

enum class AvoidMode { Off, Reactive, Full };
/// "off", "reactive" or "full"; throws std::invalid_argument otherwise.
AvoidMode parse_avoid_mode(const std::string& s);
std::string to_string(AvoidMode m);

struct AvoidanceOptions {
  AvoidMode mode = AvoidMode::Full;
  BodyProximityOptions body;        // distance method ("analytic"/"sensor"), tolerances, ignored obstacles
  DescentOptions descent;
  RandomWalkOptions walk;           // seed: same seed, same result
  int rounds = 3;                   // descent <-> behaviours alternations per frame
  ClearanceConstraintOptions clearance;  // what the behaviour re-solve keeps apart
  /// The re-solve ranks the supports (planted contacts, balance) in a priority level above the
  /// clearance planes, and those above the motion's goals (solve_ik's strict levels, not weights):
  /// however many planes hold the body apart, they cannot make a planted foot slide.
  bool rank_supports = true;
  /// Within the goals, the position goals (pelvis height, reaches, moving contacts) rank above the
  /// orientation goals (torso, head): a figure the clearance keeps from standing upright raises its
  /// pelvis as far as bending allows instead of staying low and upright.
  bool rank_positions = true;
  /// rad (m for the root): the motion between frames is checked at this resolution (samples a
  /// conservative bound proves passable are skipped, so free space costs few of them).
  double motion_step = 0.01;
  int motion_bisections = 4;        // a motion that hits is bisected this often to find its last free pose
  /// A corrected answer whose motion from the last accepted pose hits something is corrected again
  /// from that motion's last free pose this many times; then that pose itself is taken (if it
  /// keeps the supports; else the figure waits on the last accepted pose). Negative: the answer's
  /// motion is not checked (only the proposal's).
  int sweep_retries = 2;
  /// m/s: no body site (figure.sites: head, hands, fingers, feet, ...) of an accepted pose moves
  /// faster than this from the pose accepted before (2 m/s: 6.7 cm a frame at 30 fps, as fast as a
  /// person moves in these motions; test_motion_smoothness.cpp). An answer that would is taken
  /// only as far as the limit allows: each DOF part of its way, the ones that alone would move a
  /// site farther (an arm's swing) less than the ones moving every site a little (the pelvis
  /// rising), the pose between re-solved for the supports and the clearance when it lost them,
  /// free, its motion from the pose before checked; the rest on the following frames ("held
  /// back", FrameVerdict::held_back). Not when the pose before does not
  /// keep this frame's supports (no pose between would: a contact planted anew, balance over a new
  /// support): the motion's own step is then accepted (AvoidanceStats::frames_limit_yielded).
  /// 0 or less: no limit, the default for now: on (2.0) the trap's runs keep every site within it
  /// and still end as before, but Figs. 9-11 lag behind their motion (arc b ends 0.32-0.54 rad
  /// from upright instead of 0.12-0.15) and the end stage then leaves 0.15 / 0.36 rad (analytic /
  /// sensor; its test's limit 0.14; docs/avoidance.md, session 13).
  double max_site_speed = 0.0;
  int hold_back_tries = 6;          // poses between tried (each nearer the last accepted pose) before waiting there
  double support_tolerance = 5e-3;  // m: planted contacts count as kept within this of where they are planted
  /// A planted contact rests on every obstacle whose surface is within support_gap of where it is
  /// planted; the segment carrying it and that segment's children may sink into that obstacle by
  /// up to support_depth (AllowedTouch). Measured 2026-12-13: seated on data/meshes/chair.obj the
  /// thigh capsules reach 1.6 cm below the seat top at its front edge (the pelvis sits on it, the
  /// thighs slope down over the edge), so 2.5 cm: sitting fits with margin, and it is well under
  /// a limb's radius (4–7 cm); a deeper support, or any other part in the chair, is corrected.
  double support_gap = 0.02;
  double support_depth = 0.025;
  /// A released support stays an allowed touch this long (s) after its contact lets go: the thighs
  /// leave the seat's front edge ~0.2 s after the buttocks contact stops carrying weight, and
  /// without it the avoidance shoves the rising body sideways off the seat (feet drift 5 cm).
  double support_release = 0.5;
  IkOptions ik = default_ik();      // for re-solving the behaviour constraints
  static IkOptions default_ik() {
    IkOptions o;
    o.max_iterations = 100;
    o.tolerance = 2e-4;
    // A re-solve whose goals the clearance forbids never converges: it stops when stationary
    // (no DOF moved more than this in an accepted step) instead of running all 100 iterations.
    o.step_tolerance = 1e-5;
    return o;
  }
  // Local minima of motion goals (mode full escapes them; reactive only counts them).
  double goal_hold = 0.02;          // m: accepted misses the goal by this much more than the proposal
  int goal_patience = 3;            // frames held without approaching (by 2 mm) before escaping
  int goal_retry = 10;              // frames before a failed escape is retried for the same goal
  int goal_max_dofs = 12;           // goals moving more DOFs (whole-body goals) are not escaped
  double escape_speed = 3.0;        // rad/s: fastest joint speed when following an escape path
  /// A goal escape aims at the goal where its motion ends (ProposedFrame::final_constraints), not
  /// at the frame's interpolated target; off (or no final goal given): at the frame's target.
  bool escape_to_final_goal = true;
  /// Sensor mode: a pose is free only if every obstacle reading is at least its sensors' gap
  /// (sensor_margin.hpp) less the penetration tolerance, so its exact clearance against a flat
  /// obstacle is at least -penetration_tolerance (BodyProximityOptions::obstacle_margins).
  bool sensor_gap_margins = true;
  GoalEscapeOptions goal_escape;    // its walk seed is derived from walk.seed
  int search_dofs = 5;              // at most this many DOFs in the escape search
  int search_cells = 7;             // cells per DOF
  double search_span = 0.5;         // rad either side of the stuck pose
  /// The escape search of a stuck descent: the check and expansion budgets decide, so a run
  /// depends on its seed and inputs only (the wall-clock limit is a guard against a hang, never
  /// reached by a search within its check budget).
  Termination search_budget = escape_budget();
  static Termination escape_budget() {
    Termination t;
    t.max_checks = 2000;
    t.max_expansions = 2000;
    t.max_seconds = 20.0;  // a guard only, as goal_escape's
    return t;
  }
};

/// Where the filter's time went over a run (s, steady clock; measured, never asserted). The
/// parts do not overlap: a correction's random walk is in `walks`, not in `descent`.
struct AvoidanceTimes {
  double checks = 0;        // measuring proposals, the last accepted pose and the start pose
  double motion_checks = 0; // the motion from the last accepted pose to a free proposal
  double descent = 0;       // the descents of the correction rounds
  double resolve = 0;       // the behaviour re-solves of the correction rounds and their checks
  double walks = 0;         // random walks of stuck descents
  double searches = 0;      // grid searches of stuck descents
  double sweeps = 0;        // the motion checks of corrected answers (before a re-correction or cut-back)
  double cut_backs = 0;     // re-planting a cut-back answer (its re-solve and motion check)
  double goal_escapes = 0;  // escapes of held motion goals (walk and search)
  double following = 0;     // re-solving the rest of the body while following an escape path
  double held_back = 0;     // finding the pose between of an answer the speed limit holds back
  double total() const {
    return checks + motion_checks + descent + resolve + walks + searches + sweeps + cut_backs + goal_escapes +
           following + held_back;
  }
};

/// One goal escape of a run (AvoidanceStats::goal_escape_log).
struct GoalEscapeRecord {
  int frame = 0;                    // ProposedFrame::frame it ran on
  std::string goal;                 // the held constraint's name
  bool final_target = false;        // aimed at the goal where its motion ends (else the frame's target)
  bool success = false;             // reached (its path then followed)
  std::string which;                // "random_walk" or "search"
  long checks = 0, search_checks = 0, cells_checked = 0;  // GoalEscapeResult's counts
  long goal_configuration_checks = 0;
  bool goal_configuration = false;  // a free goal state was found for the aimed target
  std::size_t path_poses = 0;       // poses of the returned path
  double start_error = 0, goal_error = 0;  // m: effector to the aimed target at the stuck pose / path end
  double seconds = 0;               // steady clock, measured, never asserted
};

/// Totals over a run (since begin()).
struct AvoidanceStats {
  int frames = 0;
  int frames_corrected = 0;
  int frames_colliding = 0;         // frames whose accepted pose still penetrates
  double min_clearance = std::numeric_limits<double>::infinity();
  std::string min_clearance_pair;   // "segment|obstacle-or-segment" of min_clearance
  int random_walks = 0;             // escape runs
  int searches = 0;
  long cells_searched = 0;          // cells checked by all searches
  int goal_escapes = 0;             // escapes of a held motion goal run (each a walk, maybe a search)
  int goal_escapes_succeeded = 0;   // of those, reaching the goal (their path then followed)
  int frames_goal_held = 0;         // frames where collision held a motion goal back (> goal_hold)
  int frames_following = 0;         // frames that followed an escape path
  int answers_swept = 0;            // corrected answers whose own motion hit something (corrected again)
  int answers_cut_back = 0;         // of those, answers cut back to that motion's last free pose
  int frames_repeated = 0;          // frames whose inputs repeated the frame before's: its answer, nothing measured
  int frames_held_back = 0;         // frames whose answer the speed limit held back (max_site_speed)
  int frames_held_waiting = 0;      // of those, frames that found no pose between and kept the last accepted pose
  double largest_step_wanted = 0;   // m: the largest site step an answer held back would have made
  /// Frames whose answer moved a site faster than the limit but whose supports the pose before did
  /// not keep (a contact planted anew, balance over a new support): the limit yields to them.
  int frames_limit_yielded = 0;
  std::vector<GoalEscapeRecord> goal_escape_log;  // every goal escape, in order
  long iterations = 0;
  long evaluations = 0;             // collision checks
  int resolves = 0;                 // behaviour re-solves of the correction rounds (solve_ik)
  long resolve_iterations = 0;      // their IK iterations
  long motion_evaluations = 0;      // of those, samples of motion checks between frames (free proposals)
  long sweep_evaluations = 0;       // of those, samples of corrected answers' motion checks
  AvoidanceTimes times;
};

class CollisionFilter final : public PoseFilter {
 public:
  /// `scene` may be null; it and `figure` must outlive the filter.
  CollisionFilter(const Figure& figure, const Scene* scene, AvoidanceOptions options);
  void begin(const Figure& figure, const Eigen::VectorXd& q_start) override;
  FrameVerdict accept(const ProposedFrame& frame) override;
  const AvoidanceStats& stats() const { return stats_; }
  const AvoidanceOptions& options() const { return options_; }
  BodyProximity& body() { return body_; }
  /// The run's start pose (the first frame's `previous`, never proposed itself) as measured on the
  /// first frame, with that frame's allowed touches; null before the first frame of a run.
  const BodyEvaluation* start_evaluation() const { return start_ ? &*start_ : nullptr; }

 private:
  /// The avoidance of one proposal over `mask` (the part of accept() after the escape bookkeeping).
  FrameVerdict avoid(const ProposedFrame& frame, const Eigen::VectorXd& proposed, const std::vector<bool>& mask);
  /// Watches the frame's motion goals; in mode full escapes a held one (may set plan_).
  void watch_goals(const ProposedFrame& frame, const std::vector<bool>& mask, FrameVerdict& v);
  /// The last free pose of the straight joint motion from -> to, if that motion collides
  /// (checked every motion_step, then bisected motion_bisections times; `from` and `to` are not checked).
  /// `to_clearance`: the clearance of `to` measured on this frame, if known (it bounds the samples near `to`).
  std::optional<Eigen::VectorXd> blocked_motion(const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                                                double to_clearance = -std::numeric_limits<double>::infinity());
  /// How far (m) any body point can move per unit of a joint motion's parameter, per DOF: the
  /// farthest shape point of the segments it turns from its axis (pose-independent), 1 for a
  /// translation. Bounds the motion in blocked_motion (conservative advancement).
  std::vector<double> dof_reach_;
  /// Per segment, the DOFs that move it (root first) with how far (m per unit) they can move its
  /// shapes' points: the farthest such point from the DOF's axis, 1 for a translation. A DOF
  /// moving both parts of a part–part pair moves them rigidly together and cannot close it, so a
  /// pair's closing speed counts only the DOFs of one part's chain (blocked_motion's per-pair bound).
  std::vector<std::vector<std::pair<int, double>>> segment_dofs_;
  /// Samples of the motion from -> to (`steps` of them) the pairs measured by the last evaluation
  /// prove passable beyond it: each measured pair closes at most at its own speed, every other
  /// pair is at least the horizon apart and closes at most at the fastest any pair can.
  /// Per segment, how fast its points can move per unit of the motion from -> to's parameter,
  /// the fastest of those, and the fastest without the root's DOFs: fixed for a motion, so
  /// computed once.
  struct SegmentSpeeds {
    std::vector<double> all;
    double fastest_obstacle = 0.0, fastest_relative = 0.0;
  };
  SegmentSpeeds segment_speeds(const Eigen::VectorXd& from, const Eigen::VectorXd& to) const;
  int passable_samples(const Eigen::VectorXd& from, const Eigen::VectorXd& to, int steps, const SegmentSpeeds& speeds);
  /// Whether q keeps the support constraints (IkConstraint::is_support) of `constraints` (planted contacts
  /// within support_tolerance, the COM inside the support).
  bool supports_hold(const Eigen::VectorXd& q, const std::vector<IkConstraint>& constraints);
  /// The behaviour constraints as the re-solve ranks them (rank_supports, rank_positions).
  std::vector<IkConstraint> ranked_for_resolve(const std::vector<IkConstraint>& behaviours) const;
  /// The clearance-plane options, at the level ranked_for_resolve leaves for them.
  ClearanceConstraintOptions clearance_options() const;
  /// The speed limit (max_site_speed): if `answer` moves some site more than the limit allows from
  /// the frame's previous pose, the pose it is taken to instead (with its evaluation), else none.
  struct Held {
    Eigen::VectorXd q;
    BodyEvaluation e;
  };
  std::optional<Held> held_back(const ProposedFrame& frame, const std::vector<bool>& mask, const Eigen::VectorXd& answer);
  /// The largest distance any site of the figure moves from step_from_ (the sites of the pose before) to q.
  double site_step(const Eigen::VectorXd& q);
  std::vector<Eigen::Vector3d> step_from_;
  int held_frame_ = -1;             // the last frame counted in frames_held_back
  int waiting_frame_ = -1;          // the last frame counted in frames_held_waiting
  int yielded_frame_ = -1;          // the last frame counted in frames_limit_yielded
  /// Whether q is free: the last answer's flag if q is that answer (the usual previous frame), else measured.
  bool was_free(const Eigen::VectorXd& q);
  struct Answer {
    Eigen::VectorXd q;
    bool free = false;
  };
  Answer last_answer_;              // the filter's last answer and whether it was free
  DescentResult escape(const Eigen::VectorXd& stuck, const Eigen::VectorXd& proposed, const std::vector<bool>& mask,
                       std::string& which, int& iterations);
  const Figure* figure_;
  AvoidanceOptions options_;
  BodyProximity body_;
  AvoidanceStats stats_;
  KinematicsData ik_data_;
  std::uint64_t walk_counter_ = 0;
  struct Plan {                     // an escape path being followed
    std::vector<int> dofs;
    std::vector<Eigen::VectorXd> poses;  // one per frame; poses[0] is where the escape started
    std::size_t next = 0;           // the pose of the current frame
    std::string which;
    int misses = 0;                 // frames the path could not be followed
  };
  Plan plan_;
  /// The last round-0 frame avoided outside an escape path, with its answer. A frame whose inputs
  /// are all the same (the proposal, the previous pose, the constraints, the DOFs moved, the
  /// allowed touches) gets the same answer without measuring anything again: a figure that
  /// collision holds back proposes the same pose frame after frame (the trap's reactive run: 173
  /// of 241 frames). Not when an escape ran for it (each escape is seeded anew).
  struct Repeat {
    bool set = false;
    Eigen::VectorXd proposed, previous;
    std::vector<IkConstraint> constraints;
    std::vector<bool> mask;
    std::vector<AllowedTouch> touches;
    FrameVerdict verdict;
    bool free = false;
    // What the frame added to the per-frame counts (frames_corrected, frames_colliding,
    // answers_swept, answers_cut_back, frames_held_back, frames_held_waiting, frames_limit_yielded),
    // added again for each repeat.
    std::array<int, 7> counted{};
  };
  Repeat repeat_;
  /// The repeated frame's answer, if `frame` repeats repeat_ (and counts it as avoid() would).
  std::optional<FrameVerdict> repeated(const ProposedFrame& frame, const std::vector<bool>& mask);
  std::map<std::string, GoalHold> holds_;  // by goal constraint name
  std::map<std::string, int> retry_at_;    // first frame a failed goal escape may be retried
  double last_t_ = 0.0;
  double frame_dt_ = 1.0 / 30.0;   // s between the last two frames
  struct Released {
    AllowedTouch touch;
    double until = 0.0;             // s: allowed until then
  };
  std::vector<Released> touches_;   // support touches of the last frame, with their expiry
  std::optional<BodyEvaluation> start_;  // the run's start pose, measured on its first frame
  /// This frame's touches: its supports', and released ones within support_release.
  std::vector<AllowedTouch> frame_touches(const ProposedFrame& frame);
  static AvoidanceOptions with_near_pairs(AvoidanceOptions o);
  /// Sets the sensors' gaps as obstacle margins (sensor mode with sensor_gap_margins, none given).
  static AvoidanceOptions with_sensor_margins(const Figure& figure, AvoidanceOptions o);
  /// The allowed touches of the frame's planted contacts (support constraints) on the scene.
  std::vector<AllowedTouch> support_touches(const ProposedFrame& frame) const;
};

/// Factory for the CLI: mode off gives a PassThroughFilter.
std::unique_ptr<PoseFilter> make_avoidance_filter(const Figure& figure, const Scene* scene, AvoidanceOptions options);

}  // namespace posture
