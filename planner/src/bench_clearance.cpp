// The suites' per-group validity check and swept bounds (bench_clearance.hpp, bench_sweep.hpp).
#include "posture/bench_clearance.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "posture/distance.hpp"
#include "posture/kinematics_update.hpp"
#include "posture/support.hpp"

namespace posture::bench {
namespace {

/// Per segment the nearest ancestor-or-self whose joint carries one of `dofs` (-1: none), as
/// BodyProximity groups the rigid parts of the moving segments.
std::vector<int> rigid_parts(const Figure& figure, const std::vector<int>& dofs) {
  const int nseg = figure.segment_count();
  std::vector<char> carries(std::size_t(nseg), 0);
  for (int k : dofs)
    if (k >= 0 && k < figure.dof_count()) carries[std::size_t(figure.dof_segment(k))] = 1;
  std::vector<int> rigid(std::size_t(nseg), -1);
  for (int s = 0; s < nseg; ++s) {
    const int parent = figure.segments[std::size_t(s)].parent;
    rigid[std::size_t(s)] = carries[std::size_t(s)] ? s : (parent >= 0 ? rigid[std::size_t(parent)] : -1);
  }
  return rigid;
}

/// Per moving segment and searched DOF: the lever (m/rad), the joint chain from the DOF's joint
/// centre to the segment's origin plus the segment's extent (the farthest point of its shapes
/// from its origin); 0 when the DOF does not turn the segment. Empty when a DOF is prismatic.
std::vector<std::vector<double>> segment_levers(const Figure& figure, const std::vector<int>& dofs,
                                                const std::vector<bool>& moving) {
  const int segments = figure.segment_count();
  std::vector<double> extent(std::size_t(segments), 0.0);
  for (int s = 0; s < segments; ++s)
    for (const Shape& shape : figure.segments[std::size_t(s)].shapes) {
      const Aabb box = world_aabb(shape);  // in the segment frame
      extent[std::size_t(s)] = std::max(extent[std::size_t(s)], box.min.cwiseAbs().cwiseMax(box.max.cwiseAbs()).norm());
    }
  std::vector<std::vector<double>> lever(std::size_t(segments), std::vector<double>(dofs.size(), 0.0));
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    const int j = figure.dof_segment(dofs[k]);
    const Segment& seg = figure.segments[std::size_t(j)];
    if (seg.joint.dofs[std::size_t(dofs[k] - seg.first_dof)].type != Dof::Type::Revolute) return {};
    for (int s = 0; s < segments; ++s) {
      if (!moving[std::size_t(s)] || !figure.is_ancestor(j, s)) continue;
      double chain = 0.0;
      for (int m = s; m != j && m >= 0; m = figure.segments[std::size_t(m)].parent)
        chain += figure.segments[std::size_t(m)].origin.translation().norm();
      lever[std::size_t(s)][k] = chain + extent[std::size_t(s)];
    }
  }
  return lever;
}

}  // namespace

CertificateGroups certificate_groups(const Figure& figure, const std::vector<int>& dofs, const std::vector<bool>& moving) {
  const int nseg = figure.segment_count();
  const std::vector<int> rigid = rigid_parts(figure, dofs);
  for (bool split : {true, false}) {
    CertificateGroups out;
    out.of_segment.assign(std::size_t(nseg), -1);
    std::map<std::pair<int, int>, int> ids;  // (carrier, 0: itself / 1: its rigid part below it)
    for (int s = 0; s < nseg; ++s) {
      if (!moving[std::size_t(s)] || rigid[std::size_t(s)] < 0) continue;
      const std::pair<int, int> key{rigid[std::size_t(s)], split && rigid[std::size_t(s)] != s ? 1 : 0};
      const auto it = ids.emplace(key, int(ids.size())).first;
      out.of_segment[std::size_t(s)] = it->second;
    }
    out.count = int(ids.size());
    if (out.count <= kMaxClearances - 1) return out;
  }
  CertificateGroups one;  // more carriers than entries: every moving segment in one group
  one.of_segment.assign(std::size_t(nseg), -1);
  for (int s = 0; s < nseg; ++s)
    if (moving[std::size_t(s)]) one.of_segment[std::size_t(s)] = 0;
  one.count = 1;
  return one;
}

SweepBound sweep_bound(const Figure& figure, const std::vector<int>& dofs, const std::vector<bool>& moving) {
  const std::vector<std::vector<double>> lever = segment_levers(figure, dofs, moving);
  if (lever.empty()) return {};
  Eigen::VectorXd levers = Eigen::VectorXd::Zero(Eigen::Index(dofs.size()));
  for (const auto& row : lever)
    for (std::size_t k = 0; k < dofs.size(); ++k) levers[Eigen::Index(k)] = std::max(levers[Eigen::Index(k)], row[k]);
  // Sibling branches: two moving shapes may both move; the bound is doubled.
  bool one_chain = true;
  for (int a : dofs)
    for (int b : dofs) {
      const int sa = figure.dof_segment(a), sb = figure.dof_segment(b);
      if (sa != sb && !figure.is_ancestor(sa, sb) && !figure.is_ancestor(sb, sa)) one_chain = false;
    }
  SweepBound out;
  out.levers = (one_chain ? levers : Eigen::VectorXd(2.0 * levers)).transpose();
  return out;
}

SweepBound sweep_bound(const Figure& figure, const std::vector<int>& dofs, const std::vector<bool>& moving,
                       const CertificateGroups& groups) {
  const SweepBound single = sweep_bound(figure, dofs, moving);
  const std::vector<std::vector<double>> lever = segment_levers(figure, dofs, moving);
  if (single.levers.size() == 0 || lever.empty()) return {};
  SweepBound out;
  out.levers = Eigen::MatrixXd::Zero(groups.count + 1, Eigen::Index(dofs.size()));
  for (int s = 0; s < figure.segment_count(); ++s) {
    const int g = groups.of_segment[std::size_t(s)];
    if (g < 0) continue;
    for (std::size_t k = 0; k < dofs.size(); ++k) out.levers(g, Eigen::Index(k)) = std::max(out.levers(g, Eigen::Index(k)), lever[std::size_t(s)][k]);
  }
  out.levers.row(groups.count) = single.levers.row(0);  // two moving shapes relative to each other
  return out;
}

GroupProximity::GroupProximity(const Figure& figure, const Scene* scene, const BodyProximityOptions& options,
                               const std::vector<bool>& moving, const Eigen::VectorXd& q_frozen, CertificateGroups groups)
    : figure_(&figure), options_(options), groups_(std::move(groups)), data_(figure) {
  const int nseg = figure.segment_count();
  if (options_.distance != "analytic" || !options_.obstacle_margins.empty() || options_.proximity.full_recompute ||
      options_.moving_dofs.empty())
    throw std::invalid_argument("GroupProximity: analytic distances with moving DOFs only (no margins, no full_recompute)");
  if (int(moving.size()) != nseg || int(groups_.of_segment.size()) != nseg || groups_.count + 1 > kMaxClearances)
    throw std::invalid_argument("GroupProximity: one moving flag and group per segment, at most kMaxClearances entries");
  // BodyProximity's measured scene: the obstacles not ignored, then the frozen shapes that no moving
  // segment may touch.
  if (scene) {
    floor_ = options_.proximity.include_floor && scene->floor_height.has_value();
    floor_height_ = scene->floor_height.value_or(0.0);
    for (const Obstacle& o : scene->obstacles)
      if (std::find(options_.ignore_obstacles.begin(), options_.ignore_obstacles.end(), o.name) == options_.ignore_obstacles.end())
        obstacles_.obstacles.push_back(o);
  }
  forward_kinematics(figure, data_, q_frozen);
  const WorldShapes world = world_shapes(figure, data_);
  for (std::size_t i = 0; i < world.shapes.size(); ++i) {
    const int seg = world.segment[i];
    if (moving[std::size_t(seg)]) {
      shapes_.push_back(world.shapes[i]);
      shape_segment_.push_back(seg);
      shape_local_.push_back(world.shape_in_segment[i]);
      shape_group_.push_back(groups_.of_segment[std::size_t(seg)]);
      if (shape_group_.back() < 0) throw std::invalid_argument("GroupProximity: a moving segment has no group");
    } else if (options_.proximity.self_collision) {
      bool touches_moving = false;
      for (int m = 0; m < nseg && !touches_moving; ++m)
        if (moving[std::size_t(m)] && figure.contact_allowed(seg, m)) touches_moving = true;
      if (!touches_moving) obstacles_.obstacles.push_back({"body:" + figure.segments[std::size_t(seg)].name, world.shapes[i]});
    }
  }
  // The moving pairs BodyProximity excludes: the same segment, parent and child or an allowed
  // contact, the same rigid part.
  const std::vector<int> rigid = rigid_parts(figure, options_.moving_dofs);
  const std::size_t n = shapes_.size();
  skip_.assign(n * n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const int a = shape_segment_[i], b = shape_segment_[j];
      skip_[i * n + j] = a == b || figure.contact_allowed(a, b) ||
                                 (rigid[std::size_t(a)] >= 0 && rigid[std::size_t(a)] == rigid[std::size_t(b)])
                             ? 1
                             : 0;
    }
  std::vector<Aabb> boxes(obstacles_.obstacles.size());
  for (std::size_t j = 0; j < boxes.size(); ++j) boxes[j] = world_aabb(obstacles_.obstacles[j].shape);
  static_boxes_ = StaticBoxes(std::move(boxes), options_.proximity.horizon);
  boxes_.resize(n);
}

GroupCheck GroupProximity::check(const Eigen::VectorXd& q, const Clearances& need) {
  const Eigen::Index entries = groups_.count + 1, self = groups_.count;
  if (need.size() != entries) throw std::invalid_argument("GroupProximity::check: need has the wrong number of entries");
  ++evaluations_;
  // The moving shapes placed as BodyProximity::place places them.
  update_kinematics(*figure_, data_, q, dirty_);
  for (std::size_t i = 0; i < shapes_.size(); ++i) {
    const int seg = shape_segment_[i];
    shapes_[i].pose = data_.world[std::size_t(seg)] * figure_->segments[std::size_t(seg)].shapes[std::size_t(shape_local_[i])].pose;
    boxes_[i] = world_aabb(shapes_[i]);
  }
  const double horizon = options_.proximity.horizon, depth = options_.penetration_tolerance, tol = options_.check_tolerance;
  const Clearances cap = need.cwiseMax(0.0).cwiseMin(horizon);
  GroupCheck out;
  out.lower = cap;
  // As ProximityModel::check: outside this band around -depth a loose answer's verdict is evaluate()'s.
  const double band = tol + 2e-5;
  DistanceRequest exact, plain;  // as evaluate() measures obstacle and moving pairs
  exact.mesh_depth = options_.proximity.mesh_depth;
  DistanceRequest loose = exact, loose_plain = plain;
  loose.tolerance = loose_plain.tolerance = tol;
  auto collided = [&] {
    out.free = false;
    out.lower = Clearances::Zero(entries);
    return out;
  };
  // One pair of entry e: false when it collides. A pair certified farther apart than its entry's
  // need + 2 tolerance could not lower the entry's bound: its measure stops there.
  auto pair = [&](const Shape& a, const Shape& b, Eigen::Index e, DistanceRequest as_loose, const DistanceRequest& as_evaluated) {
    if (options_.check_stop_above) as_loose.stop_above = std::max(cap[e] + 2.0 * tol, -depth + band + tol);
    const DistanceResult loose_result = distance(a, b, as_loose);
    if (loose_result.stopped_above) return true;
    const double r = loose_result.distance;
    if (r - band >= -depth) {
      out.lower[e] = std::min(out.lower[e], r - tol);
      return true;
    }
    if (r + band < -depth) return false;
    const double x = distance(a, b, as_evaluated).distance;  // the value evaluate() compares
    out.lower[e] = std::min(out.lower[e], x);
    return x >= -depth;
  };
  const double widest = cap.head(self).maxCoeff();
  for (auto [i, j] : sap_.cross_pairs(boxes_, static_boxes_, widest)) {
    const int g = shape_group_[std::size_t(i)];
    if (boxes_[std::size_t(i)].distance(static_boxes_.boxes()[std::size_t(j)]) > cap[g]) continue;
    if (!pair(shapes_[std::size_t(i)], obstacles_.obstacles[std::size_t(j)].shape, g, loose, exact)) return collided();
  }
  if (floor_)
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      const int g = shape_group_[i];
      if (boxes_[i].min.z() - floor_height_ > cap[g]) continue;
      const double d = floor_distance(shapes_[i], floor_height_).distance;  // exact
      if (d < -depth) return collided();
      out.lower[g] = std::min(out.lower[g], d);
    }
  if (options_.proximity.self_collision)
    for (auto [i, j] : sap_.self_pairs(boxes_, cap[self], &skip_))
      if (!pair(shapes_[std::size_t(i)], shapes_[std::size_t(j)], self, loose_plain, plain)) return collided();
  return out;
}

}  // namespace posture::bench
