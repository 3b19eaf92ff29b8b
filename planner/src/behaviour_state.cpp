#include "posture/behaviour_state.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace posture {

void BehaviourState::reset_frame(int dof_count) {
  goals.clear();
  locked.assign(static_cast<std::size_t>(dof_count), false);
}

Eigen::Matrix3d heading_rotation(double yaw, double roll, double pitch) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

namespace {
bool carries_weight(const ContactState& c) {
  return c.phase == ContactState::Phase::Planted || c.phase == ContactState::Phase::Unloading;
}
}  // namespace

// While a contact comes down, the ones unloading keep the weight it has not taken yet
// (LandingOptions::hold_unloading): their unload is at most the landing contacts' mean load.
namespace {
double pending_landing(const BehaviourState& state) {
  double pending = 1.0;
  if (state.landing_model.measured && state.landing_model.hold_unloading)
    for (const ContactState& c : state.contacts)
      if (c.phase == ContactState::Phase::Moving && c.descending) {
        double mean = 0.0;
        for (double l : c.point_load) mean += l;
        pending = std::min(pending, c.point_load.empty() ? 0.0 : mean / double(c.point_load.size()));
      }
  return pending;
}
}  // namespace

std::vector<Eigen::Vector2d> balance_support(const BodyMap& body, const BehaviourState& state) {
  std::vector<Eigen::Vector2d> firm, unloading;
  std::vector<double> weight;
  for (std::size_t g = 0; g < body.contacts.size(); ++g) {
    const ContactState& c = state.contacts[g];
    if (c.phase == ContactState::Phase::Planted)
      for (const auto& p : c.planted) firm.push_back(p.head<2>());
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : firm) centre += p;
  if (!firm.empty()) centre /= double(firm.size());
  std::vector<Eigen::Vector2d> out = firm;
  const double pending = pending_landing(state);
  for (std::size_t g = 0; g < body.contacts.size(); ++g) {
    const ContactState& c = state.contacts[g];
    const bool unloading = c.phase == ContactState::Phase::Unloading;
    const bool loading = c.phase == ContactState::Phase::Moving && c.load > 0.0;
    if (!unloading && !loading) continue;
    for (std::size_t i = 0; i < c.planted.size(); ++i) {
      // A landing point counts only once it is down and loading (ContactMotion measures it).
      const double load = unloading ? 1.0 : (i < c.point_load.size() ? c.point_load[i] : c.load);
      if (!unloading && !(load > 0.0)) continue;
      const double shrink = unloading ? std::min(c.unload, pending) : 1.0 - load;
      Eigen::Vector2d xy = c.planted[i].head<2>();
      out.push_back(firm.empty() ? xy : xy + shrink * (centre - xy));
    }
  }
  return out;
}

namespace {
bool measured_release(const BehaviourState& state) {
  return state.landing_model.measured && state.landing_model.release_lead > 0.0 && state.balance;
}
// Signed distance of com inside the balance polygon (negative: outside); +inf when there is none.
double inside_balance(const BodyMap& body, const BehaviourState& state, const Eigen::Vector2d& com) {
  const auto hull = convex_hull_2d(balance_support(body, state));
  return hull.size() >= 3 ? polygon_inside_distance(hull, com) : std::numeric_limits<double>::infinity();
}
}  // namespace

double follow_unload(const BodyMap& body, BehaviourState& state, int group, double timed, const Eigen::Vector2d& com) {
  ContactState& c = state.contacts[static_cast<std::size_t>(group)];
  if (!measured_release(state)) return timed;
  const double have = c.phase == ContactState::Phase::Unloading ? c.unload : 0.0;
  if (timed <= have) return have;
  const ContactState saved = c;
  c.phase = ContactState::Phase::Unloading;
  const double allowed = state.balance_margin - state.landing_model.release_lead;
  auto follows = [&](double s) {
    c.unload = s;
    return inside_balance(body, state, com) >= allowed;
  };
  double out = timed;
  if (!follows(timed)) {
    double lo = have, hi = timed;  // follows(lo) or nothing can be given up this frame
    if (follows(lo))
      for (int i = 0; i < 20; ++i) {
        const double mid = 0.5 * (lo + hi);
        (follows(mid) ? lo : hi) = mid;
      }
    out = lo;
  }
  c = saved;
  return out;
}

bool release_done(const BodyMap& body, BehaviourState& state, int group, const Eigen::Vector2d& com) {
  ContactState& c = state.contacts[static_cast<std::size_t>(group)];
  if (!measured_release(state)) return true;
  if (c.phase == ContactState::Phase::Unloading && c.unload < 1.0 - 1e-9) return false;
  const ContactState saved = c;
  c.phase = ContactState::Phase::Free;
  const bool inside = inside_balance(body, state, com) >= 0.0;
  c = saved;
  return inside;
}

std::vector<Eigen::Vector2d> actual_support(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                                            const BehaviourState& state) {
  (void)figure;
  std::vector<Eigen::Vector2d> out;
  for (std::size_t g = 0; g < body.contacts.size(); ++g) {
    const ContactState& c = state.contacts[g];
    const bool landing = c.phase == ContactState::Phase::Moving && c.load > 0.0;
    if (!carries_weight(c) && !landing) continue;
    for (const BodyPoint& p : body.contacts[g].points) {
      const Eigen::Vector3d w = world_point(data, p.segment, p.local);
      if (landing && w.z() - c.surface_z > 0.01) continue;
      out.push_back(w.head<2>());
    }
  }
  return out;
}

std::vector<std::string> support_names(const BodyMap& body, const BehaviourState& state) {
  std::vector<std::string> out;
  for (std::size_t g = 0; g < body.contacts.size(); ++g)
    if (carries_weight(state.contacts[g])) out.push_back(body.contacts[g].name);
  return out;
}

double balance_margin(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                      const BehaviourState& state) {
  auto hull = convex_hull_2d(actual_support(figure, data, body, state));
  return polygon_inside_distance(hull, data.com.head<2>());
}

void build_constraints(const Figure& figure, const KinematicsData& data, const BodyMap& body,
                       const BehaviourState& state, std::vector<IkConstraint>& out) {
  out.clear();
  const double pending = pending_landing(state);
  for (std::size_t g = 0; g < body.contacts.size(); ++g) {
    const ContactState& c = state.contacts[g];
    if (!carries_weight(c)) continue;
    double weight = kWeightSupport;
    if (c.phase == ContactState::Phase::Unloading && state.landing_model.measured)
      weight *= std::max(state.landing_model.fade_unloading, 1.0 - std::min(c.unload, pending));
    if (c.phase == ContactState::Phase::Unloading) weight *= c.hold;  // a release's "fade_hold"
    if (!(weight > 0.0)) continue;  // a release's last frame: not held any more (still counted by balance)
    for (std::size_t i = 0; i < c.planted.size(); ++i) {
      IkConstraint k;
      k.type = IkConstraint::Type::PointToPoint;
      k.name = body.contacts[g].name + " planted";
      k.point = body.contacts[g].points[i];
      k.target = c.planted[i];
      k.priority = kPriorityContacts;
      k.weight = weight;
      k.is_support = true;
      out.push_back(std::move(k));
    }
  }
  if (state.balance) {
    auto support = balance_support(body, state);
    if (support.size() >= 3) {
      IkConstraint b = IkConstraint::balance(convex_hull_2d(support), state.balance_margin, JointSet::all(),
                                             kPriorityBalance, kWeightSupport);
      b.is_support = true;
      if (b.support.size() >= 3) out.push_back(std::move(b));
    }
  }
  const int root = 0;
  if (state.pelvis.height) {
    IkConstraint k;
    k.type = IkConstraint::Type::PointToPlane;
    k.name = "pelvis height";
    k.point = {root, Eigen::Vector3d::Zero()};
    k.target = Eigen::Vector3d(0, 0, state.pelvis.z);
    k.normal = Eigen::Vector3d::UnitZ();
    k.priority = kPriorityGoals;
    out.push_back(std::move(k));
  }
  if (state.pelvis.position) {
    for (int axis = 0; axis < 2; ++axis) {
      IkConstraint k;
      k.type = IkConstraint::Type::PointToPlane;
      k.name = axis == 0 ? "pelvis x" : "pelvis y";
      k.point = {root, Eigen::Vector3d::Zero()};
      k.target = Eigen::Vector3d(state.pelvis.xy.x(), state.pelvis.xy.y(), 0);
      k.normal = axis == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      k.priority = kPriorityGoals;
      k.weight = 0.5;
      out.push_back(std::move(k));
    }
  }
  if (state.pelvis.orientation) {
    IkConstraint k;
    k.type = IkConstraint::Type::Orientation;
    k.name = "pelvis orientation";
    k.point = {root, Eigen::Vector3d::Zero()};
    k.rotation = state.pelvis.rotation;
    k.priority = kPriorityGoals;
    k.joints = JointSet::chain(figure.segments[root].name);
    out.push_back(std::move(k));
  }
  for (auto [behaviour, part] : {std::pair{&state.torso, &body.torso}, std::pair{&state.head, &body.head}}) {
    if (!behaviour->active) continue;
    IkConstraint k;
    k.type = IkConstraint::Type::Orientation;
    k.name = part->segment + " orientation";
    k.point = {figure.segment(part->segment), Eigen::Vector3d::Zero()};
    k.rotation = behaviour->rotation;
    k.joints = JointSet::chain(part->up_to);
    k.priority = kPriorityGoals;
    k.weight = 0.5;
    out.push_back(std::move(k));
  }
  for (int a = 0; a < 2; ++a) {
    const ArmBehaviour& arm = state.arms[a];
    if (arm.control == ArmBehaviour::Control::Release) continue;
    IkConstraint k;
    k.type = IkConstraint::Type::PointToPoint;
    k.name = std::string(a == 0 ? "left" : "right") + " arm reach";
    k.point = arm.effector;
    k.target = arm.control == ArmBehaviour::Control::HoldGlobal ? arm.target : data.world[arm.reference] * arm.target;
    k.joints = arm.joints;
    k.priority = kPriorityGoals;
    out.push_back(std::move(k));
  }
  out.insert(out.end(), state.goals.begin(), state.goals.end());
}

}  // namespace posture
