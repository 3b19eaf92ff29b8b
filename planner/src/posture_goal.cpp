#include "posture/posture_goal.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "posture/behaviour_state.hpp"
#include "posture/ik.hpp"
#include "posture/json_input.hpp"

namespace posture {

double surface_height(const std::string& surface, const Seat& seat) { return surface == "seat" ? seat.top.z() : 0.0; }

PostureGoal load_posture_goal(const Figure& figure, const BodyMap& body, const std::string& path) {
  nlohmann::json doc = read_json_file(path);
  JsonField root(doc, path);
  if (root.has("format") && root["format"].string() != "posture-goal") root["format"].fail("expected \"posture-goal\"");
  PostureGoal g;
  g.file = path;
  g.name = root["name"].string();
  JsonField contacts = root["contacts"];
  if (!contacts.is_array()) contacts.fail("expected an array of {\"contact\", \"on\"}");
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    GoalContact c;
    std::string name = contacts[i]["contact"].string();
    c.group = body.contact_index(name);
    if (c.group < 0) contacts[i]["contact"].fail("unknown contact '" + name + "'; use one of " + body.contact_list());
    c.surface = contacts[i].string_or("on", "floor");
    if (c.surface != "floor" && c.surface != "seat") contacts[i]["on"].fail("expected \"floor\" or \"seat\"");
    g.contacts.push_back(c);
  }
  if (root.has("pelvis")) {
    JsonField p = root["pelvis"];
    if (p.has("height")) g.pelvis_height = p["height"].number();
    g.pelvis_on_seat = p.string_or("on", "floor") == "seat";
    if (p.has("pitch") || p.has("roll")) {
      g.pelvis_orientation = true;
      g.pelvis_pitch = p.number_or("pitch", 0.0);
      g.pelvis_roll = p.number_or("roll", 0.0);
    }
  }
  if (root.has("torso")) g.torso_pitch = root["torso"]["pitch"].number();
  g.balance = root.boolean_or("balance", true);
  if (root.has("hint")) {
    JsonField h = root["hint"];
    for (const std::string& dof : h.keys()) {
      int d = figure.dof_index(dof);
      if (d < 0) h[dof].fail("no DOF '" + dof + "' in the figure");
      double v = h[dof].number();
      if (v < figure.q_min()[d] - 1e-9 || v > figure.q_max()[d] + 1e-9)
        h[dof].fail("outside the joint limits [" + std::to_string(figure.q_min()[d]) + ", " +
                    std::to_string(figure.q_max()[d]) + "] rad");
      g.hint[d] = v;
    }
  }
  return g;
}

namespace {

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

std::vector<Eigen::Vector2d> goal_support(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                                          const PostureGoal& goal) {
  (void)figure;
  std::vector<Eigen::Vector2d> pts;
  for (const auto& c : goal.contacts)
    for (const auto& p : body.contacts[c.group].points) pts.push_back(world_point(data, p.segment, p.local).head<2>());
  return convex_hull_2d(pts);
}

}  // namespace

PostureCheck check_posture(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                           const PostureGoal& goal, const Seat& seat, double heading) {
  PostureCheck r;
  for (const auto& c : goal.contacts) {
    const double h = surface_height(c.surface, seat);
    const auto& group = body.contacts[c.group];
    for (std::size_t i = 0; i < group.points.size(); ++i) {
      double e = std::abs(world_point(data, group.points[i].segment, group.points[i].local).z() - h);
      if (e > r.contact_error) {
        r.contact_error = e;
        r.worst = group.name + " " + group.labels[i];
      }
    }
  }
  if (goal.pelvis_height) {
    double want = *goal.pelvis_height + (goal.pelvis_on_seat ? seat.top.z() : 0.0);
    r.pelvis_error = std::abs(data.world[0].translation().z() - want);
  }
  if (goal.pelvis_orientation)
    r.angle_error = rotation_angle(data.world[0].linear(), heading_rotation(heading, goal.pelvis_roll, goal.pelvis_pitch));
  if (goal.torso_pitch) {
    int s = figure.segment(body.torso.segment);
    r.angle_error = std::max(r.angle_error, rotation_angle(data.world[s].linear(), heading_rotation(heading, 0, *goal.torso_pitch)));
  }
  r.com_margin = goal.balance ? polygon_inside_distance(goal_support(figure, data, body, goal), data.com.head<2>()) : 0.0;
  return r;
}

void append_pose_goals(const Figure& figure, const BodyMap& body, const PostureGoal& goal, const Seat& seat,
                       double heading, double weight, const std::string& prefix, std::vector<IkConstraint>& out) {
  if (goal.pelvis_height) {
    IkConstraint k;
    k.type = IkConstraint::Type::PointToPlane;
    k.name = prefix + "pelvis height";
    k.point = {0, Eigen::Vector3d::Zero()};
    k.target = Eigen::Vector3d(0, 0, *goal.pelvis_height + (goal.pelvis_on_seat ? seat.top.z() : 0.0));
    k.normal = Eigen::Vector3d::UnitZ();
    k.priority = kPriorityGoals;
    k.weight = weight;
    out.push_back(std::move(k));
  }
  if (goal.pelvis_orientation) {
    IkConstraint k;
    k.type = IkConstraint::Type::Orientation;
    k.name = prefix + "pelvis orientation";
    k.point = {0, Eigen::Vector3d::Zero()};
    k.rotation = heading_rotation(heading, goal.pelvis_roll, goal.pelvis_pitch);
    k.joints = JointSet::chain(figure.segments[0].name);
    k.priority = kPriorityGoals;
    k.weight = weight;
    out.push_back(std::move(k));
  }
  if (goal.torso_pitch) {
    IkConstraint k;
    k.type = IkConstraint::Type::Orientation;
    k.name = prefix + "torso orientation";
    k.point = {figure.segment(body.torso.segment), Eigen::Vector3d::Zero()};
    k.rotation = heading_rotation(heading, 0, *goal.torso_pitch);
    k.joints = JointSet::chain(body.torso.up_to);
    k.priority = kPriorityGoals;
    k.weight = 0.5 * weight;
    out.push_back(std::move(k));
  }
}

namespace {
// Starting height of the pelvis when the goal does not fix it: lying postures start low.
double default_pelvis_height(const PostureGoal& goal) {
  return goal.pelvis_orientation && std::abs(goal.pelvis_pitch) > 1.0 ? 0.12 : 0.9;
}
}  // namespace

Eigen::VectorXd solve_reference_pose(const Figure& figure, const BodyMap& body, const PostureGoal& goal,
                                     const Seat& seat, const Eigen::Vector2d& xy, double yaw) {
  Eigen::VectorXd q = figure.neutral();
  for (auto [d, v] : goal.hint) q[d] = v;
  const double pelvis_z = goal.pelvis_height ? *goal.pelvis_height + (goal.pelvis_on_seat ? seat.top.z() : 0.0)
                                             : default_pelvis_height(goal);
  // The root DOFs translate from the root's origin (figure.segments[0].origin).
  const Eigen::Vector3d origin = figure.segments[0].origin.translation();
  q[0] = xy.x() - origin.x();
  q[1] = xy.y() - origin.y();
  q[2] = pelvis_z - origin.z();
  q[3] = yaw;
  q[4] = goal.pelvis_roll;
  q[5] = goal.pelvis_pitch;
  q = figure.clamp(q);

  KinematicsData data(figure);
  IkOptions options;
  options.max_iterations = 300;
  options.tolerance = 2e-4;
  std::vector<IkConstraint> cs;
  auto add_goals = [&](bool with_balance) {
    cs.clear();
    for (const auto& c : goal.contacts) {
      const auto& group = body.contacts[c.group];
      for (std::size_t i = 0; i < group.points.size(); ++i) {
        IkConstraint k;
        k.type = IkConstraint::Type::PointToPlane;
        k.name = group.name + " " + group.labels[i] + " on " + c.surface;
        k.point = group.points[i];
        k.target = Eigen::Vector3d(0, 0, surface_height(c.surface, seat));
        if (c.surface == "seat") {  // on the seat: also over it
          k.target = seat.top;
        }
        k.normal = Eigen::Vector3d::UnitZ();
        k.priority = kPriorityContacts;
        cs.push_back(k);
      }
      if (c.surface == "seat") {  // the seat contact's centre over the seat's centre (soft)
        IkConstraint k;
        k.type = IkConstraint::Type::PointToPoint;
        k.name = group.name + " over seat";
        k.point = group.points[0];
        Eigen::Vector3d off = Eigen::AngleAxisd(seat.yaw, Eigen::Vector3d::UnitZ()) *
                              Eigen::Vector3d(0.0, group.points.size() > 1 ? 0.06 : 0.0, 0.0);
        k.target = seat.top + off;
        k.priority = kPriorityGoals;
        k.weight = 0.3;
        cs.push_back(k);
      }
    }
    if (with_balance && goal.balance) {
      auto hull = goal_support(figure, data, body, goal);
      if (hull.size() >= 3) cs.push_back(IkConstraint::balance(hull, 0.02, JointSet::all(), kPriorityBalance));
    }
    append_pose_goals(figure, body, goal, seat, yaw, 1.0, "", cs);
  };
  // Contacts and pelvis first, then again with balance over the support the contacts now form.
  add_goals(false);
  q = solve_ik(figure, data, q, cs, options).q;
  for (int round = 0; round < 3; ++round) {
    forward_kinematics(figure, data, q);
    add_goals(true);
    q = solve_ik(figure, data, q, cs, options).q;
  }
  forward_kinematics(figure, data, q);
  PostureCheck check = check_posture(figure, data, body, goal, seat, yaw);
  if (!check.ok())
    throw std::runtime_error("posture '" + goal.name + "' (" + goal.file + ") cannot be solved for figure '" +
                             figure.name + "': contact error " + std::to_string(check.contact_error) + " m (" +
                             check.worst + "), pelvis error " + std::to_string(check.pelvis_error) +
                             " m, angle error " + std::to_string(check.angle_error) + " rad, COM margin " +
                             std::to_string(check.com_margin) + " m");
  return q;
}

}  // namespace posture
