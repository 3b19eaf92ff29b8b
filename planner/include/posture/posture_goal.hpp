#pragma once
// A static posture as a goal (paper sections 1 and 3): support contacts on the floor or the seat,
// pelvis height and orientation, balance, optionally the torso's orientation; not a stored joint
// vector, so it still holds when the chair moves or collision avoidance perturbs the pose.
// File format "posture-goal" (data/postures/<snake_name>.json):
//
//   {"format": "posture-goal", "version": 1, "name": "Squat",
//    "contacts": [{"contact": "left_foot", "on": "floor"}, {"contact": "right_foot", "on": "floor"}],
//    "pelvis": {"height": 0.55, "pitch": 0.35},     // m above the floor ("on": "seat": above the seat)
//    "torso": {"pitch": 0.6},                       // rad, relative to the heading (arc frame)
//    "balance": true,
//    "hint": {"left_knee_flex": 2.0, ...}}          // rad: where the reference-pose solve starts
//
// Angles: pitch about the heading's Y (forward positive), roll about X, the root's convention.
// A solved reference pose per posture (solve_reference_pose) starts the arcs run alone.
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "posture/body_map.hpp"
#include "posture/figure.hpp"
#include "posture/ik.hpp"
#include "posture/kinematics.hpp"
#include "posture/seat.hpp"

namespace posture {

struct GoalContact {
  int group = -1;                 // index into BodyMap::contacts
  std::string surface = "floor";  // "floor" or "seat"
};

struct PostureGoal {
  std::string name;
  std::string file;
  std::vector<GoalContact> contacts;
  std::optional<double> pelvis_height;  // m above the floor (or above the seat top if pelvis_on_seat)
  bool pelvis_on_seat = false;
  double pelvis_pitch = 0.0, pelvis_roll = 0.0;
  bool pelvis_orientation = false;      // pitch/roll given
  std::optional<double> torso_pitch;
  bool balance = true;
  std::map<int, double> hint;           // DOF index -> value
};

PostureGoal load_posture_goal(const Figure& figure, const BodyMap& body, const std::string& path);

/// Height of a contact surface: the floor (0) or the seat top.
double surface_height(const std::string& surface, const Seat& seat);

/// How well the current state (data, after forward_kinematics) meets a posture goal.
struct PostureCheck {
  double contact_error = 0.0;    // m: largest distance of a contact point from its surface height
  double pelvis_error = 0.0;     // m
  double angle_error = 0.0;      // rad: pelvis (and torso) orientation
  double com_margin = 0.0;       // m: COM inside the goal contacts' support polygon (negative: outside)
  std::string worst;             // what the largest error belongs to
  bool ok(double tolerance = 0.01, double angle_tolerance = 0.05) const {
    return contact_error <= tolerance && pelvis_error <= tolerance && angle_error <= angle_tolerance &&
           com_margin >= -1e-3;
  }
};
PostureCheck check_posture(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                           const PostureGoal& goal, const Seat& seat, double heading);

/// The goal's own pose goals as IK constraints (priority kPriorityGoals): pelvis height (above the
/// floor or the seat), pelvis orientation and torso orientation relative to `heading`, whichever
/// the goal gives. `weight` scales them (the torso weighs half); names start with `prefix`.
/// Used by solve_reference_pose and by the timeline's settle phase.
void append_pose_goals(const Figure& figure, const BodyMap& body, const PostureGoal& goal, const Seat& seat,
                       double heading, double weight, const std::string& prefix, std::vector<IkConstraint>& out);

/// Solves the goal into a pose for this figure: heading `yaw`, pelvis over floor point `xy`
/// (the seat is used for seat contacts). Deterministic. Throws std::runtime_error if the solve
/// cannot meet the goal within 1 cm.
Eigen::VectorXd solve_reference_pose(const Figure& figure, const BodyMap& body, const PostureGoal& goal,
                                     const Seat& seat, const Eigen::Vector2d& xy = Eigen::Vector2d::Zero(),
                                     double yaw = 0.0);

}  // namespace posture
