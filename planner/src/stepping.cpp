#include "posture/stepping.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace posture {

namespace {
constexpr double kOffBalance = -1e-3;  // m: the timeline's "COM outside the support" threshold
constexpr double kPressed = 1e-2;      // m: the COM this near the balance margin counts as held there

Eigen::Vector2d centroid(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : pts) c += p;
  return pts.empty() ? c : Eigen::Vector2d(c / double(pts.size()));
}
}  // namespace

std::vector<bool> reserved_contacts(const BodyMap& body, const MotionSequence& arc, double from, double to) {
  std::vector<bool> out(body.contacts.size(), false);
  for (const MotionSpec& m : arc.motions)
    if ((m.kind == MotionSpec::Kind::Contact || m.kind == MotionSpec::Kind::Release) && m.group >= 0 &&
        static_cast<std::size_t>(m.group) < out.size() && m.start < to + 1e-9 && m.start + m.duration > from - 1e-9)
      out[static_cast<std::size_t>(m.group)] = true;
  return out;
}

Stepper::Stepper(const Figure& figure, const BodyMap& body, SteppingOptions options)
    : figure_(&figure), body_(&body), options_(std::move(options)), scratch_(figure) {
  for (const std::string& name : options_.feet) {
    const int g = body.contact_index(name);
    if (g < 0) throw std::invalid_argument("stepping: no contact group '" + name + "' in the body map");
    feet_.push_back(g);
  }
  if (!(options_.duration > 0) || !(options_.max_length > 0) || options_.unload < 0 || options_.unload >= 1)
    throw std::invalid_argument("stepping: duration and max_length must be positive, unload in [0, 1)");
}

void Stepper::reset() {
  busy_until_ = -1e300;
  has_previous_ = false;
  steps_ = 0;
}

std::optional<StepPlan> Stepper::plan_step(const BehaviourState& state, const Eigen::Vector2d& aim) const {
  std::vector<std::vector<Eigen::Vector2d>> foot(feet_.size());
  std::vector<Eigen::Vector2d> all;
  for (std::size_t f = 0; f < feet_.size(); ++f) {
    for (const auto& p : state.contacts[static_cast<std::size_t>(feet_[f])].planted) foot[f].push_back(p.head<2>());
    all.insert(all.end(), foot[f].begin(), foot[f].end());
  }
  Eigen::Vector2d dir = aim - centroid(all);
  if (dir.norm() < 1e-6) return std::nullopt;
  dir.normalize();
  // Across the heading (left positive): each foot keeps its side of the others.
  const Eigen::Vector2d left(-std::sin(state.heading), std::cos(state.heading));
  struct Candidate {
    std::size_t foot;
    double length, inside, trail;
  };
  std::optional<Candidate> best, longest;  // longest: the full step nearest to holding the aim
  auto better = [](const Candidate& a, const Candidate& b) {
    if (std::abs(a.length - b.length) > 1e-9) return a.length < b.length;
    if (std::abs(a.trail - b.trail) > 1e-9) return a.trail < b.trail;  // the trailing foot steps
    return a.foot < b.foot;
  };
  const double goal = options_.clearance;
  for (std::size_t f = 0; f < feet_.size(); ++f) {
    std::vector<Eigen::Vector2d> others;
    for (std::size_t o = 0; o < feet_.size(); ++o)
      if (o != f) others.insert(others.end(), foot[o].begin(), foot[o].end());
    const double side_now = left.dot(centroid(foot[f]) - centroid(others));
    const double trail = dir.dot(centroid(foot[f]));
    for (double s = 0.02; s <= options_.max_length + 1e-9; s += 0.01) {
      std::vector<Eigen::Vector2d> pts = others;
      for (const auto& p : foot[f]) pts.push_back(p + s * dir);
      const double side = left.dot(centroid(foot[f]) + s * dir - centroid(others));
      if (others.size() > 0 && (side * side_now <= 0 || std::abs(side) < options_.min_width)) continue;
      const double inside = polygon_inside_distance(convex_hull_2d(pts), aim);
      if (s + 0.01 > options_.max_length + 1e-9 && (!longest || inside > longest->inside))
        longest = Candidate{f, s, inside, trail};
      if (inside >= goal) {
        Candidate c{f, s, inside, trail};
        if (!best || better(c, *best)) best = c;
        break;
      }
    }
  }
  // No step holds it: the longest one that brings it nearest, if that is nearer than now.
  if (!best && longest && longest->inside > polygon_inside_distance(convex_hull_2d(all), aim)) best = longest;
  if (!best) return std::nullopt;
  StepPlan plan;
  plan.group = feet_[best->foot];
  plan.aim = aim;
  for (const auto& p : state.contacts[static_cast<std::size_t>(plan.group)].planted)
    plan.targets.emplace_back(p.x() + best->length * dir.x(), p.y() + best->length * dir.y(), p.z());
  return plan;
}

std::optional<StepPlan> Stepper::check(double t, const KinematicsData& data, const BehaviourState& state,
                                       const std::vector<IkConstraint>& constraints, const Eigen::VectorXd& q_start,
                                       const IkOptions& ik, const std::vector<bool>* free_dofs,
                                       const std::vector<bool>& reserved) {
  const Eigen::Vector2d com = data.com.head<2>();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  if (has_previous_ && t > previous_t_) velocity = (com - previous_com_) / (t - previous_t_);
  has_previous_ = true;
  previous_t_ = t;
  previous_com_ = com;
  if (!options_.enabled || !state.balance || t < busy_until_) return std::nullopt;
  // Only on the feet alone, both planted, neither moved by the arc during the step.
  for (std::size_t g = 0; g < state.contacts.size(); ++g) {
    const ContactState& c = state.contacts[g];
    const bool is_foot = std::find(feet_.begin(), feet_.end(), static_cast<int>(g)) != feet_.end();
    if (is_foot && (c.phase != ContactState::Phase::Planted || (g < reserved.size() && reserved[g])))
      return std::nullopt;
    if (!is_foot && c.phase != ContactState::Phase::Free) return std::nullopt;
  }
  const double margin = balance_margin(*figure_, data, *body_, state);
  std::optional<Eigen::Vector2d> aim;
  bool off = false;
  if (margin < kOffBalance) {
    aim = com + 0.5 * options_.duration * velocity;
    off = true;
  } else if (margin < state.balance_margin + kPressed) {
    // Pressed against the margin: is balance what holds a goal back?
    std::vector<IkConstraint> without;
    std::vector<double> before;
    double short_by = 0.0;  // the largest goal residual
    bool goals = false;
    for (const IkConstraint& c : constraints)
      if (c.type != IkConstraint::Type::Balance) {
        without.push_back(c);
        before.push_back(c.is_support ? 0.0 : constraint_residual(*figure_, data, c));
        short_by = std::max(short_by, before.back());
        goals = goals || !c.is_support;
      }
    const auto support = convex_hull_2d(actual_support(*figure_, data, *body_, state));
    if (!goals) {
      // No goal to hold back, but the COM is carried out anyway (by what the IK may not move: a
      // forward joint motion): step if it leaves the polygon within a step's time.
      const Eigen::Vector2d ahead = com + options_.duration * velocity;
      if (polygon_inside_distance(support, ahead) >= 0.0) return std::nullopt;
      aim = ahead;
    } else if (short_by > options_.held_back) {
      const IkResult free = solve_ik(*figure_, scratch_, q_start, without, ik, free_dofs);
      double held = 0.0;
      for (std::size_t i = 0; i < without.size(); ++i)
        if (!without[i].is_support) held = std::max(held, before[i] - free.residual[i]);
      if (held < options_.held_back) return std::nullopt;
      const Eigen::Vector2d wanted = scratch_.com.head<2>();
      if (polygon_inside_distance(support, wanted) >= 0.0) return std::nullopt;
      aim = wanted;
    }
  }
  if (!aim) return std::nullopt;
  std::optional<StepPlan> plan = plan_step(state, *aim);
  if (!plan) return std::nullopt;
  plan->off_balance = off;
  busy_until_ = t + options_.duration;
  ++steps_;
  return plan;
}

MotionSpec Stepper::motion(const StepPlan& plan, double start) const {
  MotionSpec m;
  m.kind = MotionSpec::Kind::Contact;
  m.name = "step: " + body_->contacts[static_cast<std::size_t>(plan.group)].name + " (automatic)";
  m.start = start;
  m.duration = options_.duration;
  m.group = plan.group;
  m.surface = "floor";
  m.lift = options_.lift;
  m.unload = options_.unload;
  m.land_at = plan.targets;
  return m;
}

}  // namespace posture
