#include "posture/contact_layout.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "posture/kinematics.hpp"

namespace posture {

std::vector<std::vector<Eigen::Vector3d>> landing_layout(const Figure& figure, const BodyMap& body,
                                                         const PostureGoal& to, const Eigen::VectorXd& to_reference,
                                                         const MotionSequence& arc, const BehaviourState& state,
                                                         double now) {
  std::vector<std::vector<Eigen::Vector3d>> out(body.contacts.size());
  std::vector<bool> moved(body.contacts.size(), false);
  for (const MotionSpec& m : arc.motions)
    if ((m.kind == MotionSpec::Kind::Contact || m.kind == MotionSpec::Kind::Release) && m.group >= 0 &&
        m.start + m.duration > now + 1e-9)
      moved[static_cast<std::size_t>(m.group)] = true;
  KinematicsData ref(figure);
  forward_kinematics(figure, ref, to_reference);
  // Anchor pairs: (place in the reference layout, where it is planted now), floor x, y.
  std::vector<Eigen::Vector2d> from, here;
  std::vector<int> landing;
  for (const GoalContact& c : to.contacts) {
    if (c.surface != "floor") continue;
    const std::size_t g = static_cast<std::size_t>(c.group);
    const ContactState& s = state.contacts[g];
    if (moved[g] || s.phase != ContactState::Phase::Planted || s.surface != "floor") {
      landing.push_back(c.group);
      continue;
    }
    const auto& points = body.contacts[g].points;
    for (std::size_t i = 0; i < points.size() && i < s.planted.size(); ++i) {
      from.push_back(world_point(ref, points[i].segment, points[i].local).head<2>());
      here.push_back(s.planted[i].head<2>());
    }
  }
  if (from.empty() || landing.empty()) return out;
  Eigen::Vector2d cf = Eigen::Vector2d::Zero(), cn = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    cf += from[i];
    cn += here[i];
  }
  cf /= double(from.size());
  cn /= double(from.size());
  // The turn: least squares over the anchor points (2-D Procrustes); with the anchors all in one
  // spot (a single point) the turn is the change of heading since the reference pose.
  double cross = 0.0, dot = 0.0, spread = 0.0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector2d a = from[i] - cf, b = here[i] - cn;
    cross += a.x() * b.y() - a.y() * b.x();
    dot += a.dot(b);
    spread += a.squaredNorm();
  }
  const double turn = spread > 1e-4 ? std::atan2(cross, dot) : state.heading - to_reference[3];
  const Eigen::Rotation2Dd R(turn);
  for (int g : landing) {
    const auto& points = body.contacts[static_cast<std::size_t>(g)].points;
    auto& place = out[static_cast<std::size_t>(g)];
    for (const BodyPoint& p : points) {
      const Eigen::Vector2d xy = cn + R * (world_point(ref, p.segment, p.local).head<2>() - cf);
      place.emplace_back(xy.x(), xy.y(), 0.0);
    }
  }
  return out;
}

}  // namespace posture
