#include "posture/contact_layout.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "posture/kinematics.hpp"

namespace posture {

namespace {

// Anchor pairs (place in the reference layout, where it is planted now, floor x, y) and how many
// contact groups they come from.
struct Anchors {
  std::vector<Eigen::Vector2d> from, here;
  int groups = 0;
  void add(const KinematicsData& ref, const ContactGroup& group, const ContactState& s) {
    ++groups;
    for (std::size_t i = 0; i < group.points.size() && i < s.planted.size(); ++i) {
      from.push_back(world_point(ref, group.points[i].segment, group.points[i].local).head<2>());
      here.push_back(s.planted[i].head<2>());
    }
  }
};

// The rigid motion of the floor (turn about Z, then shift) that best maps `from` onto `here`
// (2-D Procrustes, least squares): centroids cf, cn and the turn.
struct Fit {
  Eigen::Vector2d cf = Eigen::Vector2d::Zero(), cn = Eigen::Vector2d::Zero();
  double turn = 0.0, spread = 0.0;
};

Fit fit(const Anchors& a) {
  Fit f;
  for (std::size_t i = 0; i < a.from.size(); ++i) {
    f.cf += a.from[i];
    f.cn += a.here[i];
  }
  f.cf /= double(a.from.size());
  f.cn /= double(a.from.size());
  double cross = 0.0, dot = 0.0;
  for (std::size_t i = 0; i < a.from.size(); ++i) {
    const Eigen::Vector2d u = a.from[i] - f.cf, v = a.here[i] - f.cn;
    cross += u.x() * v.y() - u.y() * v.x();
    dot += u.dot(v);
    f.spread += u.squaredNorm();
  }
  f.turn = std::atan2(cross, dot);
  return f;
}

}  // namespace

std::optional<double> layout_turn(const Figure& figure, const BodyMap& body, const PostureGoal& posture,
                                  const Eigen::VectorXd& reference, const BehaviourState& state) {
  KinematicsData ref(figure);
  forward_kinematics(figure, ref, reference);
  Anchors a;
  for (const GoalContact& c : posture.contacts) {
    const std::size_t g = static_cast<std::size_t>(c.group);
    const ContactState& s = state.contacts[g];
    if (c.surface == "floor" && s.phase == ContactState::Phase::Planted && s.surface == "floor")
      a.add(ref, body.contacts[g], s);
  }
  if (a.groups < 2) return std::nullopt;
  const Fit f = fit(a);
  if (f.spread < 1e-4) return std::nullopt;
  return f.turn;
}

std::vector<std::vector<Eigen::Vector3d>> landing_layout(const Figure& figure, const BodyMap& body,
                                                         const PostureGoal& to, const Eigen::VectorXd& to_reference,
                                                         const MotionSequence& arc, const BehaviourState& state,
                                                         double now, std::optional<double> start_turn) {
  std::vector<std::vector<Eigen::Vector3d>> out(body.contacts.size());
  std::vector<bool> moved(body.contacts.size(), false);
  for (const MotionSpec& m : arc.motions)
    if ((m.kind == MotionSpec::Kind::Contact || m.kind == MotionSpec::Kind::Release) && m.group >= 0 &&
        m.start + m.duration > now + 1e-9)
      moved[static_cast<std::size_t>(m.group)] = true;
  KinematicsData ref(figure);
  forward_kinematics(figure, ref, to_reference);
  Anchors anchors;
  std::vector<int> landing;
  for (const GoalContact& c : to.contacts) {
    if (c.surface != "floor") continue;
    const std::size_t g = static_cast<std::size_t>(c.group);
    const ContactState& s = state.contacts[g];
    if (moved[g] || s.phase != ContactState::Phase::Planted || s.surface != "floor") {
      landing.push_back(c.group);
      continue;
    }
    anchors.add(ref, body.contacts[g], s);
  }
  if (anchors.from.empty() || landing.empty()) return out;
  // The turn: least squares over the anchor points when they come from two or more contact
  // groups. One group (a single foot) says little about the body's heading (a foot may have
  // landed toed out by 15 degrees), so then the layout keeps the turn the arc's contacts had at
  // its start (start_turn), or, without one, the change of heading since the reference pose.
  Fit f = fit(anchors);
  if (anchors.groups < 2 || f.spread < 1e-4) f.turn = start_turn ? *start_turn : state.heading - to_reference[3];
  const Eigen::Rotation2Dd R(f.turn);
  for (int g : landing) {
    const auto& points = body.contacts[static_cast<std::size_t>(g)].points;
    auto& place = out[static_cast<std::size_t>(g)];
    for (const BodyPoint& p : points) {
      const Eigen::Vector2d xy = f.cn + R * (world_point(ref, p.segment, p.local).head<2>() - f.cf);
      place.emplace_back(xy.x(), xy.y(), 0.0);
    }
  }
  return out;
}

}  // namespace posture
