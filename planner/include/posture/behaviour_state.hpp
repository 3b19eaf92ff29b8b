#pragma once
// The behaviours of the paper's section 2, as the state that motions animate: per contact group
// (planted / unloading / moving / free), the pelvis, torso and head orientation behaviours, the
// two arms' reach behaviours ("hold global location", "hold relative location", "release") and
// balance. Every frame the state becomes one list of IK constraints, solved together, so
// overlapping motions blend through the constraint solver.
//
// Importance: planted contacts and balance weigh kWeightSupport, everything a motion moves toward
// a goal (moving contacts, pelvis, torso, head, reach) kWeightGoal: balance and contacts win over
// the goals, and a goal that would topple the figure is met only as far as balance allows.
// All are solved in one priority level with these weights: the strict null-space priorities of
// solve_ik lose the lower levels' freedom when many contact rows are stacked (a figure kneeling on
// both knees could not raise its pelvis at all), so weights are used instead (reported).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "posture/body_map.hpp"
#include "posture/ik.hpp"
#include "posture/kinematics.hpp"

namespace posture {

constexpr int kPriorityContacts = 0;
constexpr int kPriorityBalance = 0;
constexpr int kPriorityGoals = 0;
constexpr double kWeightSupport = 400.0;
constexpr double kWeightGoal = 1.0;

/// How a landing contact takes weight and the contacts it relieves give it up (motions.cpp,
/// ContactMotion; behaviour_state.cpp). `measured` off (the default): a landing contact takes
/// weight over the last 10 % of its travel, by time. On: touch, then load, by measurement, not by
/// a share of the motion's time:
///   - the travel's target reaches the surface `press` seconds before the motion ends and rests
///     there, every point pulled onto the surface at `press_weight` (a support's weight), so a
///     contact that lags its target, or that balance holds up, is pressed down before it is planted
///     (the press's weight ramped in from a goal's, `press_ramp`);
///   - a point counts for balance only once the pose accepted on the previous frame has it within
///     `touch` of its surface (the 1 cm `actual_support` records: balance never counts a point the
///     recorded support leaves out), in the second half of its travel; from that frame it takes its
///     share of the weight over `load_time` seconds (a point that lifts off again counts no more);
///   - while a contact comes down (the second half of its travel, not yet fully loaded), every
///     unloading contact keeps the weight it has not taken (`hold_unloading`: an unloading contact's
///     unload is at most the landing contacts' mean load), so balance stays over the old support
///     until the new one is really down; and an unloading contact is held at kWeightSupport times
///     max(`fade_unloading`, 1 - unload): it gives up its hold as it gives up its weight.
/// Measured 2026-12-14 (session 11, docs/motion.md): on, all 90 paths pass with either IK, with
/// stepping off and on, and in the neighbourhood of each parameter. TimelineOptions turns it on by
/// default since 2026-12-14 session 12 (with the regularised IK); measured = false: by time.
struct LandingOptions {
  bool measured = false;
  double touch = 0.01;                    // m
  double load_time = 0.1;                 // s
  double press = 0.15;                    // s
  double press_weight = kWeightSupport;   // weight of the pull onto the surface while pressed
  /// The press's weight rises from kWeightGoal to press_weight over the press interval (eased,
  /// geometrically) instead of starting at press_weight: switched on at a support's weight in one
  /// frame it swung the heel of e's right foot (on its toes, free to turn about them) 7.7 cm in
  /// that frame (session 12, docs/motion.md).
  bool press_ramp = true;
  bool hold_unloading = true;
  double fade_unloading = 0.025;          // share of kWeightSupport an unloaded contact is held with
  /// Measured releases (with `measured`, for the motions whose data says "follow_com"; 0: by time,
  /// as every other release): an unloading contact's share of the weight
  /// goes only as fast as the COM follows, so the balance polygon, shrinking toward the remaining
  /// supports, is never more than `release_lead` past the COM (less the balance margin) at a
  /// frame's start (follow_unload); and a release (or a contact motion's unloading) ends only when
  /// it is unloaded and the COM is inside what remains (release_done): until then its clock
  /// stands still, and so do the motions of its arc that have not started (Motion::waiting,
  /// timeline.cpp), at most `release_wait` seconds. Without it the polygon passed the COM by 3-6
  /// cm in one frame and the least-norm answer swung the head 13-70 cm (arcs n, o, p; session 13,
  /// docs/motion.md).
  double release_lead = 0.01;             // m
  double release_wait = 1.0;              // s
};

struct ContactState {
  enum class Phase { Free, Planted, Unloading, Moving };
  Phase phase = Phase::Free;
  std::vector<Eigen::Vector3d> planted;  // world positions held while Planted/Unloading
  double unload = 0.0;                   // Unloading: 0 (full support) .. 1 (no longer carries weight)
  double load = 0.0;                     // Moving, touching down: largest of point_load
  std::vector<double> point_load;        // Moving: per point, 0 (up, or not loaded yet) .. 1 (full support)
  bool descending = false;               // Moving: coming down onto its surface (the travel's second half)
  double surface_z = 0.0;                // height of the surface it rests on / lands on, m
  std::string surface = "floor";         // what it rests on: "floor" or "seat"
  /// Unloading by a release whose data says "fade_hold": the share of its hold (the planted
  /// points' weight) it still keeps, 1 .. 0 over the release, so the hold vanishes continuously
  /// instead of from its fade floor (LandingOptions::fade_unloading) in its last frame.
  double hold = 1.0;
};

struct OrientationBehaviour {
  bool active = false;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // goal world rotation of the segment
};

struct PelvisBehaviour {
  bool height = false, orientation = false, position = false;
  double z = 0.0;                                          // world height of the pelvis origin, m
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();            // world x, y of the pelvis origin
};

struct ArmBehaviour {
  enum class Control { Release, HoldGlobal, HoldRelative };
  Control control = Control::Release;
  BodyPoint effector;
  JointSet joints;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // HoldGlobal: world; HoldRelative: in ref segment frame
  int reference = 0;                                  // HoldRelative: reference segment
};

struct BehaviourState {
  std::vector<ContactState> contacts;  // one per BodyMap contact group
  PelvisBehaviour pelvis;
  OrientationBehaviour torso, head;
  ArmBehaviour arms[2];
  bool balance = true;
  double balance_margin = 0.01;        // m inside the support polygon
  double heading = 0.0;                // yaw of the arc frame (motion goals are given in it), rad
  LandingOptions landing_model;        // how landing contacts take weight (TimelineOptions::landing)
  /// Per contact group, set at the start of an arc: where a landing contact of the arc's target
  /// posture goes (world points, one per group point; empty: where the motion's data says).
  /// See contact_layout.hpp.
  std::vector<std::vector<Eigen::Vector3d>> landing;

  // Per frame, filled by the active motions' apply():
  std::vector<IkConstraint> goals;     // constraints of motions in progress
  std::vector<bool> locked;            // DOFs set by forward joint motions (IK may not move them)

  void reset_frame(int dof_count);
};

/// All constraints of the state for this frame: planted contacts, balance, behaviours, goals.
void build_constraints(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                       const BehaviourState& state, std::vector<IkConstraint>& out);

/// Floor points of the support polygon the balance behaviour aims for: unloading contacts shrink
/// toward the remaining supports as they unload, the points of landing contacts that are down
/// grow out of them as they load (weight is shifted gradually, so balance never asks for a jump,
/// and never counts a point the actual support leaves out).
std::vector<Eigen::Vector2d> balance_support(const BodyMap& body, const BehaviourState& state);

/// Measured release (LandingOptions::release_lead): the unload share for contact group `group`
/// this frame, given the share `timed` its motion's clock asks for: at least the share it already
/// has, at most `timed`, and no more than keeps the balance polygon within release_lead (plus the
/// margin) of `com`, the COM at the frame's start. Returns `timed` when releases go by time, balance
/// is off or no firm support remains.
double follow_unload(const BodyMap& body, BehaviourState& state, int group, double timed, const Eigen::Vector2d& com);

/// Whether an unloading contact may let go (measured releases): fully unloaded and `com` inside the
/// support without it (a landing contact still coming down may hold it, hold_unloading: waiting for
/// that kept arc h's buttocks at a support's weight until the end and h ended 0.42 rad off Supine).
/// Always true when releases go by time.
bool release_done(const BodyMap& body, BehaviourState& state, int group, const Eigen::Vector2d& com);

/// The actual support: points of planted and unloading contacts, and of landing contacts already
/// within 1 cm of their surface, where they are now (data).
std::vector<Eigen::Vector2d> actual_support(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                                            const BehaviourState& state);

/// Names of the contact groups carrying weight (planted or unloading).
std::vector<std::string> support_names(const BodyMap& body, const BehaviourState& state);

/// Signed distance of the COM (x, y) inside the actual support polygon, m (negative: outside).
double balance_margin(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                      const BehaviourState& state);

/// Rotation of the arc frame: yaw about Z, then roll about X, then pitch about Y (the root's convention).
Eigen::Matrix3d heading_rotation(double yaw, double roll, double pitch);

}  // namespace posture
