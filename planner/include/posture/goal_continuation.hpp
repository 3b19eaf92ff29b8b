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
//   2. the position goals: the pelvis kept at the last frame's height;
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
#include <Eigen/Core>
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

struct GoalContinuationOptions {
  double step = 0.02;               // rad: how far the orientation targets turn per frame
  double max_seconds = 2.0;         // s: at most this much motion is appended (frames at the trajectory's fps)
  /// rad: the stage ends once the orientation error has improved by less than this over
  /// `patience` frames at s = 1.
  double stationary = 1e-3;
  int patience = 5;
  double motion_step = 0.01;        // rad: the move between frames is checked at this resolution
  /// A frame whose pose (or move) hits a pair the planes did not hold is solved again with that
  /// pair's planes, measured where it hit, this many times before the stage ends.
  int retries = 2;
  double support_tolerance = 1e-3;  // m: planted contact points stay this close to where they were
  double balance_margin = 0.01;     // m: the balance constraint keeps the COM this far inside the feet
  ClearanceConstraintOptions clearance = default_clearance();
  /// m: the planes' IK tolerance. The IK lets a met level drift to 10x its tolerance while it
  /// serves the levels below; at the default 2e-4 a plane would give way by 2 mm, and the next
  /// frame, starting there, could take no step that leaves it further in.
  double plane_tolerance = 1e-5;
  IkOptions ik = default_ik();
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
  int steps = 0;                    // family steps solved (frames tried)
  std::string stop;                 // why it ended: "goal met", "stationary", "time", "collision", "motion",
                                    // "support", "balance", or why it did not start ("not planted", "colliding")
  PostureCheck before, after;       // the posture's check on the last frame before and after the stage
  double min_clearance = 0.0;       // m, the checker's, over the appended frames and the frame before them
  long evaluations = 0;             // checks made (poses and motion samples)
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
