// The motion kinds of motion.hpp: each reads its start in preaction, sets behaviour goals in apply
// and leaves a behaviour in postaction.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "posture/motion.hpp"

namespace posture {

double Motion::ease(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

namespace {

Eigen::Matrix3d slerp(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double s) {
  return Eigen::Quaterniond(a).slerp(s, Eigen::Quaterniond(b)).toRotationMatrix();
}

Eigen::Vector2d arc_vector(double heading, const Eigen::Vector2d& v) {
  return Eigen::Rotation2Dd(heading) * v;
}

// Forward joint motion: DOF values interpolated from where they are; the IK does not move them
// while the motion runs.
class JointMotion final : public Motion {
 public:
  using Motion::Motion;
  void preaction(MotionContext& ctx) override {
    for (auto [d, v] : spec_.dofs) start_[d] = ctx.q[d];
  }
  void apply(MotionContext& ctx, double u) override {
    const double s = ease(u);
    for (auto [d, goal] : spec_.dofs) {
      ctx.q[d] = start_[d] + s * (goal - start_[d]);
      ctx.state.locked[d] = true;
    }
  }
  void postaction(MotionContext& ctx) override { apply(ctx, 1.0); }

 private:
  std::map<int, double> start_;
};

// Pelvis: height, orientation (relative to the heading) and an optional shift of its x, y.
class PelvisMotion final : public Motion {
 public:
  using Motion::Motion;
  void preaction(MotionContext& ctx) override {
    const Pose& p = ctx.data.world[0];
    z0_ = p.translation().z();
    r0_ = p.linear();
    xy0_ = p.translation().head<2>();
    zg_ = spec_.height ? *spec_.height + (spec_.on_seat ? ctx.seat.top.z() : 0.0) : z0_;
    if (spec_.pitch || spec_.roll) {
      // Keep the components not given: read them from the current rotation relative to the heading.
      Eigen::Matrix3d rel = heading_rotation(ctx.state.heading, 0, 0).transpose() * r0_;
      double pitch_now = std::atan2(-rel(2, 0), rel(0, 0));
      double roll_now = std::atan2(rel(2, 1), rel(1, 1));
      rg_ = heading_rotation(ctx.state.heading, spec_.roll.value_or(roll_now), spec_.pitch.value_or(pitch_now));
      orient_ = true;
    }
    xyg_ = xy0_ + arc_vector(ctx.state.heading, spec_.shift);
  }
  void apply(MotionContext& ctx, double u) override {
    const double s = ease(u);
    PelvisBehaviour& b = ctx.state.pelvis;
    if (spec_.height) {
      b.height = true;
      b.z = z0_ + s * (zg_ - z0_);
    }
    if (orient_) {
      b.orientation = true;
      b.rotation = slerp(r0_, rg_, s);
    }
    if (spec_.has_shift) {
      b.position = true;
      b.xy = xy0_ + s * (xyg_ - xy0_);
    }
  }
  void postaction(MotionContext& ctx) override {
    apply(ctx, 1.0);
    if (spec_.release_position) ctx.state.pelvis.position = false;
  }

 private:
  double z0_ = 0, zg_ = 0;
  Eigen::Matrix3d r0_, rg_;
  Eigen::Vector2d xy0_, xyg_;
  bool orient_ = false;
};

// A contact group unloads (if it carried weight), travels (optionally lifted) and lands on its
// surface; then it is planted where it landed. A floor contact of the arc's target posture lands
// where the target's reference layout puts it (BehaviourState::landing, every point's x, y);
// otherwise the group's first point follows `shift` (or goes over the seat centre) and the others
// only go to the surface height (their x, y are free).
// Touch, then load (LandingOptions::measured; otherwise the contact takes weight over the last
// kLoadShare of its travel, by time): the travel's target reaches the surface `press` seconds
// before the motion ends and stays there; each point takes weight only once the pose accepted on
// the previous frame has it within `touch` of the surface, over `load_time` seconds from then, so
// the balance behaviour stays over the old support until the contact is really down.
class ContactMotion final : public Motion {
  static constexpr double kLoadShare = 0.1;  // LandingOptions::measured off

 public:
  using Motion::Motion;
  void preaction(MotionContext& ctx) override {
    const ContactGroup& g = ctx.body.contacts[spec_.group];
    start_.clear();
    for (const auto& p : g.points) start_.push_back(world_point(ctx.data, p.segment, p.local));
    down_since_.assign(g.points.size(), -1.0);
    ContactState& c = ctx.state.contacts[spec_.group];
    unload_ = (c.phase == ContactState::Phase::Planted) ? spec_.unload : 0.0;
    measured_ = ctx.state.landing_model.measured;
    const double press = measured_ && spec_.duration > 0 ? ctx.state.landing_model.press / spec_.duration : 0.0;
    travel_end_ = std::max(unload_, 1.0 - press);
    height_ = surface_height_of(ctx);
    lead_goal_ = start_[0].head<2>() + arc_vector(ctx.state.heading, spec_.shift);
    if (spec_.to_seat_centre)
      lead_goal_ = ctx.seat.top.head<2>() + Eigen::Rotation2Dd(ctx.seat.yaw) * spec_.shift;
    if (spec_.near_pelvis)
      lead_goal_ = ctx.data.world[0].translation().head<2>() + arc_vector(ctx.state.heading, spec_.shift);
    place_xy_ = spec_.has_shift || spec_.to_seat_centre;
    layout_.clear();
    if (spec_.surface == "floor" && !spec_.to_seat_centre &&
        static_cast<std::size_t>(spec_.group) < ctx.state.landing.size())
      layout_ = ctx.state.landing[static_cast<std::size_t>(spec_.group)];
    if (spec_.land_at.size() == g.points.size()) layout_ = spec_.land_at;
  }
  void apply(MotionContext& ctx, double u) override {
    ContactState& c = ctx.state.contacts[spec_.group];
    waiting_ = false;
    if (u < unload_ || (unload_ > 0.0 && c.phase == ContactState::Phase::Unloading)) {
      // Unloading, measured (follow_unload): the travel begins only once the COM is in.
      const Eigen::Vector2d com = ctx.data.com.head<2>();
      const double timed = Motion::ease(std::min(1.0, u / unload_));
      c.unload = spec_.follow_com ? follow_unload(ctx.body, ctx.state, spec_.group, timed, com) : timed;
      c.phase = ContactState::Phase::Unloading;
      if (u < unload_) return;
      waiting_ = spec_.follow_com && waited_ < ctx.state.landing_model.release_wait &&
                 !release_done(ctx.body, ctx.state, spec_.group, com);
      if (waiting_) {
        waited_ += ctx.dt;
        return;
      }
    }
    c.phase = ContactState::Phase::Moving;
    const double v = travel_end_ > unload_ ? std::min(1.0, (u - unload_) / (travel_end_ - unload_)) : 1.0;
    const double sv = Motion::ease(v);
    const ContactGroup& g = ctx.body.contacts[spec_.group];
    const LandingOptions& model = ctx.state.landing_model;
    const double t = u * spec_.duration;  // s since the motion started
    c.surface_z = height_;
    c.planted.clear();
    for (const auto& p : g.points) c.planted.push_back(world_point(ctx.data, p.segment, p.local));
    c.point_load.assign(g.points.size(), 0.0);
    c.load = 0.0;
    c.descending = v >= 0.5;
    if (!measured_) {
      // By time: over the last kLoadShare of the travel the contact takes weight gradually.
      c.point_load.clear();
      c.load = v > 1.0 - kLoadShare ? Motion::ease((v - (1.0 - kLoadShare)) / kLoadShare) : 0.0;
    }
    for (std::size_t i = 0; measured_ && i < g.points.size(); ++i) {
      // Measured: where the accepted pose of the previous frame has this point.
      // Counted only once it is coming down (the second half of the travel: a contact that slides
      // or lifts off its surface at the start carries nothing).
      const Eigen::Vector3d& now = c.planted[i];
      if (v < 0.5 || now.z() - height_ > model.touch) {
        down_since_[i] = -1.0;  // up (again): carries nothing
        continue;
      }
      if (down_since_[i] < 0) down_since_[i] = t;
      const double share = model.load_time > 0 ? (t - down_since_[i] + 1e-9) / model.load_time : 1.0;
      c.point_load[i] = share > 0 ? std::max(1e-3, Motion::ease(share)) : 1e-3;
      c.load = std::max(c.load, c.point_load[i]);
    }
    for (std::size_t i = 0; i < g.points.size(); ++i) {
      const double z = start_[i].z() + sv * (height_ - start_[i].z()) + spec_.lift * std::sin(M_PI * v);
      IkConstraint k;
      k.name = g.name + " " + spec_.name;
      k.point = g.points[i];
      k.priority = kPriorityGoals;
      if (!layout_.empty()) {
        k.type = IkConstraint::Type::PointToPoint;
        const Eigen::Vector2d xy = start_[i].head<2>() + sv * (layout_[i].head<2>() - start_[i].head<2>());
        k.target = Eigen::Vector3d(xy.x(), xy.y(), z);
      } else if (i == 0 && place_xy_) {
        k.type = IkConstraint::Type::PointToPoint;
        Eigen::Vector2d xy = start_[0].head<2>() + sv * (lead_goal_ - start_[0].head<2>());
        k.target = Eigen::Vector3d(xy.x(), xy.y(), z);
      } else {
        k.type = IkConstraint::Type::PointToPlane;
        k.target = Eigen::Vector3d(0, 0, z);
        k.normal = Eigen::Vector3d::UnitZ();
      }
      ctx.state.goals.push_back(std::move(k));
      if (measured_ && v >= 1.0 && model.press_weight > 0.0) {
        IkConstraint p;
        p.name = g.name + " pressed down";
        p.point = g.points[i];
        p.priority = kPriorityGoals;
        p.type = IkConstraint::Type::PointToPlane;
        p.target = Eigen::Vector3d(0, 0, height_);
        p.normal = Eigen::Vector3d::UnitZ();
        p.weight = model.press_weight;
        if (model.press_ramp && travel_end_ < 1.0) {
          // Ramped in, not switched on at a support's weight (a point still a few cm up, or a
          // heel free to swing about the toes, was yanked down in one frame): from a goal's
          // weight to press_weight over the press interval, geometrically, eased.
          const double s = Motion::ease((u - travel_end_) / (1.0 - travel_end_));
          p.weight = kWeightGoal * std::pow(std::max(model.press_weight, kWeightGoal) / kWeightGoal, s);
        }
        ctx.state.goals.push_back(std::move(p));
      }
    }
  }
  bool waiting() const override { return waiting_; }
  void postaction(MotionContext& ctx) override {
    // Planted where it is, on its surface.
    ContactState& c = ctx.state.contacts[spec_.group];
    const ContactGroup& g = ctx.body.contacts[spec_.group];
    c.phase = ContactState::Phase::Planted;
    c.unload = 0.0;
    c.load = 0.0;
    c.point_load.clear();
    c.descending = false;
    c.surface = spec_.surface;
    c.surface_z = height_;
    c.planted.clear();
    for (const auto& p : g.points) {
      Eigen::Vector3d w = world_point(ctx.data, p.segment, p.local);
      w.z() = height_;
      c.planted.push_back(w);
    }
  }
 private:
  double surface_height_of(const MotionContext& ctx) const {
    return spec_.surface == "seat" ? ctx.seat.top.z() : 0.0;
  }
  std::vector<Eigen::Vector3d> start_, layout_;
  std::vector<double> down_since_;  // per point: motion time (s) it was first measured down, -1: up
  Eigen::Vector2d lead_goal_ = Eigen::Vector2d::Zero();
  bool place_xy_ = false;
  double unload_ = 0.0, travel_end_ = 1.0, height_ = 0.0;
  bool measured_ = false;
  bool waiting_ = false;
  double waited_ = 0.0;  // s its unloading waited for the COM
};

// A contact unloads over the motion, then lets go.
class ReleaseMotion final : public Motion {
 public:
  using Motion::Motion;
  void preaction(MotionContext& ctx) override {
    was_planted_ = ctx.state.contacts[spec_.group].phase == ContactState::Phase::Planted;
  }
  void apply(MotionContext& ctx, double u) override {
    waiting_ = false;
    if (!was_planted_) return;
    ContactState& c = ctx.state.contacts[spec_.group];
    const Eigen::Vector2d com = ctx.data.com.head<2>();
    c.unload = spec_.follow_com ? follow_unload(ctx.body, ctx.state, spec_.group, ease(u), com) : ease(u);
    c.phase = ContactState::Phase::Unloading;
    c.hold = spec_.fade_hold ? 1.0 - ease(u) : 1.0;
    if (spec_.follow_com && u >= 1.0 - 1e-9 && waited_ < ctx.state.landing_model.release_wait &&
        !release_done(ctx.body, ctx.state, spec_.group, com)) {
      waiting_ = true;
      waited_ += ctx.dt;
    }
  }
  bool waiting() const override { return waiting_; }
  void postaction(MotionContext& ctx) override {
    ContactState& c = ctx.state.contacts[spec_.group];
    c.phase = ContactState::Phase::Free;
    c.unload = 0.0;
    c.hold = 1.0;
    c.planted.clear();
  }

 private:
  bool was_planted_ = false;
  bool waiting_ = false;
  double waited_ = 0.0;  // s it waited at its end for the COM
};

// An arm's end effector to a point; afterwards hold it globally, relative to the pelvis, or release.
class ReachMotion final : public Motion {
 public:
  using Motion::Motion;
  void preaction(MotionContext& ctx) override {
    const ArmBinding& arm = ctx.body.arms[spec_.arm];
    if (spec_.effector == "lower arm")
      effector_ = BodyPoint::of_site(ctx.figure, arm.lower_arm);
    else if (spec_.effector == "attached object")
      effector_ = {ctx.figure.segment(arm.hand), spec_.object_offset};
    else
      effector_ = BodyPoint::of_site(ctx.figure, arm.palm);
    joints_ = JointSet::chain(spec_.joints == "to waist" ? arm.waist : arm.shoulder);
    start_ = world_point(ctx.data, effector_.segment, effector_.local);
    Eigen::Vector3d pelvis = ctx.data.world[0].translation();
    Eigen::Vector2d off = arc_vector(ctx.state.heading, spec_.point.head<2>());
    goal_ = Eigen::Vector3d(pelvis.x() + off.x(), pelvis.y() + off.y(), pelvis.z() + spec_.point.z());
    ctx.state.arms[spec_.arm].control = ArmBehaviour::Control::Release;  // the motion drives it now
  }
  void apply(MotionContext& ctx, double u) override {
    const double s = ease(u);
    IkConstraint k;
    k.type = IkConstraint::Type::PointToPoint;
    k.name = spec_.name;
    k.point = effector_;
    k.target = start_ + s * (goal_ - start_);
    k.joints = joints_;
    k.priority = kPriorityGoals;
    ctx.state.goals.push_back(std::move(k));
  }
  bool end_goals(std::span<IkConstraint> goals) const override {
    bool changed = false;
    for (IkConstraint& k : goals) {  // the one point goal apply() sets, at its end: the reach's goal
      changed = changed || k.target != goal_;
      k.target = goal_;
    }
    return changed;
  }
  void postaction(MotionContext& ctx) override {
    ArmBehaviour& b = ctx.state.arms[spec_.arm];
    b.effector = effector_;
    b.joints = joints_;
    if (spec_.control == "release") {
      b.control = ArmBehaviour::Control::Release;
    } else if (spec_.control == "hold global location") {
      b.control = ArmBehaviour::Control::HoldGlobal;
      b.target = goal_;
    } else {
      b.control = ArmBehaviour::Control::HoldRelative;
      b.reference = 0;
      b.target = ctx.data.world[0].inverse() * goal_;
    }
  }

 private:
  BodyPoint effector_;
  JointSet joints_;
  Eigen::Vector3d start_, goal_;
};

// Torso or head orientation relative to the heading.
class OrientMotion final : public Motion {
 public:
  using Motion::Motion;
  void preaction(MotionContext& ctx) override {
    const PartBinding& part = spec_.kind == MotionSpec::Kind::Torso ? ctx.body.torso : ctx.body.head;
    r0_ = ctx.data.world[ctx.figure.segment(part.segment)].linear();
    rg_ = heading_rotation(ctx.state.heading + spec_.yaw.value_or(0.0), spec_.roll.value_or(0.0), spec_.pitch.value_or(0.0));
  }
  void apply(MotionContext& ctx, double u) override {
    const double s = ease(u);
    OrientationBehaviour& b = spec_.kind == MotionSpec::Kind::Torso ? ctx.state.torso : ctx.state.head;
    b.active = true;
    b.rotation = slerp(r0_, rg_, s);
  }
  void postaction(MotionContext& ctx) override {
    apply(ctx, 1.0);
    if (spec_.release_after) (spec_.kind == MotionSpec::Kind::Torso ? ctx.state.torso : ctx.state.head).active = false;
  }

 private:
  Eigen::Matrix3d r0_, rg_;
};

class BalanceMotion final : public Motion {
 public:
  using Motion::Motion;
  void preaction(MotionContext& ctx) override {
    ctx.state.balance = spec_.balance;
    if (spec_.margin) ctx.state.balance_margin = *spec_.margin;
  }
  void apply(MotionContext&, double) override {}
  void postaction(MotionContext&) override {}
};

}  // namespace

std::unique_ptr<Motion> make_motion(const MotionSpec& spec) {
  switch (spec.kind) {
    case MotionSpec::Kind::Joint: return std::make_unique<JointMotion>(spec);
    case MotionSpec::Kind::Pelvis: return std::make_unique<PelvisMotion>(spec);
    case MotionSpec::Kind::Contact: return std::make_unique<ContactMotion>(spec);
    case MotionSpec::Kind::Release: return std::make_unique<ReleaseMotion>(spec);
    case MotionSpec::Kind::Reach: return std::make_unique<ReachMotion>(spec);
    case MotionSpec::Kind::Torso:
    case MotionSpec::Kind::Head: return std::make_unique<OrientMotion>(spec);
    case MotionSpec::Kind::Balance: return std::make_unique<BalanceMotion>(spec);
  }
  return nullptr;
}

}  // namespace posture
