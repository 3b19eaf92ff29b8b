#include "posture/avoidance_model.hpp"
#include "posture/kinematics_update.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace posture {

BodyProximity::BodyProximity(const Figure& figure, const Scene* scene, BodyProximityOptions options,
                             const std::vector<bool>* moving_segments, const Eigen::VectorXd* q_frozen)
    : figure_(&figure), scene_(scene), options_(std::move(options)), data_(figure) {
  const int nseg = figure.segment_count();
  if (moving_segments && static_cast<int>(moving_segments->size()) != nseg)
    throw std::invalid_argument("BodyProximity: moving_segments must have one flag per segment");
  auto moving = [&](int s) { return !moving_segments || (*moving_segments)[std::size_t(s)]; };

  // Scene without the ignored obstacles.
  if (scene) {
    effective_scene_.floor_height = scene->floor_height;
    effective_scene_.source = scene->source;
    for (const Obstacle& o : scene->obstacles)
      if (std::find(options_.ignore_obstacles.begin(), options_.ignore_obstacles.end(), o.name) ==
          options_.ignore_obstacles.end())
        effective_scene_.obstacles.push_back(o);
  } else {
    effective_scene_.floor_height.reset();
  }
  first_frozen_ = effective_scene_.obstacles.size();

  const Eigen::VectorXd q0 = q_frozen ? *q_frozen : figure.neutral();
  forward_kinematics(figure, data_, q0);
  world_shapes(figure, data_, world_);

  std::vector<Shape> shapes;
  std::vector<int> groups;
  for (std::size_t i = 0; i < world_.shapes.size(); ++i) {
    const int seg = world_.segment[i];
    if (moving(seg)) {
      shapes.push_back(world_.shapes[i]);
      groups.push_back(seg);
      shape_segment_.push_back(seg);
      shape_index_.push_back(static_cast<int>(i));
      shape_local_.push_back(world_.shape_in_segment[i]);
    } else if (options_.proximity.self_collision) {
      bool touches_moving = false;
      for (int m = 0; m < nseg && !touches_moving; ++m)
        if (moving(m) && figure.contact_allowed(seg, m)) touches_moving = true;
      if (touches_moving) continue;
      effective_scene_.obstacles.push_back({"body:" + figure.segments[std::size_t(seg)].name, world_.shapes[i]});
    }
  }
  use_scene_ = scene != nullptr || effective_scene_.obstacles.size() > first_frozen_;

  // Rigid groups: the nearest ancestor-or-self segment whose joint carries a moving DOF.
  std::vector<int> rigid(std::size_t(nseg), -1);
  if (moving_segments && !options_.moving_dofs.empty()) {
    std::vector<char> carries(std::size_t(nseg), 0);
    for (int k : options_.moving_dofs)
      if (k >= 0 && k < figure.dof_count()) carries[std::size_t(figure.dof_segment(k))] = 1;
    for (int s = 0; s < nseg; ++s) {
      const int parent = figure.segments[std::size_t(s)].parent;
      rigid[std::size_t(s)] = carries[std::size_t(s)] ? s : (parent >= 0 ? rigid[std::size_t(parent)] : -1);
    }
  }
  std::vector<std::pair<int, int>> excluded;
  for (int a = 0; a < nseg; ++a)
    for (int b = a + 1; b < nseg; ++b)
      if (moving(a) && moving(b) &&
          (figure.contact_allowed(a, b) || (rigid[std::size_t(a)] >= 0 && rigid[std::size_t(a)] == rigid[std::size_t(b)])))
        excluded.emplace_back(a, b);
  if (options_.distance == "sensor" && options_.exact_self_pairs && options_.proximity.self_collision) {
    ProximityOptions obstacles = options_.proximity;
    obstacles.self_collision = false;
    ProximityOptions self = options_.proximity;
    self.include_floor = false;
    self_model_ = make_proximity_model("analytic", options_.sensor_spacing, shapes, groups, excluded, self);
    model_ = make_proximity_model("sensor", options_.sensor_spacing, shapes, groups, std::move(excluded), obstacles);
  } else {
    model_ = make_proximity_model(options_.distance, options_.sensor_spacing, shapes, groups, std::move(excluded),
                                  options_.proximity);
  }
  model_shapes_ = shapes;
  jac_.resize(3, figure.dof_count());
  // effective_scene_ does not change from here on: its boxes are built once.
  if (use_scene_ && !options_.proximity.full_recompute) model_->set_static_scene(&effective_scene_);
}

BodyProximity::~BodyProximity() = default;

std::string BodyProximity::pair_name(const ProximityTerm& t) const {
  const std::string a = figure_->segments[std::size_t(shape_segment_[std::size_t(t.shape)])].name;
  switch (t.kind) {
    case ProximityTerm::Kind::Floor: return a + "|floor";
    case ProximityTerm::Kind::Part:
      return a + "|" + figure_->segments[std::size_t(shape_segment_[std::size_t(t.other)])].name;
    case ProximityTerm::Kind::Obstacle:
      if (t.other >= 0 && std::size_t(t.other) < effective_scene_.obstacles.size())
        return a + "|" + effective_scene_.obstacles[std::size_t(t.other)].name;
      return a + "|?";
  }
  return a;
}

void BodyProximity::place(const Eigen::VectorXd& q) {
  if (options_.proximity.full_recompute) {  // the reference: the whole figure, every shape copied
    forward_kinematics(*figure_, data_, q);
    world_shapes(*figure_, data_, world_);
    for (std::size_t i = 0; i < shape_index_.size(); ++i) model_shapes_[i] = world_.shapes[std::size_t(shape_index_[i])];
  } else {  // the segments that moved, then the measured shapes' poses as world_shapes computes them
    update_kinematics(*figure_, data_, q, moved_);
    for (std::size_t i = 0; i < shape_index_.size(); ++i) {
      const int seg = shape_segment_[i];
      model_shapes_[i].pose = data_.world[std::size_t(seg)] * figure_->segments[std::size_t(seg)].shapes[std::size_t(shape_local_[i])].pose;
    }
  }
}

BodyCheck BodyProximity::check(const Eigen::VectorXd& q, double need) {
  if (self_model_ || !options_.obstacle_margins.empty() || !model_->can_check()) {
    const BodyEvaluation e = run(q);
    BodyCheck c{e.free, 0.0};
    if (e.free) {
      c.lower_bound = std::min(e.clearance, options_.proximity.horizon);
      for (const ProximityTerm& t : report_->terms) c.lower_bound = std::min(c.lower_bound, t.distance);
    }
    return c;
  }
  place(q);
  ProximityCheckRequest request;
  request.collision_depth = options_.penetration_tolerance;
  request.need = need;
  request.tolerance = options_.check_tolerance;
  request.stop_above = options_.check_stop_above;
  const ProximityCheck c = model_->check(model_shapes_, use_scene_ ? &effective_scene_ : nullptr, request);
  ++evaluations_;
  return {c.free, c.lower_bound, c.narrow_phase_calls, c.stopped_calls};
}

BodyEvaluation BodyProximity::run(const Eigen::VectorXd& q, double within) {
  place(q);
  // Pairs farther apart than `within` are measured only where leaving them out changes nothing
  // but the distances above it (analytic, no margins or touches): see evaluate(..., within).
  if (self_model_ || !options_.obstacle_margins.empty() || !model_->can_check()) within = std::numeric_limits<double>::infinity();
  within = std::max({within, options_.proximity.pair_margin, options_.near_within});
  const bool nearer = within < options_.proximity.horizon;
  report_ = nearer ? &model_->evaluate(model_shapes_, use_scene_ ? &effective_scene_ : nullptr, within)
                   : &model_->evaluate(model_shapes_, use_scene_ ? &effective_scene_ : nullptr);
  if (self_model_) {
    const ProximityReport& self = self_model_->evaluate(model_shapes_, nullptr);
    merged_ = *report_;
    merged_.potential += self.potential;
    merged_.min_distance = std::min(merged_.min_distance, self.min_distance);
    for (std::size_t i = 0; i < merged_.shape_potential.size() && i < self.shape_potential.size(); ++i)
      merged_.shape_potential[i] += self.shape_potential[i];
    for (std::size_t i = 0; i < merged_.shape_min_distance.size() && i < self.shape_min_distance.size(); ++i)
      merged_.shape_min_distance[i] = std::min(merged_.shape_min_distance[i], self.shape_min_distance[i]);
    merged_.forces.insert(merged_.forces.end(), self.forces.begin(), self.forces.end());
    merged_.terms.insert(merged_.terms.end(), self.terms.begin(), self.terms.end());
    merged_.narrow_phase_calls += self.narrow_phase_calls;
    report_ = &merged_;
  }
  ++evaluations_;

  BodyEvaluation e;
  e.potential = report_->potential;
  extra_forces_.clear();
  if (options_.penetration_weight > 0)
    for (const ProximityTerm& t : report_->terms) {
      if (t.kind != ProximityTerm::Kind::Obstacle || !(t.distance < 0)) continue;
      const Eigen::Vector3d sep = t.other_point - t.point;
      const double len = sep.norm();
      e.potential += options_.penetration_weight * t.distance * t.distance;
      if (len > 1e-12)
        extra_forces_.push_back({t.shape, t.point, (2.0 * options_.penetration_weight * -t.distance / len) * sep});
    }
  e.clearance = nearer ? within : options_.proximity.horizon;
  double floor_min = std::numeric_limits<double>::infinity();
  const ProximityTerm* closest = nullptr;
  for (const ProximityTerm& t : report_->terms) {
    if (t.kind == ProximityTerm::Kind::Floor) {
      floor_min = std::min(floor_min, t.distance);
      continue;
    }
    if (t.distance < e.clearance) {
      e.clearance = t.distance;
      closest = &t;
    }
  }
  if (closest) e.closest_pair = pair_name(*closest);
  if (options_.near_within > 0)
    for (const ProximityTerm& t : report_->terms) {
      if (t.kind == ProximityTerm::Kind::Floor || !(t.distance < options_.near_within)) continue;
      auto part = [&](int shape) {
        const int seg = shape_segment_[std::size_t(shape)];
        return NearPart{seg, data_.world[std::size_t(seg)], model_shapes_[std::size_t(shape)]};
      };
      NearPair p{t.kind, t.distance, t.point, t.other_point, part(t.shape), {}};
      if (t.kind == ProximityTerm::Kind::Part) p.other = part(t.other);
      else p.obstacle = t.other;
      e.near.push_back(std::move(p));
    }
  bool margins_kept = true;  // obstacle_margins
  for (const ProximityTerm& t : report_->terms) {
    if (t.kind != ProximityTerm::Kind::Obstacle || options_.obstacle_margins.empty()) continue;
    const std::size_t seg = std::size_t(shape_segment_[std::size_t(t.shape)]);
    if (seg < options_.obstacle_margins.size() && t.distance < options_.obstacle_margins[seg] - options_.penetration_tolerance)
      margins_kept = false;
  }
  e.free = e.clearance >= -options_.penetration_tolerance && floor_min >= -options_.penetration_tolerance && margins_kept;
  return e;
}

void BodyProximity::set_allowed_touches(std::vector<AllowedTouch> touches) {
  touches_ = std::move(touches);
  std::vector<ObstacleAllowance> allowances;
  for (const AllowedTouch& a : touches_)
    for (std::size_t j = 0; j < first_frozen_; ++j) {
      if (effective_scene_.obstacles[j].name != a.obstacle) continue;
      auto same = std::find_if(allowances.begin(), allowances.end(), [&](const ObstacleAllowance& x) {
        return x.group == a.segment && x.obstacle == int(j);
      });
      if (same == allowances.end())
        allowances.push_back({a.segment, int(j), a.depth});
      else
        same->depth = std::max(same->depth, a.depth);  // the same touch listed twice: the larger allowance
    }
  model_->set_allowances(std::move(allowances));
}

BodyEvaluation BodyProximity::evaluate(const Eigen::VectorXd& q) { return run(q); }

BodyEvaluation BodyProximity::evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& gradient,
                                       const std::vector<bool>* mask) {
  return evaluate(q, gradient, mask, std::numeric_limits<double>::infinity());
}

BodyEvaluation BodyProximity::evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& gradient, const std::vector<bool>* mask,
                                       double within) {
  BodyEvaluation e = run(q, within);
  const int n = figure_->dof_count();
  gradient.setZero(n);
  auto add = [&](const ProximityForce& f) {
    if (f.force.squaredNorm() == 0.0) return;
    const int seg = shape_segment_[std::size_t(f.shape)];
    const Eigen::Vector3d local = data_.world[std::size_t(seg)].inverse() * f.point;
    point_jacobian(*figure_, data_, seg, local, jac_);
    gradient.noalias() -= jac_.transpose() * f.force;
  };
  for (const ProximityForce& f : report_->forces) add(f);
  for (const ProximityForce& f : extra_forces_) add(f);
  if (mask)
    for (int i = 0; i < n; ++i)
      if (!(*mask)[std::size_t(i)]) gradient[i] = 0.0;
  return e;
}

std::vector<bool> moving_segments(const Figure& figure, const std::vector<int>& dofs) {
  std::vector<bool> moving(std::size_t(figure.segment_count()), false);
  for (int d : dofs) moving[std::size_t(figure.dof_segment(d))] = true;
  for (int s = 0; s < figure.segment_count(); ++s)  // parents come first: descendants inherit
    if (figure.segments[std::size_t(s)].parent >= 0 && moving[std::size_t(figure.segments[std::size_t(s)].parent)])
      moving[std::size_t(s)] = true;
  return moving;
}

}  // namespace posture
