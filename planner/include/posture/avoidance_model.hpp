#pragma once
// The body's collision potential as a function of the joint vector q (paper sections 4.1–4.3):
// forward kinematics places the figure's shapes in the world, a ProximityModel (analytic or sensor,
// geometry/proximity.hpp) measures them against the scene and against each other, and the
// model's world-space forces are mapped through the point Jacobians into dP/dq:
//
//   P(q) = sum of all obstacle, floor and part–part terms (m²)
//   dP/dq = -sum_k force_k^T J_k(q)        (J_k: 3×n point Jacobian of force point k)
//
// To P the model adds a penetration term k·depth² for every obstacle pair that penetrates
// (depth = -signed distance), pushing along the pair's witness direction: a body part that
// pierces an obstacle thinner than itself has its deepest point on the far face, where the
// field's own value is zero.
//
// A pose is "free" when no measured pair penetrates deeper than `penetration_tolerance`
// (clearance = minimum signed distance, m). The part–part potential starts at
// ProximityOptions::pair_margin, so a free pose can still carry a small potential.
//
// Optionally only some segments move (a reach over a few DOFs): the shapes of the other segments
// are then frozen at a given pose and treated as obstacles, so each evaluation only measures the
// moving shapes.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "posture/figure.hpp"
#include "posture/kinematics.hpp"
#include "posture/proximity.hpp"
#include "posture/scene.hpp"

namespace posture {

struct BodyProximityOptions {
  std::string distance = "analytic";     // "analytic" or "sensor"
  double sensor_spacing = 0.03;          // m, sensor mode only
  double penetration_tolerance = 1e-3;   // m: deeper than this is a collision
  std::vector<std::string> ignore_obstacles;  // obstacle names not avoided (e.g. the seat one sits on)
  double penetration_weight = 1.0;       // k of the penetration term (m² per m²)
  /// With moving_segments: the only DOFs that will change (figure indices). Moving segments
  /// that no listed DOF moves relative to each other (e.g. the fingers of a hand when only the
  /// shoulder and elbow are searched) are then not tested against each other. Empty: all pairs.
  std::vector<int> moving_dofs;
  /// Sensor method only: measure part–part pairs by exact signed distances (true) or between
  /// sensor sets (false). Sensor sets give distances that are never negative, so a part that has
  /// sunk into another (the chest into a thigh) goes unseen; obstacles are still felt by sensors.
  bool exact_self_pairs = true;
  /// Per figure segment (m; empty: none): an obstacle pair of that segment is a collision when its
  /// distance is below its margin - penetration_tolerance. Sensor mode sets the sensors' gaps
  /// (sensor_margin.hpp), so a pose free by its sensor readings is free by exact distances too.
  std::vector<double> obstacle_margins;
  /// Pairs closer than this (m) are copied into BodyEvaluation::near with their placed shapes, for
  /// the clearance constraints (clearance_constraints.hpp). 0: none are copied.
  double near_within = 0.0;
  /// Part–part potential starts 3 mm apart (the figure's fingers sit ~4 mm apart at rest);
  /// pairs are measured up to 5 cm apart. proximity.full_recompute also makes each evaluation
  /// place the whole figure (forward_kinematics, world_shapes) instead of the segments that moved
  /// and the measured shapes: the reference the fast path is tested against, bit for bit.
  ProximityOptions proximity = default_proximity();
  /// BodyProximity::check's narrow-phase accuracy (m) for pairs whose verdict it cannot change.
  double check_tolerance = 2e-4;
  /// BodyProximity::check stops a pair's measure once it is certified farther apart than the bound
  /// wants (ProximityCheckRequest::stop_above; the verdict and bound the same to the bit). false:
  /// every pair measured to check_tolerance (for comparisons).
  bool check_stop_above = true;
  /// Mesh obstacles measure their penetration depth (a hand inside the chair is felt); seated
  /// supports are allowed touches (AllowedTouch), so the seat does not push the sitter out.
  static ProximityOptions default_proximity() {
    ProximityOptions o;
    o.mesh_depth = true;
    o.pair_margin = 0.003;
    o.horizon = 0.05;  // pairs farther apart are not measured (clearance is capped here)
    return o;
  }
};

/// A support touch allowed to sink in (paper section 2: a contact resting on a surface is a
/// support, not a collision): while `segment` carries a planted contact on obstacle `obstacle`
/// (its name), their obstacle pair is neither a collision nor a potential while it penetrates
/// no deeper than `depth` (m). Deeper, it counts in full, like any other pair.
struct AllowedTouch {
  int segment = -1;
  std::string obstacle;
  double depth = 0.015;
};

/// A body part of a near pair as the evaluation placed it (world frame).
struct NearPart {
  int segment = -1;
  Pose segment_pose = Pose::Identity();  // the segment's world frame
  Shape shape;                           // the part's shape, placed in the world
};

/// A pair measured closer than BodyProximityOptions::near_within (floor pairs excluded).
struct NearPair {
  ProximityTerm::Kind kind = ProximityTerm::Kind::Obstacle;
  double distance = 0.0;                 // signed, m
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // witness on `part`
  Eigen::Vector3d other_point = Eigen::Vector3d::Zero();  // witness on the obstacle or `other`
  NearPart part;
  NearPart other;                        // part–part pairs only
  int obstacle = -1;                     // obstacle pairs: the obstacle's index in the measured scene
};

/// One evaluation of the body against itself and the scene.
struct BodyEvaluation {
  double potential = 0.0;      // m²
  double clearance = 0.0;      // min signed distance over measured pairs (capped at the horizon), m
  bool free = true;            // clearance >= -penetration_tolerance
  std::string closest_pair;    // "segment|obstacle-or-segment" of the minimum clearance
  std::vector<NearPair> near;  // pairs closer than options.near_within, at this pose
};

/// A validity check of a pose (BodyProximity::check).
struct BodyCheck {
  bool free = true;          // evaluate(q).free
  /// Free: a certified lower bound on the signed distance of every pair evaluate() measures,
  /// floor included, at most min(need, horizon) (m). Not free: 0.
  double lower_bound = 0.0;
  /// The proximity model's check (0 where the check is an evaluation): narrow-phase calls, and
  /// those of them stopped once the pair was certified farther apart than the bound wants.
  std::size_t narrow_phase_calls = 0;
  std::size_t stopped_calls = 0;
};

/// The segments that move when only `dofs` (figure DOF indices) change: the segments those DOFs
/// turn and all their descendants (size segment_count). Feed it to BodyProximity's
/// `moving_segments` so the frozen rest of the body becomes obstacles.
std::vector<bool> moving_segments(const Figure& figure, const std::vector<int>& dofs);

class BodyProximity {
 public:
  /// `scene` may be null (self-collision only); it must outlive this object. With
  /// `moving_segments` (size segment_count), only those segments' shapes are measured; the others
  /// are frozen at `q_frozen` and become obstacles (except those allowed to touch a moving one).
  BodyProximity(const Figure& figure, const Scene* scene, BodyProximityOptions options = {},
                const std::vector<bool>* moving_segments = nullptr, const Eigen::VectorXd* q_frozen = nullptr);
  ~BodyProximity();
  BodyProximity(const BodyProximity&) = delete;
  BodyProximity& operator=(const BodyProximity&) = delete;

  const Figure& figure() const { return *figure_; }
  const BodyProximityOptions& options() const { return options_; }
  /// The scene as given (before ignored obstacles are removed); may be null.
  const Scene* scene() const { return scene_; }
  std::string method() const { return model_->method(); }

  /// Potential, clearance and the free flag of pose q (runs forward kinematics).
  BodyEvaluation evaluate(const Eigen::VectorXd& q);
  /// Same, and dP/dq into `gradient` (size dof_count; entries outside `mask`, if given, are 0).
  BodyEvaluation evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& gradient, const std::vector<bool>* mask = nullptr);
  /// Same, measuring only the pairs whose boxes are within `within` (m) of each other
  /// (ProximityModel::evaluate with `within`): potential, gradient and the free flag are those of
  /// evaluate(q, gradient, mask), bit for bit, and the clearance and report's distances are capped
  /// at `within`. `within` is raised to the part–part potential's reach (pair_margin) and to
  /// near_within; where it could change a verdict or a potential (sensors, exact self pairs beside
  /// sensors, obstacle margins, allowed touches, full_recompute) it is the horizon.
  BodyEvaluation evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& gradient, const std::vector<bool>* mask,
                          double within);
  /// "Free, and by at least how much": evaluate(q).free (the same verdict) and a lower bound on
  /// the clearance, floor included, wanted up to `need` (m): ProximityModel::check with
  /// options().check_tolerance, so pairs farther apart than `need` by their boxes, and the loose
  /// digits of the others, are not measured, and the check stops at the first collision. One
  /// evaluation (counted); report() and kinematics() stay the last evaluate()'s as far as the
  /// model goes (the kinematics are those of q). Where the model has no check (sensors, exact
  /// self pairs beside sensors, obstacle margins, allowed touches, full_recompute) this is
  /// evaluate(q) with the bound min(clearance, every term's distance).
  BodyCheck check(const Eigen::VectorXd& q, double need = std::numeric_limits<double>::infinity());
  /// The last evaluation's full report of the proximity model.
  const ProximityReport& report() const { return *report_; }
  /// Forward kinematics state of the last evaluation.
  const KinematicsData& kinematics() const { return data_; }
  /// The figure segment of a model shape (a term's `shape`, or `other` of a part–part term).
  int shape_segment(int shape) const { return shape_segment_[std::size_t(shape)]; }
  /// A model shape placed where the last evaluation put it (world frame).
  const Shape& shape(int shape) const { return model_shapes_[std::size_t(shape)]; }
  /// Support touches allowed from the next evaluation on (replaces the previous list). They go to
  /// the proximity model as ObstacleAllowances (geometry/proximity.hpp): a pair within its
  /// allowance is only certified so, never measured, and is absent from the report. Touches
  /// naming an obstacle not in the scene (or ignored) have no effect.
  void set_allowed_touches(std::vector<AllowedTouch> touches);
  const std::vector<AllowedTouch>& allowed_touches() const { return touches_; }
  /// Number of evaluations so far (each is one collision check).
  long evaluations() const { return evaluations_; }

 private:
  BodyEvaluation run(const Eigen::VectorXd& q, double within = std::numeric_limits<double>::infinity());
  void place(const Eigen::VectorXd& q);  // kinematics and model_shapes_ at q
  std::string pair_name(const ProximityTerm& t) const;
  const Figure* figure_;
  const Scene* scene_ = nullptr;
  BodyProximityOptions options_;
  Scene effective_scene_;                 // scene minus ignored obstacles, plus frozen body shapes
  bool use_scene_ = false;
  std::vector<std::string> frozen_names_;  // segment names of the frozen shapes appended as obstacles
  std::size_t first_frozen_ = 0;           // index of the first frozen obstacle in effective_scene_
  std::vector<int> shape_segment_;        // per model shape: its segment
  std::vector<int> shape_index_;          // per model shape: index in WorldShapes
  std::vector<int> shape_local_;          // per model shape: index within its segment's shapes
  std::unique_ptr<ProximityModel> model_;
  std::unique_ptr<ProximityModel> self_model_;  // exact part–part pairs beside a sensor model
  ProximityReport merged_;                      // model_ and self_model_ together
  KinematicsData data_;
  std::vector<char> moved_;               // update_kinematics' scratch
  WorldShapes world_;
  std::vector<Shape> model_shapes_;
  const ProximityReport* report_ = nullptr;
  Eigen::Matrix3Xd jac_;
  std::vector<ProximityForce> extra_forces_;  // of the penetration term
  std::vector<AllowedTouch> touches_;
  long evaluations_ = 0;
};

}  // namespace posture
