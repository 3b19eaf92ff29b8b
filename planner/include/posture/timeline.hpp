#pragma once
// The timeline: runs a path of arcs frame by frame into a Trajectory (paper sections 2-3).
//
// Per frame, for the arc being executed (local time t):
//   1. motions whose start time has come run their preaction (they read the pose of the previous
//      frame: the start is implicit), active motions apply() their interpolated goals and
//      behaviour parameters, motions that end run their postaction;
//   2. the behaviour state becomes one list of constraints, solved together by solve_ik from the
//      previous pose (forward joint motions set their DOFs first and lock them);
//   3. the proposed pose goes through the PoseFilter (pose_filter.hpp, collision avoidance in
//      issue 5); if the filter changes it, the behaviours are re-solved from its pose and the
//      filter asked again, up to filter_rounds times;
//   4. the accepted pose is recorded with the arc, the active motions, the support contacts,
//      the COM and whether the COM is over the support polygon.
// At the start of every arc the behaviours are set from the arc's initial posture: its contacts
// planted where they are, balance on. Over the last 30% of an arc the target posture's own goals
// (pelvis height and orientation, torso) join in with a rising weight, so the arc settles into its
// posture even from a perturbed start (optionally with a pull of the free joints toward the target
// posture's reference pose, TimelineOptions::rest_pull).
#include <Eigen/Core>
#include <vector>

#include "posture/ik.hpp"
#include "posture/motion_library.hpp"
#include "posture/pose_filter.hpp"
#include "posture/stepping.hpp"
#include "posture/trajectory.hpp"

namespace posture {

struct TimelineOptions {
  double fps = 30.0;        // frames per second (each arc gets round(duration * fps) frames)
  /// The per-frame IK: the regularised one since 2026-12-14 session 12 (docs/kinematics.md,
  /// "Regularisation"); default_ik() is the unregularised solve of before (posture transit --ik default).
  IkOptions ik = regularized_ik();
  /// A person's speed (m/s; 0: off): when on, the per-frame IK's trust region is
  /// ik.max_site_travel = max_site_speed / fps (no site moves farther in one frame), and an arc
  /// whose data asks more than that reaches its posture late: it goes on settling (below).
  double max_site_speed = 0.0;
  /// With the trust region on (max_site_speed, or ik.max_site_travel set directly): a frame the
  /// region holds back (the figure moving at the bound's speed, at least half the travel, while the
  /// unbounded answer is farther) stops the sequence's clock for a frame (its motions wait), for up
  /// to hold_wait (s) per arc; and an arc that ends its data off its target posture goes on settling
  /// (its motions ended, the target posture's goals at full weight) for up to settle_wait, until the
  /// posture's constraints are met or the figure is at rest. The frames are recorded
  /// (ArcReport::settle_frames, both kinds); the arc's graph cost stays its data's duration.
  double hold_wait = 2.0;
  double settle_wait = 1.0;
  int filter_rounds = 3;    // filter / behaviour alternations per frame
  /// Over the last 30% of each arc, pull the joints no behaviour decides toward the target
  /// posture's reference pose (lowest IK priority; see timeline.cpp). Off by default: on the
  /// shipped graph it changes which chained paths end in their posture rather than fixing them
  /// all, and costs about 1.7x the IK time (docs/motion.md).
  bool rest_pull = false;
  /// Landing contacts of an arc's target posture go where its reference layout puts them
  /// relative to the contacts that stay planted (contact_layout.hpp). Off: where the data says.
  bool contact_layout = true;
  /// How landing contacts take weight (behaviour_state.hpp): by measurement, touch then load
  /// (landing.measured, the default since 2026-12-14 session 12), or with measured = false by
  /// time (the last 10% of the travel; posture transit --landing timed).
  LandingOptions landing = measured_landing();
  /// Automatic stepping when balance cannot keep the COM over the feet (stepping.hpp);
  /// stepping.enabled = false: the feet move only where a motion sequence says so.
  SteppingOptions stepping;
  /// The well-posed per-frame IK (docs/kinematics.md, "Regularisation"), the default: default_ik()
  /// with a pull of weight 1e-2 toward the previous frame's pose (fading to a tenth over each arc's
  /// settling, timeline.cpp) and a solve to a stationary point. With measured landings all 90 paths
  /// pass with it (stepping off and on), the trap transit reaches its target and Figs. 9-11 end
  /// nearer Stand than with default_ik() (measured 2026-12-14 session 12, docs/motion.md); a
  /// left-right asymmetric 1e-9 rad change of the start pose still grows to 0.05 rad in arc a.
  static IkOptions regularized_ik() {
    IkOptions o = default_ik();
    o.regularization = 1e-2;
    o.step_tolerance = 1e-6;
    o.fast_step = true;  // well-posed: rounding-sized changes stay rounding-sized
    return o;
  }
  /// The unregularised per-frame IK (the default until 2026-12-14 session 12).
  static IkOptions default_ik() {
    IkOptions o;
    o.max_iterations = 30;
    o.tolerance = 2e-4;
    return o;
  }
  static LandingOptions measured_landing() {
    LandingOptions l;
    l.measured = true;
    return l;
  }
};

/// Per-arc outcome: how the final pose meets the arc's target posture.
struct ArcReport {
  std::string arc;
  PostureCheck check;
  int frames = 0;
  int unbalanced_frames = 0;
  int steps = 0;  // automatic steps taken in the arc (stepping.hpp)
  int settle_frames = 0;  // frames the clock stood for the speed limit: held frames and settling after the data's end
  int hold_frames = 0;    // of those, the frames the trust region held (TimelineOptions::hold_wait)
};

/// Runs the arcs (indices into the library's graph, consecutive) starting from q_start, which
/// should be a pose of the first arc's initial posture. filter: nullptr = PassThroughFilter.
/// trajectory.goal_reached is false (with a note) if an arc ends more than 1 cm (or 0.05 rad)
/// from its target posture's constraints.
Trajectory run_arcs(const MotionLibrary& library, const std::vector<std::size_t>& arcs, const Eigen::VectorXd& q_start,
                    const TimelineOptions& options = {}, PoseFilter* filter = nullptr,
                    std::vector<ArcReport>* reports = nullptr);

}  // namespace posture
