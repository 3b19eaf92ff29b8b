#pragma once
// A collision set: the shapes of an articulated figure (world frame, each tagged with a group id:
// the planner passes segment indices) with group pairs that are allowed to touch (adjacent
// segments, declared contacts). It answers, per frame: every pair within a margin with its
// distance and witnesses, the minimum clearance, the colliding pairs — among the shapes
// (self-collision: shapes of the same group or of an excluded group pair are never tested) and
// between the shapes and a Scene (obstacles plus the floor, if `include_floor`).
//
// Made for per-frame use: construct once, then call update() with the new poses and query; the
// broad phase (sweep and prune) and result buffers are reused between calls.
#include <string>
#include <utility>
#include <vector>

#include "posture/broad_phase.hpp"
#include "posture/distance.hpp"
#include "posture/proximity.hpp"  // ObstacleAllowance
#include "posture/scene.hpp"

namespace posture {

struct PairDistance {
  int a = -1;  // index into the collision set's shapes
  int b = -1;  // another shape index (self) or an obstacle index (scene; -1 = the floor)
  DistanceResult result;
};

class CollisionSet {
 public:
  CollisionSet() = default;
  /// `groups[i]` is the group of shape i; `excluded` lists unordered group pairs never tested.
  CollisionSet(std::vector<Shape> shapes, std::vector<int> groups, std::vector<std::pair<int, int>> excluded);

  std::size_t size() const { return shapes_.size(); }
  const std::vector<Shape>& shapes() const { return shapes_; }
  int group(int shape) const { return groups_[std::size_t(shape)]; }
  bool excluded(int group_a, int group_b) const;

  /// New world poses (same order and geometry as at construction).
  void update(const std::vector<Pose>& poses);
  /// Replace the shapes wholesale (same count), e.g. world shapes from forward kinematics.
  void update(const std::vector<Shape>& shapes);

  /// The request used by the queries that take none (min_clearance, and self_within /
  /// scene_within without one). Default DistanceRequest{}: mesh_depth off.
  void set_distance_request(const DistanceRequest& req) { request_ = req; }
  const DistanceRequest& distance_request() const { return request_; }
  /// Shorthand for the request's mesh_depth (penetration depth in closed meshes).
  void set_mesh_depth(bool on) { request_.mesh_depth = on; }
  /// Shape–obstacle pairs allowed to sink in (as in ProximityModel::set_allowances: `group` is a
  /// shape group, `obstacle` an index in the scene queried): a pair certified no deeper than its
  /// allowance (DistanceRequest::depth_allowance) is left out of scene_within, min_clearance and
  /// in_collision; deeper, it is measured and counts as any other pair.
  void set_allowances(std::vector<ObstacleAllowance> allowances) { allowances_ = std::move(allowances); }

  /// Self pairs (non-excluded, different groups) whose signed distance is <= margin.
  const std::vector<PairDistance>& self_within(double margin) { return self_within(margin, request_); }
  const std::vector<PairDistance>& self_within(double margin, const DistanceRequest& req);
  /// Shape–obstacle pairs (b = obstacle index, -1 = floor) whose signed distance is <= margin.
  const std::vector<PairDistance>& scene_within(const Scene& scene, double margin, bool include_floor = true) {
    return scene_within(scene, margin, include_floor, request_);
  }
  const std::vector<PairDistance>& scene_within(const Scene& scene, double margin, bool include_floor,
                                                const DistanceRequest& req);
  /// Minimum signed distance over self pairs and scene pairs, looking no further than `horizon`
  /// (returns horizon if nothing is closer). `scene` may be null. Exact, with early outs: pairs
  /// are measured in order of their boxes' distance, stopping at the first box farther than the
  /// best distance found.
  double min_clearance(const Scene* scene, double horizon = 1.0, bool include_floor = true);
  /// True if any tested pair (self or scene) touches or penetrates (distance <= 0); for the floor,
  /// only going below it counts (standing on it is not a collision).
  bool in_collision(const Scene* scene, bool include_floor = true);

  /// Number of narrow-phase distance calls in the last query (for reports and benchmarks).
  std::size_t narrow_phase_calls() const { return narrow_calls_; }

 private:
  void refresh_boxes();
  void box_scene(const Scene& scene);
  /// Distance of shape i to obstacle j with `req`; false if the pair is within its allowance.
  bool scene_pair(int i, const Shape& obstacle, int j, const DistanceRequest& req, DistanceResult& out) const;
  std::vector<ObstacleAllowance> allowances_;
  std::vector<Shape> shapes_;
  std::vector<int> groups_;
  DistanceRequest request_;
  std::vector<std::pair<int, int>> excluded_;  // sorted (min, max)
  std::vector<Aabb> boxes_;
  std::vector<Aabb> scene_boxes_;
  const Scene* boxed_scene_ = nullptr;
  std::size_t boxed_scene_size_ = 0;
  SweepAndPrune sap_;
  std::vector<PairDistance> out_;
  std::size_t narrow_calls_ = 0;
};

}  // namespace posture
