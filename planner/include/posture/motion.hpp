#pragma once
// Motions of the paper's section 2: one body part toward a goal over [start, start + duration].
//   preaction  (at the start): picks up where the part is now, so the start is implicit;
//   apply      (every frame):  interpolates the goal and the behaviour parameters (progress u in [0,1], eased);
//   postaction (after the last apply): sets the part's behaviour from then on.
// Kinds: "joint" (forward joint motion: interpolate DOF values), "pelvis" (height, pitch, roll,
// forward/lateral shift), "contact" (a contact group unloads, travels and lands on the floor or
// the seat, then is planted), "release" (a contact unloads and lets go), "reach" (an arm's end
// effector to a point; then hold global / hold relative / release), "torso" and "head"
// (orientation), "balance" (switch balance on/off, set its margin).
// Goals are given in the arc frame: x forward along the heading, y left, z up, relative to where
// the part is at preaction unless said otherwise.
#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "posture/behaviour_state.hpp"
#include "posture/body_map.hpp"
#include "posture/seat.hpp"

namespace posture {

/// A motion as data (one entry of a motion-sequence file).
struct MotionSpec {
  enum class Kind { Joint, Pelvis, Contact, Release, Reach, Torso, Head, Balance };
  Kind kind = Kind::Joint;
  std::string name;
  double start = 0.0, duration = 0.0;  // s, within the sequence
  // joint
  std::map<int, double> dofs;          // DOF index -> goal value (rad)
  // pelvis
  std::optional<double> height;        // m above the floor (or the seat top if on_seat)
  bool on_seat = false;
  std::optional<double> pitch, roll;   // rad, relative to the heading
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  // pelvis / contact: forward, lateral (m, arc frame)
  bool has_shift = false;
  bool release_position = false;       // pelvis: stop holding x, y afterwards
  // contact / release
  int group = -1;
  std::string surface = "floor";       // contact: "floor" or "seat"
  double lift = 0.0;                   // m: peak height added mid-way (stepping)
  double unload = 0.3;                 // fraction of the duration spent shifting weight off a planted contact
  bool follow_com = false;             // contact / release: a measured release (LandingOptions::release_lead):
                                       // the weight goes off only as fast as the COM follows, and it waits for it
  bool fade_hold = false;              // release: its hold fades to zero over its duration (ContactState::hold)
  bool to_seat_centre = false;         // contact: land on the seat's centre (offset by `shift` in seat frame)
  bool near_pelvis = false;            // contact: land beside the pelvis (offset by `shift`, arc frame)
  std::vector<Eigen::Vector3d> land_at;  // contact: world landing point of every group point (automatic
                                         // steps, stepping.hpp; not read from files); empty: as above
  // reach
  int arm = 0;                         // 0 left, 1 right
  std::string control = "hold relative location";  // then: "hold global location" / "release"
  std::string effector = "palm";       // "palm", "lower arm", "attached object"
  Eigen::Vector3d object_offset = Eigen::Vector3d::Zero();  // attached object: point in the hand frame
  std::string joints = "to shoulder";  // reach: "to shoulder" / "to waist"
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // reach goal: arc frame, relative to the pelvis at preaction
  // torso / head
  std::optional<double> yaw;
  bool release_after = false;          // torso/head: stop holding the orientation afterwards
  // balance
  bool balance = true;
  std::optional<double> margin;
};

struct MotionContext {
  const Figure& figure;
  const BodyMap& body;
  const Seat& seat;
  const KinematicsData& data;  // forward kinematics of the pose accepted on the previous frame
  BehaviourState& state;
  Eigen::VectorXd& q;          // pose the IK starts from this frame (joint motions write into it)
  double dt = 0.0;             // s, the frame's time step
};

class Motion {
 public:
  explicit Motion(MotionSpec spec) : spec_(std::move(spec)) {}
  virtual ~Motion() = default;
  const MotionSpec& spec() const { return spec_; }
  virtual void preaction(MotionContext& ctx) = 0;
  virtual void apply(MotionContext& ctx, double u) = 0;  // u: linear progress 0..1 (each kind eases it)
  virtual void postaction(MotionContext& ctx) = 0;
  /// Where this motion's goals end: `goals` are the constraints its last apply() appended to
  /// BehaviourState::goals (in that order); their targets are set to where they are at u = 1, so
  /// a planner can aim past the interpolated target (collision avoidance's goal escape,
  /// ProposedFrame::final_constraints). Returns whether it changed any. Default: leaves them.
  virtual bool end_goals(std::span<IkConstraint> /*goals*/) const { return false; }
  /// After apply(): the motion waits for a measurement before its clock may go on (a measured
  /// release whose COM has not followed yet, LandingOptions::release_lead): the timeline applies
  /// it at the same progress next frame, does not end it, and holds back the arc's motions that
  /// have not started. Default: never.
  virtual bool waiting() const { return false; }
  /// Linear progress u in [0, 1] is eased with smoothstep (zero speed at both ends).
  static double ease(double u);

 protected:
  MotionSpec spec_;
};

std::unique_ptr<Motion> make_motion(const MotionSpec& spec);

}  // namespace posture
