#pragma once
// Continuing toward a posture goal that collision keeps the last arc from meeting (paper Figs.
// 9-11: "a goal that cannot be met without collision is met as nearly as possible": told to
// stand under a low beam, the figure stands as straight as it can without touching the beam).
//
// The per-frame avoidance ends an arc wherever its alternation of descent and re-solve settled:
// a local minimum of the filter, not a defined optimum. This end stage continues the motion from
// the trajectory's last frame along a one-parameter family of goals s in [0, 1]: the posture's
// own orientation goals (pelvis and torso, append_pose_goals) with their targets turned from
// where the last frame has them (s = 0: the last frame meets them) to the posture's (s = 1), at
// most `step` rad per frame, then held at the posture's for further frames while the figure
// still straightens. Each frame is one solve of the family at the next s, started from the
// frame before and regularised toward it (a continuation: the answer moves continuously with s,
// no fresh solve jumps to another branch), with, in strict priority levels:
//   0. the supports: the goal's contacts held where the last frame has them, balance over them;
//   1. clearance: one-sided planes for every pair the frame before measured within
//      clearance.activation (clearance_constraints.hpp, the collision filter's planes);
//   2. the position goals: the pelvis kept at the last frame's height (a last frame outside the
//      posture's pelvis tolerance: moved into it at pelvis_rate, and only frames within it are ends);
//   3. the orientation goals at s, pelvis and torso weighed the same (the posture check takes the
//      larger of their angles); what gives way when the clearance forbids the target.
// The planes' margin is lowered once for the stage, if need be, until the last frame meets them
// all, and their IK tolerance is 1e-5 m (see plane_tolerance).
// Every frame goes through the checker the filter used (same model, same tolerance): its pose
// must be free, the move from the frame before is checked every `motion_step` rad, the planted
// contacts stay within support_tolerance, the COM inside the support. A frame that hits a pair
// the planes did not hold is solved again with that pair's planes too (`retries`). The stage
// stops at the first frame still failing a check (that frame is dropped), when the posture's
// check passes, when the orientation error stops decreasing, or after max_seconds of motion. The
// frames up to the straightest one are appended, so the trajectory ends straighter than the last
// arc left it, or nothing is appended.
//
// One continuation ends where its IK becomes stationary, mostly against joint limits, and which
// stationary point depends on the start (session 11: from one arc end 0.11 rad, from another
// 0.33 with the head tilted back to its limit under the beam). So several continuations of the
// family are run from the same last frame (`variants`: the plain one, and dips: the held pelvis
// height lowered a few cm over the ramp and raised back, the head brought forward meanwhile), each
// with every check above, and the straightest end among them is the stage's answer. The dips run
// only when the plain ones end farther than dip_above from the posture (the basin they leave).
//
// Session 15: a frame still failing after its retries is solved again within a trust region
// (`shrinks`) instead of ending its continuation there, and when the plain continuations end
// farther than rest_above, continuations that also bring the arms down toward the figure's
// standing pose (`rest`) run: arc b's corrections can leave an arm raised beside the beam (the
// shoulder abducted to 2 rad), which holds the torso bent wherever the arc happened to stop.
//
// Session 16: when those end farther than low_above, continuations held at the bottom of the
// posture's pelvis band (`low`) run, plain and with dips that bow the head far forward (0.9-1.2
// rad): from arc-b ends with the trunk leaning forward and the head upright or tilted back under
// the beam, the straight stand is the one with the head bowed out past the beam's edge, the pelvis
// as low as the posture allows, the COM at the front of the feet.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/body_map.hpp"
#include "posture/clearance_constraints.hpp"
#include "posture/ik.hpp"
#include "posture/posture_goal.hpp"
#include "posture/seat.hpp"
#include "posture/timeline.hpp"
#include "posture/trajectory.hpp"

namespace posture {

/// One continuation of the family (see above), tried from the same start as the others.
struct ContinuationVariant {
  double step = 0.0;  // rad per frame the orientation targets turn (0: GoalContinuationOptions::step)
  /// m: a dip: the held pelvis height goes this far down over the ramp and back up at dip_rate m
  /// per frame, to leave a basin the held height keeps the figure in (measured: the head tilted
  /// back against its limit under the beam, which it cannot bring forward without first rising
  /// into the beam). Frames further down than the posture's pelvis tolerance are not ends. 0: none.
  double dip = 0.0;
  double dip_rate = 0.005;
  /// With a dip: a head goal, the head's frame turned (with the ramp's s) toward this pitch
  /// forward of the heading (rad), chin toward the chest, at `head_priority` (3: with the
  /// orientations) while the dip lasts. Unset: none.
  std::optional<double> head_pitch;
  int head_priority = 3;
  double head_weight = 1.0;
  /// A pull of the arms (clavicles to wrists) toward the figure's standing pose (figure.neutral(),
  /// the arms hanging), its target turned with the ramp's s from where the last frame has them,
  /// at rest_priority (4: below the orientations, in what they leave free) with this weight. 0: none.
  double rest = 0.0;
  int rest_priority = 4;
  /// The held pelvis height taken to the bottom of the posture's band (pelvis_tolerance -
  /// pelvis_margin below the posture's height) at pelvis_rate from the first frame, wherever in the
  /// band the start has it (with the ramp and any dip: a dip comes back up to there): under a low
  /// ceiling the lowest stand the posture allows leaves the head the most room (session 16).
  bool low = false;
  static ContinuationVariant resting(double weight) {
    ContinuationVariant v;
    v.rest = weight;
    return v;
  }
  static ContinuationVariant dipping(double dip, double head_pitch) {
    ContinuationVariant v;
    v.dip = dip;
    v.head_pitch = head_pitch;
    return v;
  }
  /// Held at the bottom of the band (`low`), with a dip of `dip` m and the head bowed to
  /// `head_pitch` while it lasts when dip > 0.
  static ContinuationVariant held_low(double dip = 0.0, double head_pitch = 0.0) {
    ContinuationVariant v = dip > 0 ? dipping(dip, head_pitch) : ContinuationVariant{};
    v.low = true;
    return v;
  }
};

struct GoalContinuationOptions {
  double step = 0.02;               // rad: how far the orientation targets turn per frame
  double max_seconds = 2.0;         // s: at most this much motion is appended (frames at the trajectory's fps)
  /// rad: the stage ends once the orientation error has improved by less than this over
  /// `patience` frames at s = 1.
  double stationary = 1e-3;
  int patience = 5;
  double motion_step = 0.01;        // rad: the move between frames is checked at this resolution
  /// m/s: no site of the figure (figure.sites) moves farther than max_site_speed / fps between
  /// frames (a person moves no body point faster than about 2 m/s). A frame whose answer would is
  /// split, not limited: the same answer is reached over n frames, the fewest keeping every site
  /// within 90% of the bound, the frames between being the joint motion's points toward it with
  /// the feet, balance and planes solved again (each checked like a frame); the frames after are
  /// those without the bound, so the end is the same, a few frames later. A split needing more
  /// than max_splits frames, or one whose frames between fail a check, ends the continuation
  /// (as a failed frame does). 0: no bound.
  double max_site_speed = 2.0;
  int max_splits = 8;
  /// A frame whose pose (or move) hits a pair the planes did not hold is solved again with that
  /// pair's planes, measured where it hit, this many times before the stage ends.
  int retries = 2;
  /// A frame still failing then (a pose or move through something, the feet slipping, balance
  /// lost, or a split step failing before its first frame) is solved again within a trust region
  /// (IkOptions::max_site_travel) of half the site bound, then a quarter, ... this many times,
  /// before its continuation ends there; a split step failing after some of its frames goes on
  /// from the last of them. A shorter move stays nearer where the frame before's planes were
  /// measured (session 15: collisions had ended 4 of the 7 sensor continuations of the
  /// nm-perturbed Figs. 9-11 runs).
  int shrinks = 4;
  double support_tolerance = 1e-3;  // m: planted contact points stay this close to where they were
  double balance_margin = 0.01;     // m: the balance constraint keeps the COM this far inside the feet
  ClearanceConstraintOptions clearance = default_clearance();
  /// m: the planes' IK tolerance. The IK lets a met level drift to 10x its tolerance while it
  /// serves the levels below; at the default 2e-4 a plane would give way by 2 mm, and the next
  /// frame, starting there, could take no step that leaves it further in.
  double plane_tolerance = 1e-5;
  IkOptions ik = default_ik();
  /// m: a frame counts as an end only while its pelvis is within this of the posture's height,
  /// the posture check's tolerance (a start outside it is no end: then any end within it wins).
  double pelvis_tolerance = 0.01;
  /// A start whose pelvis is outside pelvis_tolerance (a last arc ending bent-kneed, e.g. on a
  /// random walk's frame) has its held height moved to within pelvis_tolerance - pelvis_margin of
  /// the posture's, pelvis_rate m per frame from the first frame (with the ramp and any dip).
  double pelvis_margin = 0.005;
  double pelvis_rate = 0.005;
  /// The continuations tried from the last frame, each to its own end; the straightest is
  /// appended (a later one only when straighter by more than `stationary`). Empty: one, the default.
  std::vector<ContinuationVariant> variants = default_variants();
  /// rad: the variants with a dip run (all of them) only if the straightest end of the variants
  /// before the first dip is farther than this from the posture's orientation (or there is none).
  /// The dips leave the basin
  /// where the head is tilted back against its limit under the beam, whose plain ends were measured
  /// at 0.33-0.34 rad; from the other basin (plain ends 0.09-0.12 rad) no dip did better (session 13,
  /// docs/avoidance.md). 0: every variant runs.
  double dip_above = 0.2;
  /// rad: the variants with a rest pull (and no dip) run (all of them) only if the straightest
  /// end of the variants before the first of them is farther than this (or there is none). From
  /// the 14 arc-b ends of session 15 the plain ones end at 0.089-0.0997 rad or at 0.11-0.20, the
  /// rest pulls at 0.11-0.14 (docs/avoidance.md). 0: every variant runs.
  double rest_above = 0.1;
  /// rad: the variants held at the bottom of the pelvis band (`low`, with or without a dip) run
  /// (all of them) only if the straightest end of the variants before the first of them is
  /// farther than this (or there is none). Session 16: from 5 of 13 arc-b ends of the
  /// um-perturbed Figs. 9-11 sensor runs every variant before them ended at 0.14-0.38 rad
  /// (docs/avoidance.md). 0: every variant runs.
  double low_above = 0.12;
  /// The continuation as it was (session 11) at `step` and at 0.005 rad per frame; the arms
  /// brought down with weights 1, 3 and 0.3 (session 15); dips of 6, 4 and 8 cm with the head
  /// brought forward to 0.3 rad (measured 2026-12-14 on five starts of Figs. 9-11); then held at
  /// the bottom of the pelvis band, plain and with dips of 4 cm and 8 cm bowing the head to 0.9 and
  /// 1.2 rad and of 2 cm to 0.9 (session 16, docs/avoidance.md). Each group only adds to those
  /// before it: it runs when their ends are far, and its end is kept only when straighter.
  static std::vector<ContinuationVariant> default_variants() {
    ContinuationVariant fine;
    fine.step = 0.005;
    return {ContinuationVariant{},
            fine,
            ContinuationVariant::resting(1.0),
            ContinuationVariant::resting(3.0),
            ContinuationVariant::resting(0.3),
            ContinuationVariant::dipping(0.06, 0.3),
            ContinuationVariant::dipping(0.04, 0.3),
            ContinuationVariant::dipping(0.08, 0.3),
            ContinuationVariant::held_low(),
            ContinuationVariant::held_low(0.04, 0.9),
            ContinuationVariant::held_low(0.08, 1.2),
            ContinuationVariant::held_low(0.02, 0.9)};
  }
  static ClearanceConstraintOptions default_clearance() {
    ClearanceConstraintOptions c;
    c.priority = 1;
    return c;
  }
  /// The regularised IK (TimelineOptions::regularized_ik), its reference the frame before.
  static IkOptions default_ik() {
    IkOptions o = TimelineOptions::regularized_ik();
    o.max_iterations = 50;
    return o;
  }
};

struct GoalContinuationResult {
  int frames_added = 0;
  int steps = 0;                    // family steps solved (frames tried), all continuations
  std::string stop;                 // why it ended: "goal met", "stationary", "time", "collision", "motion",
                                    // "support", "balance", or why it did not start ("not planted", "colliding")
  PostureCheck before, after;       // the posture's check on the last frame before and after the stage
  double min_clearance = 0.0;       // m, the checker's, over the appended frames and the frame before them
  long evaluations = 0;             // checks made (poses and motion samples), all variants
  int variants_run = 0;             // continuations tried
  int variants_skipped = 0;         // variants not run: an end before them was within rest_above, low_above or dip_above
  int variant = -1;                 // the one appended (index into GoalContinuationOptions::variants)
  int splits = 0;                   // frames of split steps (max_site_speed), every variant run
  int shrunk = 0;                   // frames solved within a trust region (shrinks), every variant run
};

/// Continues `traj` from its last frame toward `goal` (see above), appending the frames of the
/// family up to the straightest one. `checker` is the collision filter's model (CollisionFilter::
/// body(), with its allowed touches and near pairs within clearance.activation); `report`, if
/// given, is the last arc's report, updated (and traj.goal_reached and traj.note with it).
/// Throws std::invalid_argument if checker does not copy near pairs out to the activation.
GoalContinuationResult continue_toward_goal(const Figure& figure, const BodyMap& body, const Seat& seat,
                                            const PostureGoal& goal, BodyProximity& checker, Trajectory& traj,
                                            ArcReport* report = nullptr, const GoalContinuationOptions& options = {});

}  // namespace posture
