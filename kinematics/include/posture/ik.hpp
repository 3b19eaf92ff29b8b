#pragma once
// Iterative inverse kinematics with joint limits: several constraints at once, with weights and
// strict priority levels (damped least squares, each lower-priority level solved in the null
// space of the levels above it). Constraints are plain data; each names the DOFs it may move.
//
// Lower `priority` numbers are more important (0 first). Within a level, constraints are stacked
// and scaled by sqrt(weight). Joint limits are always respected (active-set clamping), and a solve
// never runs past options.max_iterations. A step is kept only if it improves the levels in order
// (a level whose constraints are all within 10x tolerance counts as met); otherwise met levels are
// restored by Gauss-Newton corrections, or the damping is raised. With no improving step, or when
// the first unmet level stalls, the solve stops and reports converged = false. An optional
// regulariser (IkOptions::regularization) makes the solve well-posed: see IkOptions.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "posture/figure.hpp"
#include "posture/kinematics.hpp"

namespace posture {

/// The DOFs a constraint may move.
struct JointSet {
  enum class Kind { All, Chain, Dofs };
  Kind kind = Kind::All;
  /// Chain: the joints of the constraint's segment and every ancestor up to and including
  /// segment `up_to` (e.g. "left_upper_arm" = "to shoulder", "lumbar_lower" = "to waist",
  /// the root segment = "to root", which includes the root's 6 DOFs).
  std::string up_to;
  /// Dofs: explicit DOF names.
  std::vector<std::string> dofs;

  static JointSet all() { return {}; }
  static JointSet chain(std::string up_to_segment) { return {Kind::Chain, std::move(up_to_segment), {}}; }
  static JointSet list(std::vector<std::string> dof_names) { return {Kind::Dofs, "", std::move(dof_names)}; }
  bool operator==(const JointSet&) const = default;

  /// Mask over q (size dof_count) for a constraint on `segment` (-1: whole body, e.g. balance).
  /// Throws std::invalid_argument on unknown names or if up_to is not an ancestor of segment.
  std::vector<bool> resolve(const Figure& figure, int segment) const;
};

/// A point on a segment: a site or any point in the segment frame.
struct BodyPoint {
  int segment = -1;
  Eigen::Vector3d local = Eigen::Vector3d::Zero();
  static BodyPoint of_site(const Figure& figure, const std::string& site_name);  // throws out_of_range
};

struct IkConstraint {
  enum class Type {
    PointToPoint,  // point -> target
    Orientation,   // segment frame rotation -> rotation (only the axes in `axes`)
    PointToPlane,  // point onto the plane (target, normal); one_sided: only keep it on the + side
    Balance,       // COM (x, y) inside the convex polygon `support` shrunk by `margin`
    Hold,          // point stays at target; with hold_start, target = where it is at solve start
    JointTarget,   // the DOFs of `joints` toward joint_target (a rest pose): a "natural pose" pull,
                   // meant as the lowest priority level (it acts in what the others leave free)
  };
  Type type = Type::PointToPoint;
  std::string name;                                // for reports ("left_hand reach")
  BodyPoint point;                                 // not used by Balance; Orientation uses segment
  Eigen::Vector3d target = Eigen::Vector3d::Zero();   // world point (or a point on the plane)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // plane normal (unit), world
  bool one_sided = false;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // goal rotation of the segment frame
  /// Orientation: which axes are constrained. All three: full rotation. One axis a (e.g. Z):
  /// only the direction of the segment's local axis a is matched to rotation·a. Given as a
  /// mask over the segment's local X, Y, Z.
  Eigen::Vector3i axes = Eigen::Vector3i::Ones();
  std::vector<Eigen::Vector2d> support;            // Balance: polygon vertices on the floor (x, y)
  double margin = 0.0;                             // Balance: m inside the polygon edges
  bool hold_start = true;                          // Hold: take the target from q_start
  Eigen::VectorXd joint_target;                    // JointTarget: a full joint vector (dof_count)
  double weight = 1.0;
  int priority = 0;
  JointSet joints;
  double tolerance = -1.0;                         // < 0: IkOptions::tolerance (or angle_tolerance)
  bool is_support = false;                         // a planted contact or balance (what a collision filter must keep)

  // Builders (sites by name; throw std::out_of_range on unknown names).
  static IkConstraint point_to_point(const Figure& f, const std::string& site, const Eigen::Vector3d& goal,
                                     JointSet joints = {}, int priority = 0, double weight = 1.0);
  static IkConstraint orientation(const Figure& f, const std::string& segment, const Eigen::Matrix3d& goal,
                                  JointSet joints = {}, int priority = 0, double weight = 1.0);
  static IkConstraint point_to_plane(const Figure& f, const std::string& site, const Eigen::Vector3d& plane_point,
                                     const Eigen::Vector3d& plane_normal, JointSet joints = {},
                                     int priority = 0, double weight = 1.0);
  static IkConstraint balance(std::vector<Eigen::Vector2d> support, double margin, JointSet joints = {},
                              int priority = 0, double weight = 1.0);
  static IkConstraint hold(const Figure& f, const std::string& site, JointSet joints = {}, int priority = 0,
                           double weight = 1.0);
  /// Pulls the DOFs of `joints` (all or a DOF list; not a chain) toward q_target's values.
  static IkConstraint toward_joints(Eigen::VectorXd q_target, JointSet joints = {}, int priority = 1,
                                   double weight = 1.0);
};

/// Whether two constraints are the same in every field (dynamic vectors of different sizes are
/// unequal; a NaN is unequal to everything, itself included). The collision filter's
/// repeated-frame memo (collision_filter.cpp) reuses an answer only when every constraint compares
/// equal, so a field added to IkConstraint must be compared here too (ik.cpp).
bool operator==(const IkConstraint& a, const IkConstraint& b);

struct IkOptions {
  int max_iterations = 100;
  double tolerance = 1e-4;          // m: position residual for convergence
  double angle_tolerance = 1e-3;    // rad: orientation residual
  double damping = 1e-3;            // damped least squares lambda (m)
  double max_step = 0.2;            // rad (or m): largest change of any DOF per iteration
  double max_task_step = 0.1;       // m: largest position error used per iteration
  double stall_step = 1e-9;         // stop (not converged) when the step norm falls below this
  /// Regularisation (0: off). Adds regularization * |q - reference|^2 (over the DOFs the
  /// constraints may move; rad^2, m^2 for the root's position) to the merit of the last (least
  /// important) priority level. It decides what the constraints leave free (redundant joints
  /// stay near the reference instead of wherever the iterations left them) and biases the
  /// constraints of that level by its small weight only. With it on, a solve does not stop when
  /// every constraint is within tolerance but when it is stationary (step_tolerance, stall
  /// tests, max_iterations), so its answer is a continuous function of its inputs.
  double regularization = 0.0;
  Eigen::VectorXd reference;        // the regulariser's target (size dof_count); empty: q_start
  double step_tolerance = 0.0;      // stop when an accepted step moves no DOF by more than this
  /// The inner step's arithmetic (PrioritizedStep::set_exact). false (default): exact, every
  /// level's J J^T formed per pinned set and factorised by LDLT, as solve_ik always did. true:
  /// J J^T once per iteration with pinned columns subtracted, Cholesky; the same step up to
  /// rounding and faster, but the unregularised per-frame IK is not well-posed (docs/kinematics.md)
  /// and a rounding change flips asserted planner outcomes, so only the regularised IK uses it.
  bool fast_step = false;
  /// A trust region per solve (0: off; m). No DOF may move from q_start by more than would carry
  /// the farthest point below it (a site or a segment origin, at q_start) this far: DOF i keeps
  /// within q_start[i] +- max_site_travel / r_i, r_i that point's distance from its axis (1 for
  /// the root's translations), intersected with the joint limits and held by the same active set.
  /// When several DOFs together still carry a site farther, the pose is scaled back to the bound
  /// and the region shrunk around it (up to 6 times per solve; after that a site may still end
  /// somewhat farther). A solve that needs more ends short, its constraints
  /// getting the best the bound allows; only a Balance that would end off its support (more than
  /// half its margin outside the shrunk polygon) widens the region again (x2, up to 8 times).
  /// The region is applied only when the unbounded answer moves a site farther than the travel
  /// (otherwise that answer is returned, IkResult::bounded = false). A person's speed times the
  /// frame time for the per-frame IK: TimelineOptions::max_site_speed (off by default;
  /// docs/kinematics.md, "A trust region per frame", sessions 13 and 14).
  double max_site_travel = 0.0;
  /// How a frame the trust region decides is solved (with max_site_travel). false: the bounded
  /// solve above. true (the timeline's speed limit, TimelineOptions::max_site_speed, session 16):
  /// a pursuit of the unbounded answer: that answer (or the iterate where the solve was stopped
  /// as too far) scaled back toward q_start until no site moves farther than the travel, then the
  /// supports (constraints with is_support: planted contacts, balance) restored near it by an
  /// unregularised solve inside the region; the bounded solve runs only when that loses a
  /// balance. About a third of the bounded solve's work (docs/kinematics.md, session 16).
  bool trust_pursuit = false;
  /// One-sided planes as inequalities of the step (0: off; m). Off, a one-sided PointToPlane gives
  /// a row only while it is violated (d < 0): a step ignores a plane it is about to cross, the next
  /// iterate is through it, and the solve chatters across it. On, every one-sided plane nearer than
  /// this (d < one_sided_band) gives the inequality row n.J dq >= -d, kept by the step's active set
  /// (PrioritizedStep, add_level with inequality flags): a step crosses no plane to first order.
  /// The collision filter's re-solve uses it (AvoidanceOptions::default_ik, session 15).
  double one_sided_band = 0.0;
};

struct IkResult {
  bool converged = false;
  int iterations = 0;
  Eigen::VectorXd q;                // final joint vector (within limits)
  bool bounded = false;             // the trust region (max_site_travel) decided the answer: the
                                    // unbounded solve would have moved a site farther
  std::vector<double> residual;     // per constraint, in input order: m (or rad for Orientation);
                                    // Balance: distance of the COM outside the shrunk polygon;
                                    // JointTarget: |q - target| (2-norm over its DOFs), rad
};

/// Solves from q_start. free_dofs (optional, size dof_count) further restricts every constraint
/// to those DOFs. data is left holding the forward kinematics of result.q. Throws
/// std::invalid_argument for constraints naming invalid segments/DOFs or a wrong-size q.
IkResult solve_ik(const Figure& figure, KinematicsData& data, const Eigen::VectorXd& q_start,
                  const std::vector<IkConstraint>& constraints, const IkOptions& options = {},
                  const std::vector<bool>* free_dofs = nullptr);

/// Residual of one constraint for the current state of data (same units as IkResult::residual).
/// A Hold with hold_start uses `target` as set (solve_ik fills it in a copy).
double constraint_residual(const Figure& figure, const KinematicsData& data, const IkConstraint& c);

/// Convex hull of floor points, counter-clockwise (for Balance support polygons).
std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> points);
/// Signed distance of p inside a CCW convex polygon (positive inside: distance to the nearest edge).
double polygon_inside_distance(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace posture
