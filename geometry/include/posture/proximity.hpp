#pragma once
// ProximityModel: ONE interface over the two ways of measuring how far a figure is into (or
// from) its surroundings and itself (paper sections 4.2–4.3), so a planner can be run with
// either and compared:
//
//   AnalyticProximity  exact signed distances (distance.hpp) between each body shape and each
//                      obstacle / other body shape;
//   SensorProximity    sensors on each body shape's surface at a chosen spacing (sensors.hpp):
//                      obstacle potential = max over sensors; part–part = min distance between
//                      two sensor sets via FLANN kd-trees.
//
// Inputs: a list of body shapes (geometry fixed at construction, poses given per evaluation in
// the WORLD frame), each tagged with a group id (the planner passes segment indices), and the
// group pairs never tested against each other (parent–child, allowed contacts). Shapes of the same
// group are never tested against each other.
//
// Quantities (both methods, same definitions, world frame, metres):
//   obstacle term of shape s and obstacle o:  P_so = max over points x of s of P_o(x), with P_o
//       the obstacle potential of potential.hpp (eq. 1 and analogues). Sensor: max over the
//       sensors. Analytic, options.exact_body_potential: the exact maximum over the whole shape
//       (body_potential.hpp), with the force at the maximiser (term.potential_point); otherwise
//       P_o at the deepest point of s inside o (the penetration witness on s; the maximiser for
//       sphere and capsule obstacles). Mesh obstacles: depth² at the deepest point with
//       options.mesh_depth, 0 while the surfaces cross without it.
//   floor term: P = δ², δ = depth of the shape's lowest point (analytic) / of its deepest sensor
//       below the floor plane.
//   part–part term of shapes s, t: distance_potential(d, pair_margin) = (pair_margin - d)² below
//       the margin, with d the exact signed distance (analytic) or the minimum distance between
//       the two sensor sets (sensor: never negative, resolution ~ spacing; use pair_margin > spacing).
//   report.potential = sum of all terms; shape_potential[s] = sum of s's obstacle/floor terms +
//       half of each of its part–part terms.
//   forces: for each positive term, world point(s) and force = -dP/dx at that point, x moving
//       rigidly with the shape. A planner maps them through the point Jacobian J(q):
//       dP/dq = -sum_k force_k^T J_k(q). (Part–part terms give equal and opposite forces.)
//   min_distance: the smallest signed distance seen (capped at `horizon`); sensors: min over
//       sensors of their exact signed distance to obstacles, and sensor-set distances for parts.
//
// Per-frame use: construct once (sensors are placed then), call evaluate() every frame; buffers,
// the broad phase and kd-trees are reused.
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "posture/broad_phase.hpp"
#include "posture/scene.hpp"
#include "posture/sensors.hpp"
#include "posture/shapes.hpp"

namespace posture {

struct DistanceResult;  // distance.hpp

struct ProximityOptions {
  double pair_margin = 0.02;  // part–part potential starts below this distance (m)
  double horizon = 0.25;      // pairs farther apart than this (AABB test) are not measured (m)
  bool include_floor = true;  // use the scene's floor, if it has one
  bool self_collision = true; // part–part terms
  /// Penetration depth in closed meshes (DistanceRequest::mesh_depth) for obstacle terms: the
  /// analytic term then measures the shape's deepest point inside a mesh obstacle; off, a shape
  /// crossing a mesh surface reports 0 and no potential. Off by default here; the planner turns it
  /// on (BodyProximityOptions::default_proximity), with the seat as an allowed obstacle pair
  /// (set_allowances). (Sensors always use the depth of each sensor in the mesh; the allowance
  /// query of both models follows this flag: off, a shape crossing an allowed mesh is within.)
  bool mesh_depth = false;
  /// Analytic obstacle terms as the exact maximum of the obstacle's potential over the whole shape
  /// (body_potential.hpp: closed forms for sphere, capsule and most cylinder cases, otherwise a
  /// branch and bound certified within 1e-5 m², ~0.1–1 ms per penetrating pair). Off (default for
  /// now): the obstacle's potential at the distance witness, exact only for sphere and capsule
  /// obstacles but smooth to 1e-9, which the planner's finite-difference gradient test needs.
  bool exact_body_potential = false;
  /// Every evaluation the straightforward way (the reference the fast path is tested against):
  /// a static scene's boxes recomputed and swept with the body's, excluded pairs looked up by
  /// binary search after the broad phase. Off: a scene given to set_static_scene() keeps its
  /// boxes and is swept without passing over pairs of two obstacles, and excluded pairs come from
  /// a dense table inside the broad phase. Both give the same terms in the same order, bit for bit.
  bool full_recompute = false;
};

/// An obstacle pair allowed to sink in (a support resting on what it sits or stands on): while the
/// shapes of `group` penetrate obstacle `obstacle` (its index in the scene given to evaluate()) no
/// deeper than `depth` (m), or do not touch it at all, the pair is no term at all: no potential, no
/// force, no entry in terms, min_distance or shape_min_distance. Deeper, it is measured and counts
/// in full, like any other pair. Both models only certify "no deeper than `depth`" by the exact
/// bounded query (DistanceRequest::depth_allowance) and never measure such a pair (its depth or
/// its sensors): for a thigh resting in a seat mesh that is a few dozen distance-field evaluations
/// instead of ~1000. Both therefore give the same verdict on an allowed pair (both ask with
/// ProximityOptions::mesh_depth: off, a shape crossing an allowed mesh's surface is within);
/// a deeper pair is then measured by the model's own method.
struct ObstacleAllowance {
  int group = -1;
  int obstacle = -1;
  double depth = 0.0;
};

/// The allowance of `group` against obstacle `obstacle` in `list` (the first entry listed for the
/// pair, at least 0), or a negative value if the pair has none.
double find_allowance(const std::vector<ObstacleAllowance>& list, int group, int obstacle);

struct ProximityForce {
  int shape = -1;                                   // body shape the point moves with
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // -dP/dpoint, world, m
};

struct ProximityTerm {
  enum class Kind { Obstacle, Floor, Part };
  Kind kind = Kind::Obstacle;
  int shape = -1;  // body shape
  int other = -1;  // obstacle index (Obstacle), -1 (Floor), other body shape (Part)
  double distance = 0.0;   // signed distance of this pair as the method measures it
  double potential = 0.0;  // this term's potential (m²)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // on the body shape, world
  Eigen::Vector3d other_point = Eigen::Vector3d::Zero();  // on the obstacle / other shape, world
  /// Obstacle and floor terms: the body point where the potential is evaluated (its maximiser,
  /// where the force acts); it differs from `point` (the distance witness) for analytic obstacle
  /// terms. NaN if unset (then `point`).
  Eigen::Vector3d potential_point = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct ProximityReport {
  double potential = 0.0;     // total (m²); 0 means no collision detected
  double min_distance = 0.0;  // over every measured pair, capped at horizon (m)
  std::vector<double> shape_potential;
  std::vector<double> shape_min_distance;
  std::vector<ProximityForce> forces;
  std::vector<ProximityTerm> terms;  // every measured pair (within the horizon)
  std::size_t narrow_phase_calls = 0;
};

/// A validity check (ProximityModel::check): "free, and by at least how much", without the terms.
struct ProximityCheckRequest {
  /// A pair whose signed distance is below -collision_depth makes the pose not free (m; the
  /// planner's penetration tolerance).
  double collision_depth = 1e-3;
  /// The certificate is wanted up to this (m, capped at the horizon): pairs whose boxes are
  /// farther apart are not measured (their distance is at least the boxes'). 0: the verdict only
  /// (only pairs whose boxes touch are measured).
  double need = std::numeric_limits<double>::infinity();
  /// Narrow-phase accuracy (m; DistanceRequest::tolerance) of a pair whose verdict it cannot
  /// change; a pair whose loose answer lies within it (and the solvers' own 1e-5) of
  /// -collision_depth is measured again as evaluate() measures it.
  double tolerance = 2e-4;
  /// A pair certified farther apart than need + 2 tolerance is not measured further
  /// (DistanceRequest::stop_above): its loose answer could not have lowered the bound, so the
  /// verdict and lower_bound are the same to the bit as with every pair measured (false).
  bool stop_above = true;
};

struct ProximityCheck {
  bool free = true;
  /// Free: a certified lower bound on the signed distance of every pair of the model (floor
  /// included), at most min(need, horizon). Not free: 0 (the check stops at the first pair that
  /// certainly collides).
  double lower_bound = 0.0;
  std::size_t narrow_phase_calls = 0;  // all of them, the repeated ones included
  std::size_t repeated_calls = 0;      // pairs measured again at evaluate()'s accuracy
  /// Pairs whose measure stopped once they were certified apart by more than need + 2 tolerance
  /// (DistanceRequest::stop_above): free, and farther than the bound wants.
  std::size_t stopped_calls = 0;
};

class ProximityModel {
 public:
  ProximityModel(std::vector<Shape> shapes, std::vector<int> groups, std::vector<std::pair<int, int>> excluded,
                 ProximityOptions options);
  virtual ~ProximityModel();
  /// "analytic" or "sensor".
  virtual std::string method() const = 0;
  /// Evaluate with the body shapes at their world poses (same order and geometry as at
  /// construction; only the poses are read). `scene` may be null (self terms only).
  const ProximityReport& evaluate(const std::vector<Shape>& world_shapes, const Scene* scene);
  /// The same, with the pairs farther apart than `within` by their boxes (m; below the horizon)
  /// left unmeasured: the same pairs come from the broad phase in the same order, and those are
  /// skipped, so every term a pair closer than `within` gives is as evaluate(world, scene) gives
  /// it, and the report's minimum distances are capped at `within`. Analytic models with
  /// `within` >= pair_margin: the potential and the forces (those of pairs below pair_margin or
  /// penetrating) are evaluate()'s to the bit. `within` >= the horizon: evaluate(world, scene).
  const ProximityReport& evaluate(const std::vector<Shape>& world_shapes, const Scene* scene, double within);
  const ProximityOptions& options() const { return options_; }
  std::size_t size() const { return shapes_.size(); }
  /// Obstacle pairs allowed to sink in, from the next evaluate() on (replaces the previous list;
  /// for a group and obstacle listed twice, the first entry counts).
  void set_allowances(std::vector<ObstacleAllowance> allowances) { allowances_ = std::move(allowances); }
  const std::vector<ObstacleAllowance>& allowances() const { return allowances_; }
  /// A scene that will not change while this model measures against it (it must outlive the
  /// model, or be replaced by another call first): its obstacles' boxes are built now, once, and
  /// evaluate() with this very scene reuses them (unless
  /// options().full_recompute). Null: none. Another scene given to evaluate() is boxed per call.
  void set_static_scene(const Scene* scene);
  /// Whether check() answers for this model: analytic distances, no allowances and not
  /// options().full_recompute (otherwise evaluate() is the check).
  bool can_check() const;
  /// The verdict evaluate() gives (no measured pair, floor included, below -collision_depth),
  /// with a lower bound on the clearance instead of the terms: pairs farther apart than
  /// `request.need` by their boxes are not measured, the others at `request.tolerance` unless
  /// that leaves their verdict open (then as evaluate() measures them), and the check stops at
  /// the first pair that collides. report() is not changed. Requires can_check().
  ProximityCheck check(const std::vector<Shape>& world_shapes, const Scene* scene, const ProximityCheckRequest& request);

 protected:
  /// Obstacle term of body shape s (world_s) against an obstacle: fills term.distance,
  /// term.potential, term.point (on s), term.other_point; `gradient` = dP/dx at term.point.
  virtual void obstacle_term(int s, const Shape& world_s, const Shape& obstacle, ProximityTerm& term,
                             Eigen::Vector3d& gradient) = 0;
  /// An allowed obstacle pair: returns true if the pair penetrates no deeper than `allowance`
  /// (then the term is dropped and its outputs are not read); otherwise fills the term as
  /// obstacle_term does. The verdict is the exact bounded query (DistanceRequest::depth_allowance,
  /// never measuring a pair within it), with mesh depth as ProximityOptions::mesh_depth says;
  /// the default then measures a deeper pair with obstacle_term.
  virtual bool allowed_obstacle_term(int s, const Shape& world_s, const Shape& obstacle, double allowance,
                                     ProximityTerm& term, Eigen::Vector3d& gradient);
  /// Floor term (half-space z <= floor_height), same outputs.
  virtual void floor_term(int s, const Shape& world_s, double floor_height, ProximityTerm& term,
                          Eigen::Vector3d& gradient) = 0;
  /// Part term: fills term.distance, term.point (on s), term.other_point (on t) and `normal`, the
  /// unit direction from s towards t (the base class sets the potential and the forces).
  virtual void part_term(int s, const Shape& world_s, int t, const Shape& world_t, ProximityTerm& term,
                         Eigen::Vector3d& normal) = 0;
  /// Called at the start of evaluate() with the new world shapes.
  virtual void prepare(const std::vector<Shape>& world_shapes) { (void)world_shapes; }
  std::vector<Shape> shapes_;
  std::vector<int> groups_;
  ProximityOptions options_;

 private:
  bool excluded_pair(int s, int t) const;
  std::vector<std::pair<int, int>> excluded_;
  std::vector<ObstacleAllowance> allowances_;
  std::vector<Aabb> boxes_, obstacle_boxes_;
  std::vector<char> skip_;          // shapes² flags: excluded_pair, dense (empty: too many shapes)
  const Scene* static_scene_ = nullptr;
  StaticBoxes static_boxes_;        // of static_scene_'s obstacles, margin = horizon
  SweepAndPrune sap_;
  ProximityReport report_;
};

class AnalyticProximity final : public ProximityModel {
 public:
  AnalyticProximity(std::vector<Shape> shapes, std::vector<int> groups, std::vector<std::pair<int, int>> excluded,
                    ProximityOptions options = {});
  std::string method() const override { return "analytic"; }

 protected:
  void obstacle_term(int s, const Shape& world_s, const Shape& obstacle, ProximityTerm& term,
                     Eigen::Vector3d& gradient) override;
  bool allowed_obstacle_term(int s, const Shape& world_s, const Shape& obstacle, double allowance,
                             ProximityTerm& term, Eigen::Vector3d& gradient) override;
  void floor_term(int s, const Shape& world_s, double floor_height, ProximityTerm& term,
                  Eigen::Vector3d& gradient) override;
  void part_term(int s, const Shape& world_s, int t, const Shape& world_t, ProximityTerm& term,
                 Eigen::Vector3d& normal) override;

 private:
  /// The obstacle term from the pair's distance result.
  void fill_obstacle_term(const Shape& world_s, const Shape& obstacle, const DistanceResult& d,
                          ProximityTerm& term, Eigen::Vector3d& gradient) const;
};

class SensorProximity final : public ProximityModel {
 public:
  /// Places sensors on every shape at `spacing` (m); throws std::invalid_argument if spacing <= 0.
  SensorProximity(std::vector<Shape> shapes, std::vector<int> groups, std::vector<std::pair<int, int>> excluded,
                  double spacing, ProximityOptions options = {});
  ~SensorProximity() override;
  std::string method() const override { return "sensor"; }
  double spacing() const { return spacing_; }
  const SensorSet& sensors(int shape) const { return sensors_[std::size_t(shape)]; }
  std::size_t sensor_count() const;

 protected:
  void prepare(const std::vector<Shape>& world_shapes) override;
  void obstacle_term(int s, const Shape& world_s, const Shape& obstacle, ProximityTerm& term,
                     Eigen::Vector3d& gradient) override;
  void floor_term(int s, const Shape& world_s, double floor_height, ProximityTerm& term,
                  Eigen::Vector3d& gradient) override;
  void part_term(int s, const Shape& world_s, int t, const Shape& world_t, ProximityTerm& term,
                 Eigen::Vector3d& normal) override;

 private:
  double spacing_;
  std::vector<SensorSet> sensors_;
  std::vector<std::vector<Eigen::Vector3d>> world_points_;
  std::vector<PointCloudIndex> trees_;
  std::vector<char> tree_built_;
};

/// Factory for the CLI and the planner: method "analytic" or "sensor" (spacing used for sensor).
/// Throws std::invalid_argument for another method name.
std::unique_ptr<ProximityModel> make_proximity_model(const std::string& method, double spacing,
                                                     std::vector<Shape> shapes, std::vector<int> groups,
                                                     std::vector<std::pair<int, int>> excluded,
                                                     ProximityOptions options = {});

}  // namespace posture
