#include "posture/proximity.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "posture/body_potential.hpp"
#include "posture/distance.hpp"
#include "posture/potential.hpp"
#include "mesh_bvh.hpp"

namespace posture {

namespace {
const Eigen::Vector3d& force_point(const ProximityTerm& t) {
  return t.potential_point.allFinite() ? t.potential_point : t.point;
}
// A pair certified farther apart than the horizon by this much more (m; far above the solvers'
// 1e-9 and the boxes' rounding) is beyond the horizon whatever its measure: it is not measured in
// full (DistanceRequest::stop_above, mesh_apart) and, like every measured pair beyond the horizon
// (ProximityModel::evaluate), gives no term.
constexpr double kBeyondSlack = 1e-6;

// Whether `s` is certified farther than `above` from the mesh obstacle `m`: no triangle's box of the
// mesh's BVH comes within `above` of s's box (in the mesh's frame), so no point of the surface
// does, and the box, wholly on one side of the surface, is outside it (its centre is not inside).
bool mesh_apart(const Shape& s, const Shape& m, double above) {
  const detail::MeshBvh& bvh = detail::mesh_bvh(std::get<Mesh>(m.geometry).mesh);
  const Aabb box = world_aabb(Shape{s.geometry, m.pose.inverse() * s.pose});
  const auto& nodes = bvh.nodes();
  if (nodes.empty() || !box.min.allFinite() || !box.max.allFinite()) return false;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const detail::MeshBvh::Node& n = nodes[std::size_t(stack[--top])];
    if (!(n.box.distance(box) > above)) {
      if (n.left >= 0) {
        if (top + 2 > 128) return false;  // deeper than any median-split tree here: not certified
        stack[top++] = n.left;
        stack[top++] = n.right;
        continue;
      }
      for (int k = n.first; k < n.first + n.count; ++k) {
        const int t = bvh.order()[std::size_t(k)];
        Aabb tri;
        for (int v = 0; v < 3; ++v) tri.extend(bvh.vertex(t, v));
        if (!(tri.distance(box) > above)) return false;
      }
    }
  }
  return !bvh.closed() || !bvh.inside(box.center());
}

// The world boxes of a scene's obstacles, in its order.
void obstacle_boxes(const Scene& scene, std::vector<Aabb>& out) {
  out.resize(scene.obstacles.size());
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = world_aabb(scene.obstacles[j].shape);
}

}  // namespace

ProximityModel::ProximityModel(std::vector<Shape> shapes, std::vector<int> groups,
                               std::vector<std::pair<int, int>> excluded, ProximityOptions options)
    : shapes_(std::move(shapes)), groups_(std::move(groups)), options_(options) {
  if (groups_.size() != shapes_.size()) throw std::invalid_argument("ProximityModel: one group per shape");
  for (auto [a, b] : excluded) excluded_.emplace_back(std::min(a, b), std::max(a, b));
  std::sort(excluded_.begin(), excluded_.end());
  const std::size_t n = shapes_.size();
  if (n <= 1024) {
    skip_.assign(n * n, 0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) skip_[i * n + j] = excluded_pair(int(i), int(j)) ? 1 : 0;
  }
}

void ProximityModel::set_static_scene(const Scene* scene) {
  static_scene_ = scene;
  std::vector<Aabb> boxes;
  if (scene) obstacle_boxes(*scene, boxes);
  static_boxes_ = StaticBoxes(std::move(boxes), options_.horizon);
}

ProximityModel::~ProximityModel() = default;

bool ProximityModel::excluded_pair(int s, int t) const {
  const int a = groups_[std::size_t(s)], b = groups_[std::size_t(t)];
  if (a == b) return true;
  return std::binary_search(excluded_.begin(), excluded_.end(), std::make_pair(std::min(a, b), std::max(a, b)));
}

double find_allowance(const std::vector<ObstacleAllowance>& list, int group, int obstacle) {
  for (const ObstacleAllowance& a : list)
    if (a.group == group && a.obstacle == obstacle) return std::max(a.depth, 0.0);
  return -1.0;
}

bool ProximityModel::allowed_obstacle_term(int s, const Shape& world_s, const Shape& obstacle, double allowance,
                                           ProximityTerm& term, Eigen::Vector3d& gradient) {
  DistanceRequest req;
  req.mesh_depth = options_.mesh_depth;  // as the analytic model asks: the same verdicts
  req.depth_allowance = allowance;
  if (is_within_allowance(distance(world_s, obstacle, req), allowance)) return true;
  obstacle_term(s, world_s, obstacle, term, gradient);
  return false;
}

const ProximityReport& ProximityModel::evaluate(const std::vector<Shape>& world, const Scene* scene) {
  return evaluate(world, scene, std::numeric_limits<double>::infinity());
}

const ProximityReport& ProximityModel::evaluate(const std::vector<Shape>& world, const Scene* scene, double within) {
  if (world.size() != shapes_.size()) throw std::invalid_argument("ProximityModel::evaluate: wrong number of shapes");
  ProximityReport& r = report_;
  const double horizon = options_.horizon;
  const bool nearer = within < horizon;  // skip the broad phase's pairs farther apart than `within`
  const double cap = nearer ? within : horizon;
  r.potential = 0.0;
  r.min_distance = cap;
  r.shape_potential.assign(world.size(), 0.0);
  r.shape_min_distance.assign(world.size(), cap);
  r.forces.clear();
  r.terms.clear();
  r.narrow_phase_calls = 0;
  prepare(world);
  boxes_.resize(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) boxes_[i] = world_aabb(world[i]);

  auto record = [&](ProximityTerm& term) {
    r.terms.push_back(term);
    r.min_distance = std::min(r.min_distance, term.distance);
    r.shape_min_distance[std::size_t(term.shape)] = std::min(r.shape_min_distance[std::size_t(term.shape)], term.distance);
    r.potential += term.potential;
  };
  // Analytic obstacle terms and all part terms of a pair measured beyond the horizon are dropped:
  // their distance lowers no minimum (capped at the horizon) and they carry no potential, so the
  // pairs certified beyond it need not be measured in full (kBeyondSlack).
  const bool drop_far_obstacles = method() == "analytic";
  Eigen::Vector3d vec;
  if (scene) {
    const bool prepared = scene == static_scene_ && !options_.full_recompute;
    if (!prepared) obstacle_boxes(*scene, obstacle_boxes_);
    const std::vector<Aabb>& scene_boxes = prepared ? static_boxes_.boxes() : obstacle_boxes_;
    for (auto [i, j] : prepared ? sap_.cross_pairs(boxes_, static_boxes_) : sap_.cross_pairs(boxes_, obstacle_boxes_, horizon)) {
      if (nearer && boxes_[std::size_t(i)].distance(scene_boxes[std::size_t(j)]) > within) continue;
      ProximityTerm term;
      term.kind = ProximityTerm::Kind::Obstacle;
      term.shape = i;
      term.other = j;
      vec.setZero();
      const Shape& obstacle = scene->obstacles[std::size_t(j)].shape;
      const double allowed = allowances_.empty() ? -1.0 : find_allowance(allowances_, groups_[std::size_t(i)], j);
      ++r.narrow_phase_calls;
      if (allowed >= 0) {
        if (allowed_obstacle_term(i, world[std::size_t(i)], obstacle, allowed, term, vec)) continue;
      } else {
        obstacle_term(i, world[std::size_t(i)], obstacle, term, vec);
      }
      if (drop_far_obstacles && term.distance > horizon) continue;
      r.shape_potential[std::size_t(i)] += term.potential;
      if (term.potential > 0) r.forces.push_back({i, force_point(term), -vec});
      record(term);
    }
    if (options_.include_floor && scene->floor_height) {
      for (std::size_t i = 0; i < world.size(); ++i) {
        if (boxes_[i].min.z() - *scene->floor_height > cap) continue;
        ProximityTerm term;
        term.kind = ProximityTerm::Kind::Floor;
        term.shape = int(i);
        vec.setZero();
        floor_term(int(i), world[i], *scene->floor_height, term, vec);
        r.shape_potential[i] += term.potential;
        if (term.potential > 0) r.forces.push_back({int(i), force_point(term), -vec});
        record(term);
      }
    }
  }
  if (options_.self_collision) {
    const bool dense = !skip_.empty() && !options_.full_recompute;
    const auto pairs = sap_.self_pairs(boxes_, horizon, dense ? &skip_ : nullptr);  // copy: part_term may not reuse sap_, but be safe
    for (auto [i, j] : pairs) {
      if (!dense && excluded_pair(i, j)) continue;
      if (nearer && boxes_[std::size_t(i)].distance(boxes_[std::size_t(j)]) > within) continue;
      ProximityTerm term;
      term.kind = ProximityTerm::Kind::Part;
      term.shape = i;
      term.other = j;
      vec = Eigen::Vector3d::UnitX();
      part_term(i, world[std::size_t(i)], j, world[std::size_t(j)], term, vec);
      ++r.narrow_phase_calls;
      if (term.distance > horizon) continue;
      const double m = options_.pair_margin;
      term.potential = distance_potential(term.distance, m);
      if (term.potential > 0) {
        const double f = 2.0 * (m - term.distance);  // -dP/dd
        r.forces.push_back({i, term.point, -f * vec});
        r.forces.push_back({j, term.other_point, f * vec});
        r.shape_potential[std::size_t(i)] += 0.5 * term.potential;
        r.shape_potential[std::size_t(j)] += 0.5 * term.potential;
      }
      r.shape_min_distance[std::size_t(j)] = std::min(r.shape_min_distance[std::size_t(j)], term.distance);
      record(term);
    }
  }
  return r;
}

bool ProximityModel::can_check() const {
  return allowances_.empty() && !options_.full_recompute && method() == "analytic";
}

ProximityCheck ProximityModel::check(const std::vector<Shape>& world, const Scene* scene, const ProximityCheckRequest& q) {
  if (world.size() != shapes_.size()) throw std::invalid_argument("ProximityModel::check: wrong number of shapes");
  ProximityCheck out;
  const double horizon = options_.horizon;
  const double need = std::min(std::max(q.need, 0.0), horizon);
  // A loose answer r is within tolerance of the exact distance; evaluate()'s own answer is within
  // 1e-9 of it (1e-5 for overlapping pairs of axial shapes, docs/geometry.md): outside this band
  // around -collision_depth the verdict is evaluate()'s.
  const double band = q.tolerance + 2e-5;
  double lower = need;
  boxes_.resize(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) boxes_[i] = world_aabb(world[i]);
  DistanceRequest exact, plain;  // as obstacle_term and part_term measure
  exact.mesh_depth = options_.mesh_depth;
  DistanceRequest loose = exact, loose_plain = plain;
  loose.tolerance = loose_plain.tolerance = q.tolerance;
  // A pair certified farther apart than need + 2 tolerance (and than -collision_depth + band +
  // tolerance, for a negative depth) is free and leaves `lower` where it is: its loose answer r
  // would lie within tolerance of its exact distance, so r - tolerance > need and r - band >
  // -collision_depth. Such a pair's measure stops there (DistanceRequest::stop_above; its distance
  // then a certified lower bound above the bound), the verdict and `lower` the same as measured
  // in full.
  if (q.stop_above)
    loose.stop_above = loose_plain.stop_above = std::max(need + 2.0 * q.tolerance, -q.collision_depth + band + q.tolerance);
  // One pair's distance: false when it collides (the check ends there).
  auto pair = [&](const Shape& a, const Shape& b, const DistanceRequest& as_loose, const DistanceRequest& as_evaluated) {
    ++out.narrow_phase_calls;
    const DistanceResult loose_result = distance(a, b, as_loose);
    if (loose_result.stopped_above) {
      ++out.stopped_calls;
      return true;
    }
    const double r = loose_result.distance;
    if (r - band >= -q.collision_depth) {
      lower = std::min(lower, r - q.tolerance);
      return true;
    }
    if (r + band < -q.collision_depth) return false;
    ++out.narrow_phase_calls;
    ++out.repeated_calls;
    const double e = distance(a, b, as_evaluated).distance;  // the value evaluate() compares
    lower = std::min(lower, e);
    return e >= -q.collision_depth;
  };
  auto collided = [&] {
    out.free = false;
    out.lower_bound = 0.0;
    return out;
  };
  if (scene) {
    const bool prepared = scene == static_scene_;
    if (!prepared) obstacle_boxes(*scene, obstacle_boxes_);
    // The pairs whose boxes are within `need` (any order: the verdict and the bound do not depend on it).
    for (auto [i, j] : prepared ? sap_.cross_pairs(boxes_, static_boxes_, need) : sap_.cross_pairs(boxes_, obstacle_boxes_, need)) {
      if (!pair(world[std::size_t(i)], scene->obstacles[std::size_t(j)].shape, loose, exact)) return collided();
    }
    if (options_.include_floor && scene->floor_height) {
      for (std::size_t i = 0; i < world.size(); ++i) {
        if (boxes_[i].min.z() - *scene->floor_height > need) continue;
        const double d = floor_distance(world[i], *scene->floor_height).distance;  // exact
        if (d < -q.collision_depth) return collided();
        lower = std::min(lower, d);
      }
    }
  }
  if (options_.self_collision) {
    const bool dense = !skip_.empty();
    const auto& pairs = sap_.self_pairs(boxes_, need, dense ? &skip_ : nullptr);
    for (auto [i, j] : pairs) {
      if (!dense && excluded_pair(i, j)) continue;
      if (!pair(world[std::size_t(i)], world[std::size_t(j)], loose_plain, plain)) return collided();
    }
  }
  out.lower_bound = lower;
  return out;
}

// ---- analytic -------------------------------------------------------------------------------

AnalyticProximity::AnalyticProximity(std::vector<Shape> shapes, std::vector<int> groups,
                                     std::vector<std::pair<int, int>> excluded, ProximityOptions options)
    : ProximityModel(std::move(shapes), std::move(groups), std::move(excluded), options) {}

void AnalyticProximity::obstacle_term(int, const Shape& ws, const Shape& obstacle, ProximityTerm& term,
                                      Eigen::Vector3d& gradient) {
  DistanceRequest req;
  req.mesh_depth = options_.mesh_depth;
  if (!options_.full_recompute) {  // beyond the horizon: no term (evaluate), so not measured in full
    const double beyond = options_.horizon + kBeyondSlack;
    if (std::holds_alternative<Mesh>(obstacle.geometry)) {
      if (mesh_apart(ws, obstacle, beyond)) {
        term.distance = beyond;  // a lower bound; the pair gives no term
        return;
      }
    } else {
      req.stop_above = beyond;  // stopped: distance > beyond, potential 0 (fill_obstacle_term)
    }
  }
  fill_obstacle_term(ws, obstacle, distance(ws, obstacle, req), term, gradient);
}

bool AnalyticProximity::allowed_obstacle_term(int, const Shape& ws, const Shape& obstacle, double allowance,
                                              ProximityTerm& term, Eigen::Vector3d& gradient) {
  DistanceRequest req;
  req.mesh_depth = options_.mesh_depth;
  req.depth_allowance = allowance;
  const DistanceResult d = distance(ws, obstacle, req);
  if (is_within_allowance(d, allowance)) return true;
  fill_obstacle_term(ws, obstacle, d, term, gradient);
  return false;
}

void AnalyticProximity::fill_obstacle_term(const Shape& ws, const Shape& obstacle, const DistanceResult& d,
                                           ProximityTerm& term, Eigen::Vector3d& gradient) const {
  term.distance = d.distance;
  term.point = d.point_a;
  term.other_point = d.point_b;
  if (d.distance >= 0) return;
  PotentialValue p;
  term.potential_point = d.point_a;
  if (std::holds_alternative<Mesh>(obstacle.geometry) || !options_.exact_body_potential) {
    // Meshes with mesh_depth: d.point_a is the deepest point, P = depth² there (the maximum);
    // without: the shape lies wholly inside and the witness is its nearest point to the surface.
    // Other obstacles without exact_body_potential: P at the penetration witness.
    p = point_potential(obstacle, d.point_a);
  } else {
    const BodyPotential bp = body_potential(ws, obstacle);
    p.value = bp.value;
    p.gradient = bp.gradient;
    term.potential_point = bp.point;
  }
  if (p.value > 0) {
    term.potential = p.value;
    gradient = p.gradient;
  } else {
    term.potential_point = d.point_a;  // witness on a discontinuity of P (flat contact, end cap): depth² fallback
    const double depth = -d.distance;
    term.potential = depth * depth;
    gradient = 2.0 * depth * d.normal;
  }
}

void AnalyticProximity::floor_term(int, const Shape& ws, double h, ProximityTerm& term, Eigen::Vector3d& gradient) {
  const DistanceResult d = floor_distance(ws, h);
  term.distance = d.distance;
  term.point = d.point_a;
  term.other_point = d.point_b;
  if (d.distance < 0) {
    term.potential = d.distance * d.distance;
    gradient = Eigen::Vector3d(0, 0, 2.0 * d.distance);
  }
}

void AnalyticProximity::part_term(int, const Shape& ws, int, const Shape& wt, ProximityTerm& term,
                                  Eigen::Vector3d& normal) {
  DistanceRequest req;
  if (!options_.full_recompute) req.stop_above = options_.horizon + kBeyondSlack;  // beyond: no term (evaluate)
  const DistanceResult d = distance(ws, wt, req);
  term.distance = d.distance;
  term.point = d.point_a;
  term.other_point = d.point_b;
  normal = d.normal;
}

// ---- sensors --------------------------------------------------------------------------------

SensorProximity::SensorProximity(std::vector<Shape> shapes, std::vector<int> groups,
                                 std::vector<std::pair<int, int>> excluded, double spacing, ProximityOptions options)
    : ProximityModel(std::move(shapes), std::move(groups), std::move(excluded), options), spacing_(spacing) {
  if (!(spacing > 0)) throw std::invalid_argument("sensor spacing must be > 0");
  for (const auto& s : shapes_) sensors_.push_back(place_sensors(s.geometry, spacing));
  world_points_.resize(shapes_.size());
  trees_.resize(shapes_.size());
  tree_built_.assign(shapes_.size(), 0);
}

SensorProximity::~SensorProximity() = default;

std::size_t SensorProximity::sensor_count() const {
  std::size_t n = 0;
  for (const auto& s : sensors_) n += s.points.size();
  return n;
}

void SensorProximity::prepare(const std::vector<Shape>& world) {
  // The kd-trees are over each shape's sensors in its own frame: built once, queried with points
  // moved into that frame, so nothing is rebuilt per frame.
  for (std::size_t i = 0; i < world.size(); ++i) transform_points(sensors_[i], world[i].pose, world_points_[i]);
}

void SensorProximity::obstacle_term(int s, const Shape&, const Shape& obstacle, ProximityTerm& term,
                                    Eigen::Vector3d& gradient) {
  double best_p = 0.0, best_d = 1e300;
  const Aabb box = world_aabb(obstacle);
  // The last sensors measured (a ring): a signed distance is 1-Lipschitz, d(p) >= d_k - |p - p_k|,
  // so a sensor whose bound is above both best_d and 0 by kLipschitzSlack (far above the point
  // queries' rounding, ~1e-15 m) can be neither nearer than best_d nor inside: it would change
  // nothing below, and is not measured, as the box bound leaves sensors unmeasured.
  constexpr int kAnchors = 8;
  constexpr double kLipschitzSlack = 1e-6;  // m
  Eigen::Vector3d anchor_p[kAnchors];
  double anchor_d[kAnchors];
  int anchors = 0, next_anchor = 0;
  for (const auto& p : world_points_[std::size_t(s)]) {
    // Outside the obstacle's box by more than the best distance: neither closer nor inside.
    const double lb = (box.min - p).cwiseMax(p - box.max).cwiseMax(0.0).norm();
    if (lb > 0.0 && lb >= best_d) continue;
    const double floor = std::max(best_d, 0.0) + kLipschitzSlack;  // a bound at least this skips p
    bool skip = false;
    for (int k = 0; k < anchors && !skip; ++k) {
      const double room = anchor_d[k] - floor;
      skip = room > 0.0 && (p - anchor_p[k]).squaredNorm() <= room * room;
    }
    if (skip) continue;
    Eigen::Vector3d q;
    const double d = point_distance(obstacle, p, &q);
    anchor_p[next_anchor] = p;
    anchor_d[next_anchor] = d;
    next_anchor = (next_anchor + 1) % kAnchors;
    anchors = std::min(anchors + 1, kAnchors);
    if (d < best_d) {
      best_d = d;
      if (best_p == 0.0) {
        term.point = p;
        term.other_point = q;
      }
    }
    if (d < 0) {
      const PotentialValue pv = point_potential(obstacle, p);
      if (pv.value > best_p) {
        best_p = pv.value;
        gradient = pv.gradient;
        term.point = p;
        term.other_point = q;
      }
    }
  }
  term.distance = best_d;
  term.potential = best_p;
}

void SensorProximity::floor_term(int s, const Shape&, double h, ProximityTerm& term, Eigen::Vector3d& gradient) {
  const auto& pts = world_points_[std::size_t(s)];
  std::size_t k = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (pts[i].z() < pts[k].z()) k = i;
  term.point = pts[k];
  term.other_point = Eigen::Vector3d(pts[k].x(), pts[k].y(), h);
  term.distance = pts[k].z() - h;
  if (term.distance < 0) {
    term.potential = term.distance * term.distance;
    gradient = Eigen::Vector3d(0, 0, 2.0 * term.distance);
  }
}

void SensorProximity::part_term(int s, const Shape& ws, int t, const Shape& wt, ProximityTerm& term, Eigen::Vector3d& normal) {
  // Tree over the larger set, query the smaller one.
  const bool swap = world_points_[std::size_t(s)].size() > world_points_[std::size_t(t)].size();
  const int q = swap ? t : s, tr = swap ? s : t;
  // Query points farther from the other shape's box than the best so far cannot improve it.
  const Shape& tree_shape = tr == t ? wt : ws;
  const Aabb box = world_aabb(tree_shape);
  const Eigen::Matrix3d Rt = tree_shape.pose.linear().transpose();
  const Eigen::Vector3d origin = tree_shape.pose.translation();
  int iq = -1, it = -1;
  double best = std::numeric_limits<double>::infinity();
  const auto& qp = world_points_[std::size_t(q)];
  for (std::size_t k = 0; k < qp.size(); ++k) {
    const double lb = (box.min - qp[k]).cwiseMax(qp[k] - box.max).cwiseMax(0.0).norm();
    if (lb >= best) continue;
    if (!tree_built_[std::size_t(tr)]) {  // built once, the first time it is needed
      trees_[std::size_t(tr)].build(sensors_[std::size_t(tr)].points);
      tree_built_[std::size_t(tr)] = 1;
    }
    double d;
    const int j = trees_[std::size_t(tr)].nearest(Rt * (qp[k] - origin), &d);
    if (j >= 0 && d < best) {
      best = d;
      iq = int(k);
      it = j;
    }
  }
  term.distance = best;
  const Eigen::Vector3d pq = world_points_[std::size_t(q)][std::size_t(iq)];
  const Eigen::Vector3d pt = world_points_[std::size_t(tr)][std::size_t(it)];
  term.point = swap ? pt : pq;
  term.other_point = swap ? pq : pt;
  const Eigen::Vector3d d = term.other_point - term.point;
  normal = d.norm() > 1e-300 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitX();
}

std::unique_ptr<ProximityModel> make_proximity_model(const std::string& method, double spacing,
                                                     std::vector<Shape> shapes, std::vector<int> groups,
                                                     std::vector<std::pair<int, int>> excluded,
                                                     ProximityOptions options) {
  if (method == "analytic")
    return std::make_unique<AnalyticProximity>(std::move(shapes), std::move(groups), std::move(excluded), options);
  if (method == "sensor")
    return std::make_unique<SensorProximity>(std::move(shapes), std::move(groups), std::move(excluded), spacing,
                                             options);
  throw std::invalid_argument("unknown proximity method '" + method + "'; use analytic or sensor");
}

}  // namespace posture
