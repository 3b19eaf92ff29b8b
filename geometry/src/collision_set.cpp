#include "posture/collision_set.hpp"

#include <algorithm>
#include <stdexcept>

namespace posture {

CollisionSet::CollisionSet(std::vector<Shape> shapes, std::vector<int> groups, std::vector<std::pair<int, int>> excluded)
    : shapes_(std::move(shapes)), groups_(std::move(groups)) {
  if (groups_.size() != shapes_.size()) throw std::invalid_argument("CollisionSet: one group per shape");
  for (auto [a, b] : excluded) excluded_.emplace_back(std::min(a, b), std::max(a, b));
  std::sort(excluded_.begin(), excluded_.end());
  excluded_.erase(std::unique(excluded_.begin(), excluded_.end()), excluded_.end());
  refresh_boxes();
}

bool CollisionSet::excluded(int a, int b) const {
  if (a == b) return true;
  return std::binary_search(excluded_.begin(), excluded_.end(), std::make_pair(std::min(a, b), std::max(a, b)));
}

void CollisionSet::refresh_boxes() {
  boxes_.resize(shapes_.size());
  for (std::size_t i = 0; i < shapes_.size(); ++i) boxes_[i] = world_aabb(shapes_[i]);
}

void CollisionSet::update(const std::vector<Pose>& poses) {
  if (poses.size() != shapes_.size()) throw std::invalid_argument("CollisionSet::update: one pose per shape");
  for (std::size_t i = 0; i < shapes_.size(); ++i) shapes_[i].pose = poses[i];
  refresh_boxes();
}

void CollisionSet::update(const std::vector<Shape>& shapes) {
  if (shapes.size() != shapes_.size()) throw std::invalid_argument("CollisionSet::update: same number of shapes");
  for (std::size_t i = 0; i < shapes_.size(); ++i) shapes_[i].pose = shapes[i].pose;
  refresh_boxes();
}

const std::vector<PairDistance>& CollisionSet::self_within(double margin, const DistanceRequest& req) {
  out_.clear();
  narrow_calls_ = 0;
  for (auto [i, j] : sap_.self_pairs(boxes_, margin)) {
    if (excluded(groups_[std::size_t(i)], groups_[std::size_t(j)])) continue;
    ++narrow_calls_;
    DistanceResult r = distance(shapes_[std::size_t(i)], shapes_[std::size_t(j)], req);
    if (r.distance <= margin) out_.push_back({i, j, r});
  }
  return out_;
}

bool CollisionSet::scene_pair(int i, const Shape& obstacle, int j, const DistanceRequest& req, DistanceResult& out) const {
  const double allowance = find_allowance(allowances_, groups_[std::size_t(i)], j);
  if (allowance < 0) {
    out = distance(shapes_[std::size_t(i)], obstacle, req);
    return true;
  }
  DistanceRequest bounded = req;
  bounded.signed_distance = true;  // an allowed pair is judged by its depth, even in in_collision
  bounded.depth_allowance = allowance;
  out = distance(shapes_[std::size_t(i)], obstacle, bounded);
  return !is_within_allowance(out, allowance);
}

const std::vector<PairDistance>& CollisionSet::scene_within(const Scene& scene, double margin, bool include_floor,
                                                            const DistanceRequest& req) {
  box_scene(scene);
  out_.clear();
  narrow_calls_ = 0;
  for (auto [i, j] : sap_.cross_pairs(boxes_, scene_boxes_, margin)) {
    ++narrow_calls_;
    DistanceResult r;
    if (scene_pair(i, scene.obstacles[std::size_t(j)].shape, j, req, r) && r.distance <= margin) out_.push_back({i, j, r});
  }
  if (include_floor && scene.floor_height) {
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      if (boxes_[i].min.z() - *scene.floor_height > margin) continue;
      DistanceResult r = floor_distance(shapes_[i], *scene.floor_height);
      if (r.distance <= margin) out_.push_back({int(i), -1, r});
    }
  }
  return out_;
}

void CollisionSet::box_scene(const Scene& scene) {
  if (boxed_scene_ != &scene || boxed_scene_size_ != scene.obstacles.size()) {
    scene_boxes_.clear();
    for (const auto& o : scene.obstacles) scene_boxes_.push_back(world_aabb(o.shape));
    boxed_scene_ = &scene;
    boxed_scene_size_ = scene.obstacles.size();
  }
}

double CollisionSet::min_clearance(const Scene* scene, double horizon, bool include_floor) {
  double best = horizon;
  // Candidate pairs with their boxes' distance, a lower bound on the signed distance when it is
  // positive (overlapping boxes, bound 0, may hide a penetration: those are always measured).
  struct Candidate {
    double lower;
    int a, b;  // b >= 0: shape; b < 0: obstacle -(b + 1)
  };
  std::vector<Candidate> cand;
  for (auto [i, j] : sap_.self_pairs(boxes_, horizon))
    if (!excluded(groups_[std::size_t(i)], groups_[std::size_t(j)]))
      cand.push_back({boxes_[std::size_t(i)].distance(boxes_[std::size_t(j)]), i, j});
  if (scene) {
    box_scene(*scene);
    for (auto [i, j] : sap_.cross_pairs(boxes_, scene_boxes_, horizon))
      cand.push_back({boxes_[std::size_t(i)].distance(scene_boxes_[std::size_t(j)]), i, -(j + 1)});
    if (include_floor && scene->floor_height)
      for (std::size_t i = 0; i < shapes_.size(); ++i)
        if (boxes_[i].min.z() - *scene->floor_height <= horizon)
          best = std::min(best, floor_distance(shapes_[i], *scene->floor_height).distance);
  }
  std::sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) { return x.lower < y.lower; });
  std::size_t calls = 0;
  for (const Candidate& c : cand) {
    if (c.lower > 0 && c.lower >= best) break;
    ++calls;
    if (c.b >= 0) {
      best = std::min(best, distance(shapes_[std::size_t(c.a)], shapes_[std::size_t(c.b)], request_).distance);
      continue;
    }
    const int j = -(c.b + 1);
    DistanceResult r;
    if (scene_pair(c.a, scene->obstacles[std::size_t(j)].shape, j, request_, r)) best = std::min(best, r.distance);
  }
  narrow_calls_ = calls;
  return best;
}

bool CollisionSet::in_collision(const Scene* scene, bool include_floor) {
  DistanceRequest req = request_;
  req.signed_distance = false;
  if (!self_within(0.0, req).empty()) return true;
  if (!scene) return false;
  for (const auto& p : scene_within(*scene, 0.0, include_floor, req))
    if (p.b >= 0 || p.result.distance < -1e-9) return true;  // resting on the floor is not a collision
  return false;
}

}  // namespace posture
