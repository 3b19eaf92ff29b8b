// Prioritised damped-least-squares inverse kinematics with joint limits (active set).
//
// Each iteration linearises every constraint, then solves the priority levels in turn: level l
// minimises its own error with damped least squares inside the null space of all higher levels
// (PrioritizedStep: an orthonormal basis of their Jacobian rows, each level solved in row space).
// DOFs that would cross a limit are pinned at the limit and the step is re-solved without them.
// With IkOptions::regularization the last level also minimises the distance to a reference pose
// (a prior in its step, as PrioritizedStep::set_prior), and the solve runs to a stationary point
// instead of stopping at the first pose within the tolerances.
#include "posture/ik.hpp"
#include "posture/prioritized_step.hpp"
#include "posture/same_values.hpp"
#include "posture/site_travel.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

namespace posture {

std::vector<bool> JointSet::resolve(const Figure& figure, int segment) const {
  const int n = figure.dof_count();
  std::vector<bool> mask(n, kind == Kind::All);
  if (kind == Kind::Chain) {
    if (segment < 0 || segment >= figure.segment_count())
      throw std::invalid_argument("a joint chain needs the constraint's segment (balance has none; use all or a DOF list)");
    int top = figure.segment_index(up_to);
    if (top < 0) throw std::invalid_argument("joint chain: no segment '" + up_to + "' in figure '" + figure.name + "'");
    for (int s : figure.chain(segment, top)) {
      const Segment& seg = figure.segments[s];
      for (int k = 0; k < seg.dof_count(); ++k) mask[seg.first_dof + k] = true;
    }
  } else if (kind == Kind::Dofs) {
    for (const std::string& name : dofs) {
      int d = figure.dof_index(name);
      if (d < 0) throw std::invalid_argument("joint set: no DOF '" + name + "' in figure '" + figure.name + "'");
      mask[d] = true;
    }
  }
  return mask;
}

BodyPoint BodyPoint::of_site(const Figure& figure, const std::string& site_name) {
  const Site& s = figure.site(site_name);
  return {s.segment, s.position};
}

IkConstraint IkConstraint::point_to_point(const Figure& f, const std::string& site, const Eigen::Vector3d& goal,
                                          JointSet joints, int priority, double weight) {
  IkConstraint c;
  c.type = Type::PointToPoint;
  c.name = site + " to point";
  c.point = BodyPoint::of_site(f, site);
  c.target = goal;
  c.joints = std::move(joints);
  c.priority = priority;
  c.weight = weight;
  return c;
}

IkConstraint IkConstraint::orientation(const Figure& f, const std::string& segment, const Eigen::Matrix3d& goal,
                                       JointSet joints, int priority, double weight) {
  IkConstraint c;
  c.type = Type::Orientation;
  c.name = segment + " orientation";
  c.point = {f.segment(segment), Eigen::Vector3d::Zero()};
  c.rotation = goal;
  c.joints = std::move(joints);
  c.priority = priority;
  c.weight = weight;
  return c;
}

IkConstraint IkConstraint::point_to_plane(const Figure& f, const std::string& site, const Eigen::Vector3d& plane_point,
                                          const Eigen::Vector3d& plane_normal, JointSet joints, int priority,
                                          double weight) {
  IkConstraint c;
  c.type = Type::PointToPlane;
  c.name = site + " to plane";
  c.point = BodyPoint::of_site(f, site);
  c.target = plane_point;
  c.normal = plane_normal.normalized();
  c.joints = std::move(joints);
  c.priority = priority;
  c.weight = weight;
  return c;
}

IkConstraint IkConstraint::balance(std::vector<Eigen::Vector2d> support, double margin, JointSet joints, int priority,
                                   double weight) {
  IkConstraint c;
  c.type = Type::Balance;
  c.name = "balance";
  c.support = std::move(support);
  c.margin = margin;
  c.joints = std::move(joints);
  c.priority = priority;
  c.weight = weight;
  return c;
}

IkConstraint IkConstraint::hold(const Figure& f, const std::string& site, JointSet joints, int priority, double weight) {
  IkConstraint c;
  c.type = Type::Hold;
  c.name = site + " hold";
  c.point = BodyPoint::of_site(f, site);
  c.hold_start = true;
  c.joints = std::move(joints);
  c.priority = priority;
  c.weight = weight;
  return c;
}

IkConstraint IkConstraint::toward_joints(Eigen::VectorXd q_target, JointSet joints, int priority, double weight) {
  IkConstraint c;
  c.type = Type::JointTarget;
  c.name = "joint target";
  c.joint_target = std::move(q_target);
  c.joints = std::move(joints);
  c.priority = priority;
  c.weight = weight;
  return c;
}

std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

double polygon_inside_distance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  const std::size_t m = poly.size();
  if (m == 0) return -std::numeric_limits<double>::infinity();
  if (m == 1) return -(p - poly[0]).norm();
  double inside = std::numeric_limits<double>::infinity();
  bool out = false;
  double outside = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % m];
    const Eigen::Vector2d e = b - a;
    const double len = e.norm();
    if (len < 1e-15) continue;
    const Eigen::Vector2d n(-e.y() / len, e.x() / len);  // inward for CCW
    const double d = n.dot(p - a);
    if (d < 0) out = true;
    inside = std::min(inside, d);
    const double t = std::clamp((p - a).dot(e) / (len * len), 0.0, 1.0);
    outside = std::min(outside, (p - (a + t * e)).norm());
  }
  if (m == 2) return -outside;
  return out ? -outside : inside;
}

namespace {

constexpr double kLevelSlack = 1e-6;

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& current, const Eigen::Matrix3d& goal) {
  Eigen::AngleAxisd aa(goal * current.transpose());
  return aa.angle() * aa.axis();
}

// Which local axis is constrained for a single-axis orientation (-1: full rotation).
int single_axis(const IkConstraint& c) {
  int count = (c.axes.array() != 0).count();
  if (count == 0) throw std::invalid_argument("orientation constraint '" + c.name + "' constrains no axis");
  if (count >= 2) return -1;
  for (int i = 0; i < 3; ++i)
    if (c.axes[i] != 0) return i;
  return -1;
}

struct Prepared {
  IkConstraint c;
  std::vector<bool> mask;
  std::vector<Eigen::Vector2d> hull;  // balance: CCW polygon
  int axis = -1;                      // orientation: single axis or -1
  double tolerance = 0.0;
  std::vector<int> columns;           // reduced columns (indices into cols) this constraint may move
};

// Residual of a prepared constraint in the current state.
double residual(const Figure& f, const KinematicsData& data, const Prepared& p) {
  const IkConstraint& c = p.c;
  switch (c.type) {
    case IkConstraint::Type::PointToPoint:
    case IkConstraint::Type::Hold:
      return (world_point(data, c.point.segment, c.point.local) - c.target).norm();
    case IkConstraint::Type::PointToPlane: {
      double d = c.normal.dot(world_point(data, c.point.segment, c.point.local) - c.target);
      return c.one_sided ? std::max(0.0, -d) : std::abs(d);
    }
    case IkConstraint::Type::Orientation: {
      const Eigen::Matrix3d& R = data.world[c.point.segment].linear();
      if (p.axis < 0) return rotation_error(R, c.rotation).norm();
      Eigen::Vector3d u = R.col(p.axis), v = c.rotation.col(p.axis);
      return std::atan2(u.cross(v).norm(), u.dot(v));
    }
    case IkConstraint::Type::Balance: {
      Eigen::Vector2d com = center_of_mass(f, data).head<2>();
      return std::max(0.0, p.c.margin - polygon_inside_distance(p.hull, com));
    }
    case IkConstraint::Type::JointTarget: {
      double sum = 0.0;
      for (std::size_t d = 0; d < p.mask.size(); ++d)
        if (p.mask[d]) {
          const double e = data.q[static_cast<Eigen::Index>(d)] - c.joint_target[static_cast<Eigen::Index>(d)];
          sum += e * e;
        }
      return std::sqrt(sum);
    }
  }
  return 0.0;
}

Eigen::Vector3d clamp_norm(const Eigen::Vector3d& v, double max) {
  double n = v.norm();
  return n > max ? Eigen::Vector3d(v * (max / n)) : v;
}

}  // namespace

double constraint_residual(const Figure& figure, const KinematicsData& data, const IkConstraint& c) {
  Prepared p{c, {}, {}, -1, 0.0, {}};
  if (c.type == IkConstraint::Type::Balance) p.hull = convex_hull_2d(c.support);
  if (c.type == IkConstraint::Type::Orientation) p.axis = single_axis(c);
  if (c.type == IkConstraint::Type::JointTarget) {
    if (c.joint_target.size() != figure.dof_count())
      throw std::invalid_argument("joint target '" + c.name + "' needs a joint vector of the figure's size");
    p.mask = c.joints.resolve(figure, -1);
  }
  return residual(figure, data, p);
}

namespace {

// The trust region of a solve (IkOptions::max_site_travel): each DOF stays within centre +- half.
// At most this many shrinks of the trust region in one solve, each to the scaled-back step but no
// smaller than kShrinkFloor of a DOF's bound times the scale (measured over the 18 arcs at 30 fps,
// session 13: floors 0.25 and 0.5 left 2-4 more arcs over the bound than 0.1).
constexpr int kTrustShrinks = 6;
constexpr double kShrinkFloor = 0.1;
// A bounded solve creeps along the region's faces at high damping (its steps of 1e-5 rad, every
// other trial rejected): an accepted step that needed a damping of at least kCreepDamping counts
// as no progress for the stall test (session 14: of 68 bounded solves in Stand -> Prone, 31 ran
// to the 30-iteration cap that way).
constexpr double kCreepDamping = 1.0;
// The unbounded solve that comes first stops once a site is this many times the travel away: the
// bounded solve will be needed (session 14: 2,186 -> 1,613 unbounded iterations in Stand -> Prone).
constexpr double kWatchFactor = 1.5;
// IkOptions::trust_pursuit: scalings of the unbounded answer toward the centre (each by the travel
// over the farthest site's move) before its supports are restored.
constexpr int kPursuitScalings = 6;

struct TrustRegion {
  Eigen::VectorXd centre, half;
  double travel = 0.0;                  // IkOptions::max_site_travel
  std::vector<Eigen::Vector3d> sites;   // every site at the centre
  int shrinks = 0;                      // shrinks left (below)
};

// Shrinks DOF d's half width around a step that moved it `step`, scaled back by alpha: to alpha
// times what it moved, but at least alpha * kShrinkFloor of its bound, so that the DOFs that had
// not moved can still correct the supports.
void shrink_dof(TrustRegion& box, int d, double alpha, double step) {
  box.half[d] = std::min(box.half[d], alpha * std::max(std::abs(step), kShrinkFloor * box.half[d]));
}

// An unbounded solve watched for a site going farther than `distance` from `sites`: it then stops
// (`tripped`), since the bounded solve will be needed and the rest of it would be wasted.
struct Watch {
  const std::vector<Eigen::Vector3d>* sites = nullptr;
  double distance = 0.0;
  bool tripped = false;
};

// Half widths of the trust region at the pose of `data`: max_site_travel over each DOF's lever arm,
// the largest distance of a point below the DOF (a site or a segment origin) from its axis (1 for a
// prismatic DOF); infinite for a DOF that carries no point.
Eigen::VectorXd trust_half_widths(const Figure& figure, const KinematicsData& data, double travel) {
  const int n = figure.dof_count();
  Eigen::VectorXd lever = Eigen::VectorXd::Zero(n);
  auto reach = [&](int segment, const Eigen::Vector3d& p) {
    for (int s = segment; s >= 0; s = figure.segments[s].parent) {
      const Segment& seg = figure.segments[s];
      for (int i = 0; i < seg.dof_count(); ++i) {
        const int d = seg.first_dof + i;
        const double r =
            seg.joint.dofs[i].type == Dof::Type::Prismatic ? 1.0 : data.axis[d].cross(p - data.anchor[d]).norm();
        lever[d] = std::max(lever[d], r);
      }
    }
  };
  for (const Site& site : figure.sites) reach(site.segment, data.world[site.segment] * site.position);
  for (int s = 0; s < figure.segment_count(); ++s) reach(s, data.world[s].translation());
  Eigen::VectorXd half(n);
  for (int d = 0; d < n; ++d)
    half[d] = lever[d] > 0.0 ? travel / lever[d] : std::numeric_limits<double>::infinity();
  return half;
}

IkResult solve_from(const Figure& figure, KinematicsData& data, const Eigen::VectorXd& q_start,
                    const std::vector<IkConstraint>& constraints, const IkOptions& options,
                    const std::vector<bool>* free_dofs, TrustRegion* box, Watch* watch = nullptr) {
  const int n = figure.dof_count();
  if (q_start.size() != n) throw std::invalid_argument("solve_ik: q_start has the wrong size");
  if (free_dofs && static_cast<int>(free_dofs->size()) != n) throw std::invalid_argument("solve_ik: free_dofs has the wrong size");

  Eigen::VectorXd q = figure.clamp(q_start);
  forward_kinematics(figure, data, q);

  // Prepare constraints: masks, hulls, hold targets, tolerances.
  std::vector<Prepared> prep;
  prep.reserve(constraints.size());
  std::vector<bool> any(n, false);
  for (const IkConstraint& c : constraints) {
    Prepared p{c, {}, {}, -1, 0.0, {}};
    const bool needs_point = c.type != IkConstraint::Type::Balance && c.type != IkConstraint::Type::JointTarget;
    if (c.type == IkConstraint::Type::JointTarget && c.joint_target.size() != n)
      throw std::invalid_argument("IK joint target '" + c.name + "' needs a joint vector of " + std::to_string(n) +
                                  " entries");
    if (needs_point && (c.point.segment < 0 || c.point.segment >= figure.segment_count()))
      throw std::invalid_argument("IK constraint '" + c.name + "' names no valid segment");
    if (!(c.weight > 0) || !std::isfinite(c.weight))
      throw std::invalid_argument("IK constraint '" + c.name + "' needs a positive weight");
    p.mask = c.joints.resolve(figure, needs_point ? c.point.segment : -1);
    if (free_dofs)
      for (int i = 0; i < n; ++i) p.mask[i] = p.mask[i] && (*free_dofs)[i];
    for (int i = 0; i < n; ++i) any[i] = any[i] || p.mask[i];
    if (c.type == IkConstraint::Type::Hold && c.hold_start)
      p.c.target = world_point(data, c.point.segment, c.point.local);
    if (c.type == IkConstraint::Type::Balance) {
      p.hull = convex_hull_2d(c.support);
      if (p.hull.empty()) throw std::invalid_argument("balance constraint needs a support polygon");
    }
    if (c.type == IkConstraint::Type::Orientation) p.axis = single_axis(c);
    if (c.type == IkConstraint::Type::PointToPlane) p.c.normal.normalize();
    p.tolerance = c.tolerance >= 0 ? c.tolerance
                  : c.type == IkConstraint::Type::Orientation ? options.angle_tolerance
                                                              : options.tolerance;
    prep.push_back(std::move(p));
  }

  // Reduced column space: only DOFs some constraint may move.
  std::vector<int> cols;
  for (int i = 0; i < n; ++i)
    if (any[i]) cols.push_back(i);
  const int k = static_cast<int>(cols.size());
  for (Prepared& p : prep)
    for (int j = 0; j < k; ++j)
      if (p.mask[cols[j]]) p.columns.push_back(j);

  // Constraints that may move only some of the columns (a chain, a DOF list) see the other
  // columns' motion as a motion of their base: their step ignores it (zero Jacobian columns), so
  // the regularised solve judges a step by what each constraint's own columns do to it (below).
  struct PartialGroup {
    std::vector<int> columns;  // the reduced columns of the group's mask
    std::vector<int> ids;      // its constraints
  };
  std::vector<PartialGroup> partial;
  for (std::size_t i = 0; i < prep.size(); ++i) {
    if (static_cast<int>(prep[i].columns.size()) == k) continue;
    auto g = std::find_if(partial.begin(), partial.end(), [&](const PartialGroup& x) { return x.columns == prep[i].columns; });
    if (g == partial.end()) partial.push_back({prep[i].columns, {static_cast<int>(i)}});
    else g->ids.push_back(static_cast<int>(i));
  }

  std::map<int, std::vector<int>> levels;  // priority -> constraint indices
  for (std::size_t i = 0; i < prep.size(); ++i) levels[prep[i].c.priority].push_back(static_cast<int>(i));

  IkResult result;
  result.residual.assign(prep.size(), 0.0);
  auto evaluate = [&]() {
    bool ok = true;
    for (std::size_t i = 0; i < prep.size(); ++i) {
      result.residual[i] = residual(figure, data, prep[i]);
      ok = ok && result.residual[i] <= prep[i].tolerance;
    }
    return ok;
  };

  Eigen::Matrix3Xd Jp(3, n), Jc(3, n);
  Eigen::MatrixXd Jl(0, k);  // k columns even before a row (a level of satisfied one-sided planes has none)
  Eigen::VectorXd el, dq(k);
  // Workspaces of linearise (session 16: kept, not allocated per constraint and iteration).
  Eigen::MatrixXd row_ws, rows_ws;
  Eigen::VectorXd e1_ws(1), err_ws;

  // Append the rows of one constraint (full Jacobian J_rows over cols, masked) to Jl / el.
  // Rows of the level being built: Jl.topRows(rcount), el.head(rcount) (capacity grows as needed).
  // With IkOptions::one_sided_band, inequality[r] flags the level's rows that are one-sided planes.
  Eigen::Index rcount = 0;
  const bool inequalities = options.one_sided_band > 0.0;
  std::vector<char> inequality;
  // rows / err: any dense matrix and vector (Matrix3Xd, a block, a kept workspace: no temporary
  // MatrixXd per constraint; the values copied are the same).
  auto append = [&](const Prepared& p, const auto& rows, const auto& err, bool one_sided = false) {
    const double w = std::sqrt(p.c.weight);
    const Eigen::Index r0 = rcount, m = rows.rows();
    if (Jl.rows() < r0 + m) {
      Jl.conservativeResize(std::max<Eigen::Index>(2 * Jl.rows(), r0 + m), k);
      el.conservativeResize(Jl.rows());
    }
    Jl.middleRows(r0, m).setZero();
    for (int j : p.columns) Jl.block(r0, j, m, 1) = w * rows.col(cols[j]);
    el.segment(r0, m) = w * err;
    rcount += m;
    if (inequalities) inequality.resize(static_cast<std::size_t>(rcount), one_sided ? 1 : 0);
  };

  auto linearise = [&](const Prepared& p) {
    const IkConstraint& c = p.c;
    switch (c.type) {
      case IkConstraint::Type::PointToPoint:
      case IkConstraint::Type::Hold: {
        point_jacobian(figure, data, c.point.segment, c.point.local, Jp);
        Eigen::Vector3d e = clamp_norm(c.target - world_point(data, c.point.segment, c.point.local), options.max_task_step);
        append(p, Jp, e);
        break;
      }
      case IkConstraint::Type::PointToPlane: {
        const double d = c.normal.dot(world_point(data, c.point.segment, c.point.local) - c.target);
        const bool inequality_row = c.one_sided && inequalities;
        if (c.one_sided && d >= (inequality_row ? options.one_sided_band : 0.0)) break;
        point_jacobian(figure, data, c.point.segment, c.point.local, Jp);
        row_ws.noalias() = c.normal.transpose() * Jp;
        e1_ws[0] = std::clamp(-d, -options.max_task_step, options.max_task_step);
        append(p, row_ws, e1_ws, inequality_row);
        break;
      }
      case IkConstraint::Type::Orientation: {
        const auto J6 = frame_jacobian(figure, data, c.point.segment);
        const Eigen::Matrix3d& R = data.world[c.point.segment].linear();
        if (p.axis < 0) {
          Eigen::Vector3d e = clamp_norm(rotation_error(R, c.rotation), 0.5);
          append(p, J6.bottomRows<3>(), e);
        } else {
          const Eigen::Vector3d u = R.col(p.axis), v = c.rotation.col(p.axis);
          Eigen::Vector3d axis = u.cross(v);
          const double s = axis.norm();
          const double angle = std::atan2(s, u.dot(v));
          Eigen::Vector3d e = Eigen::Vector3d::Zero();
          if (s > 1e-12) e = axis / s * std::min(angle, 0.5);
          else if (angle > 1.0) e = u.unitOrthogonal() * 0.5;  // opposite: any perpendicular axis
          Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
          rows_ws.noalias() = P * J6.bottomRows<3>();
          err_ws.noalias() = P * e;
          append(p, rows_ws, err_ws);
        }
        break;
      }
      case IkConstraint::Type::Balance: {
        const Eigen::Vector2d com = data.com.head<2>();
        com_jacobian(figure, data, Jc);
        const auto& h = p.hull;
        const std::size_t m = h.size();
        for (std::size_t i = 0; i < m && m >= 3; ++i) {
          const Eigen::Vector2d a = h[i], e2 = h[(i + 1) % m] - a;
          const double len = e2.norm();
          if (len < 1e-12) continue;
          const Eigen::Vector2d nn(-e2.y() / len, e2.x() / len);
          const double viol = c.margin - nn.dot(com - a);
          if (viol <= 0) continue;
          row_ws.noalias() = nn.transpose() * Jc.topRows<2>();
          e1_ws[0] = std::min(viol, options.max_task_step);
          append(p, row_ws, e1_ws);
        }
        if (m < 3) {  // point or segment support: pull the COM onto it
          Eigen::Vector2d target = h[0];
          if (m == 2) {
            const Eigen::Vector2d e2 = h[1] - h[0];
            target = h[0] + std::clamp((com - h[0]).dot(e2) / e2.squaredNorm(), 0.0, 1.0) * e2;
          }
          Eigen::Vector2d e = target - com;
          if (e.norm() > options.max_task_step) e *= options.max_task_step / e.norm();
          append(p, Jc.topRows<2>(), e);
        }
        break;
      }
      case IkConstraint::Type::JointTarget: {
        // One row per DOF it may move (the identity over the reduced columns).
        const double w = std::sqrt(c.weight);
        const Eigen::Index r0 = rcount, m = static_cast<Eigen::Index>(p.columns.size());
        if (m == 0) break;
        if (Jl.rows() < r0 + m) {
          Jl.conservativeResize(std::max<Eigen::Index>(2 * Jl.rows(), r0 + m), k);
          el.conservativeResize(Jl.rows());
        }
        Jl.middleRows(r0, m).setZero();
        for (Eigen::Index r = 0; r < m; ++r) {
          const int j = p.columns[static_cast<std::size_t>(r)];
          Jl(r0 + r, j) = w;
          el[r0 + r] = w * std::clamp(c.joint_target[cols[j]] - data.q[cols[j]], -options.max_step, options.max_step);
        }
        rcount += m;
        if (inequalities) inequality.resize(static_cast<std::size_t>(rcount), 0);
        break;
      }
    }
  };

  // The regulariser's target (IkOptions::regularization): options.reference, or where the solve starts.
  const double mu = options.regularization;
  const bool optimise = mu > 0.0;
  if (optimise && options.reference.size() != 0 && options.reference.size() != n)
    throw std::invalid_argument("solve_ik: options.reference has the wrong size");
  const Eigen::VectorXd toward = optimise && options.reference.size() == n ? figure.clamp(options.reference) : q;
  auto regulariser = [&]() {
    if (!optimise) return 0.0;
    double sum = 0.0;
    for (int j = 0; j < k; ++j) sum += (data.q[cols[j]] - toward[cols[j]]) * (data.q[cols[j]] - toward[cols[j]]);
    return mu * sum;
  };

  // Step acceptance compares priority levels lexicographically: a level whose constraints are all
  // (nearly) met before and after counts as unchanged; otherwise the first level that changes
  // must improve. The regulariser belongs to the last level's merit (and is never "met").
  std::vector<int> level_of(prep.size(), 0);
  {
    int l = 0;
    for (auto& [prio, ids] : levels) {
      for (int id : ids) level_of[id] = l;
      ++l;
    }
  }
  const int level_count = static_cast<int>(levels.size());
  struct LevelMerit {
    double value = 0.0;
    bool satisfied = true;
  };
  auto merit = [&]() {
    std::vector<LevelMerit> m(level_count);
    for (std::size_t i = 0; i < prep.size(); ++i) {
      m[level_of[i]].value += prep[i].c.weight * result.residual[i] * result.residual[i];
      // "satisfied" with slack, so that a met level can absorb the second-order drift of the
      // steps taken for lower levels (it is corrected again by the next linearisation)
      m[level_of[i]].satisfied = m[level_of[i]].satisfied && result.residual[i] <= 10.0 * prep[i].tolerance;
    }
    if (level_count > 0) m.back().value += regulariser();
    return m;
  };
  auto better = [&](const std::vector<LevelMerit>& now, const std::vector<LevelMerit>& before) {
    for (int l = 0; l < level_count; ++l) {
      // The regularised last level is judged by its value alone (a threshold would make the
      // answer jump where a residual crosses it).
      const bool by_value = optimise && l + 1 == level_count;
      if (now[l].satisfied && before[l].satisfied && !by_value) continue;
      if (now[l].satisfied != before[l].satisfied && !by_value) return now[l].satisfied;
      // An unmet level at its least-squares compromise changes only to second order when a lower
      // level moves in its null space: a relative change below kLevelSlack leaves the decision to
      // the next level (otherwise a lower level never moves while a higher one cannot be met).
      const double slack = l + 1 < level_count ? kLevelSlack * std::max(now[l].value, before[l].value) : 0.0;
      if (now[l].value < before[l].value - slack) return true;
      if (now[l].value > before[l].value + slack) return false;
    }
    return false;
  };

  std::vector<Eigen::MatrixXd> Js;
  std::vector<Eigen::VectorXd> es;
  std::vector<std::vector<char>> flags;  // per level: its inequality rows (one_sided_band)
  // The inner step (PrioritizedStep): `levels_step` holds this iteration's linearisation (Js, es)
  // with the regulariser's prior on the last level, `restore_step` the Gauss-Newton restore of
  // met levels (no prior); every trial of an iteration is solved from them.
  PrioritizedStep levels_step, restore_step;
  Eigen::VectorXd base(k), lo(k), hi(k), toward_cols(k);
  for (int j = 0; j < k; ++j) {
    lo[j] = figure.q_min()[cols[j]];
    hi[j] = figure.q_max()[cols[j]];
    toward_cols[j] = toward[cols[j]];
  }
  if (box)  // the trust region, intersected with the limits
    for (int j = 0; j < k; ++j) {
      lo[j] = std::max(lo[j], box->centre[cols[j]] - box->half[cols[j]]);
      hi[j] = std::min(hi[j], box->centre[cols[j]] + box->half[cols[j]]);
    }
  // Clamps a trial pose into the limits (and the trust region); q outside cols never moves.
  auto clamp_box = [&](Eigen::VectorXd& x) {
    for (int j = 0; j < k; ++j) x[cols[j]] = std::clamp(x[cols[j]], lo[j], hi[j]);
  };
  auto load = [&](PrioritizedStep& step, bool prior) {
    step.reset(k);
    step.set_exact(!options.fast_step);
    for (std::size_t l = 0; l < Js.size(); ++l) {
      if (inequalities) step.add_level(Js[l], es[l], flags[l]);
      else step.add_level(Js[l], es[l]);
    }
    if (prior && optimise) step.set_prior(mu, toward_cols);
  };
  // One prioritised damped least-squares step from q, limited to max_step per DOF.
  auto compute_step = [&](PrioritizedStep& step, double lambda2, std::size_t level_limit) {
    for (int j = 0; j < k; ++j) base[j] = q[cols[j]];
    dq = step.solve(lambda2, level_limit, base, lo, hi);
    const double biggest = dq.size() ? dq.cwiseAbs().maxCoeff() : 0.0;
    if (biggest > options.max_step) dq *= options.max_step / biggest;
  };

  int it = 0;
  bool converged = evaluate();
  std::vector<LevelMerit> current = merit();
  // A trial pose: data, result.residual and converged are left at q_new, and the merit returned
  // is the one the step is judged by. Regularised, a constraint that may move only some columns
  // counts with its residual at q_old moved by those columns alone: the step's linear model
  // (zero Jacobian columns elsewhere) is then exact to first order, so a step is a descent
  // direction of this merit and the solve converges to the point where each constraint is
  // stationary in its own joints. (Judged by the plain merit instead, the steps predicted wrong
  // by the other columns' motion of the constraint's base are rejected and the damping
  // oscillates, never reaching a stationary point.)
  std::vector<double> own(prep.size(), 0.0);
  std::vector<double> actual;  // the true residuals while the judged ones are in result.residual
  Eigen::VectorXd q_mix;
  auto trial = [&](const Eigen::VectorXd& q_new, const Eigen::VectorXd& q_from) {
    const bool split = optimise && !partial.empty();
    if (split)
      for (const PartialGroup& g : partial) {
        q_mix = q_from;
        for (int j : g.columns) q_mix[cols[j]] = q_new[cols[j]];
        forward_kinematics(figure, data, q_mix);
        for (int id : g.ids) own[id] = residual(figure, data, prep[id]);
      }
    forward_kinematics(figure, data, q_new);
    converged = evaluate();
    if (!split) return merit();
    actual.assign(result.residual.begin(), result.residual.end());
    for (const PartialGroup& g : partial)
      for (int id : g.ids) result.residual[id] = own[id];
    std::vector<LevelMerit> judged = merit();
    result.residual.swap(actual);
    return judged;
  };
  double lambda = options.damping;
  int slow = 0;
  const double lambda_max = 1e3;
  while ((optimise || !converged) && it < options.max_iterations && k > 0) {
    ++it;
    // Linearise all levels once per iteration.
    Js.clear();
    es.clear();
    flags.clear();
    for (auto& [prio, ids] : levels) {
      rcount = 0;
      inequality.clear();
      for (int id : ids) linearise(prep[id]);
      Js.push_back(Jl.topRows(rcount));
      es.push_back(el.head(rcount));
      flags.push_back(inequality);
    }
    load(levels_step, true);
    // Levenberg-Marquardt style acceptance: if the full step does not improve the levels in
    // order, try correcting only the levels up to the first unmet one, then raise the damping.
    std::size_t first_unmet = 0;
    while (first_unmet < current.size() && current[first_unmet].satisfied) ++first_unmet;
    const Eigen::VectorXd q_old = q;
    const std::vector<LevelMerit> before_step = current;
    const std::vector<double> residual_old = result.residual;
    const std::size_t restore_levels = optimise ? std::min(first_unmet + 1, Js.size()) : first_unmet;
    std::vector<LevelMerit> judged;  // the accepted step's merit as judged (trial)
    bool accepted = false;
    double moved = 0.0;
    while (true) {
      std::vector<std::size_t> limits{Js.size()};
      if (first_unmet + 1 < Js.size()) limits.push_back(first_unmet + 1);
      for (std::size_t limit : limits) {
        compute_step(levels_step, lambda * lambda, limit);
        Eigen::VectorXd q_new = q_old;
        for (int j = 0; j < k; ++j) q_new[cols[j]] += dq[j];
        clamp_box(q_new);
        moved = (q_new - q_old).norm();
        std::vector<LevelMerit> m = trial(q_new, q_old);
        const bool done = converged && !optimise;
        if (!done && limit == Js.size() && restore_levels > 0 && !better(m, current)) {
          // The step broke levels that were met (second-order drift): restore them with up to two
          // Gauss-Newton corrections of those levels only, then judge the corrected step.
          // Regularised, the constraints met before the step in the first unmet level are restored
          // too (a second-order correction: planted contacts in a closed chain, the balance edges
          // a step pushes the COM across), so that a long step toward an unmet goal is kept
          // instead of shortened by the damping until its drift no longer matters.
          auto saved_J = std::move(Js);
          auto saved_e = std::move(es);
          auto saved_flags = std::move(flags);
          for (int pass = 0; pass < 2; ++pass) {
            Js.clear();
            es.clear();
            flags.clear();
            std::size_t l = 0;
            for (auto& [prio, ids] : levels) {
              if (l >= restore_levels) break;
              rcount = 0;
              inequality.clear();
              for (int id : ids)
                if (l < first_unmet || residual_old[id] <= 10.0 * prep[id].tolerance) linearise(prep[id]);
              ++l;
              Js.push_back(Jl.topRows(rcount));
              es.push_back(el.head(rcount));
              flags.push_back(inequality);
            }
            const Eigen::VectorXd q_base = q;
            q = q_new;  // compute_step measures limits from q
            load(restore_step, false);
            compute_step(restore_step, options.damping * options.damping, restore_levels);
            q = q_base;
            for (int j = 0; j < k; ++j) q_new[cols[j]] += dq[j];
            clamp_box(q_new);
            m = trial(q_new, q_old);
            if ((converged && !optimise) || better(m, current)) break;
          }
          Js = std::move(saved_J);
          es = std::move(saved_e);
          flags = std::move(saved_flags);
          moved = (q_new - q_old).norm();
        }
        if ((converged && !optimise) || better(m, current)) {
          q = q_new;
          judged = std::move(m);
          current = optimise && !partial.empty() ? merit() : judged;  // data is at q_new
          accepted = true;
          break;
        }
      }
      if (accepted) {
        lambda = std::max(options.damping, lambda * 0.3);
        break;
      }
      if (lambda >= lambda_max || moved < options.stall_step) break;
      lambda = std::min(lambda_max, lambda * 10.0);
    }
    if (!accepted) {  // no step lowers the merit: a local minimum (or an unreachable goal)
      q = q_old;
      forward_kinematics(figure, data, q);
      converged = evaluate();
      break;
    }
    if (watch && largest_site_move(figure, data, *watch->sites) > watch->distance) {  // data: the FK of q
      watch->tripped = true;
      break;
    }
    if (box && box->shrinks > 0) {
      // The trust region bounds each DOF alone; a site moved by several can still go farther
      // than max_site_travel. Then the pose is scaled back toward the centre until the farthest
      // site is at the bound, and the region shrunk around the scaled step (each DOF to alpha
      // times what it moved, but at least alpha * kShrinkFloor of its bound, so that the DOFs
      // that had not moved can still correct the supports), and the solve goes on inside it.
      const double far = largest_site_move(figure, data, box->sites);  // data: the FK of q
      if (far > box->travel * (1.0 + 1e-3)) {
        const double alpha = box->travel / far;
        --box->shrinks;
        for (int j = 0; j < k; ++j) {
          const int d = cols[j];
          const double from = box->centre[d], step = q[d] - from;
          shrink_dof(*box, d, alpha, step);
          lo[j] = std::max(figure.q_min()[d], from - box->half[d]);
          hi[j] = std::min(figure.q_max()[d], from + box->half[d]);
          q[d] = std::clamp(from + alpha * step, lo[j], hi[j]);
        }
        forward_kinematics(figure, data, q);
        converged = evaluate();
        current = merit();
        slow = 0;
        continue;
      }
    }
    if (moved < options.stall_step) break;
    // Stationary: the accepted step moved no DOF by more than step_tolerance.
    if ((q - q_old).cwiseAbs().maxCoeff() < options.step_tolerance) break;
    // Stalled: no unmet level (nor the regularised last one) has improved by more than a
    // relative 1e-8 (or, bounded, the step needed kCreepDamping), three times running.
    bool progress = false;
    for (std::size_t l = 0; l < current.size(); ++l)
      if (!before_step[l].satisfied || !current[l].satisfied || (optimise && l + 1 == current.size()))
        progress = progress || before_step[l].value - judged[l].value > 1e-8 * before_step[l].value;
    if (box && lambda >= kCreepDamping) progress = false;  // creeping along the region's faces
    slow = progress ? 0 : slow + 1;
    if (slow >= 3) break;
  }
  result.converged = converged;
  result.iterations = it;
  result.q = q;
  return result;
}

// Whether the trust region has not cost a balance: each Balance constraint ends with the COM no
// more than half its margin (at least 10x the tolerance) outside its shrunk polygon, i.e. still
// over the support. (A contact can always be kept by not moving; a balance cannot when its
// polygon has shrunk past the COM, e.g. a support unloading.)
bool balance_holds(const std::vector<IkConstraint>& constraints, const IkOptions& options, const IkResult& r) {
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const IkConstraint& c = constraints[i];
    if (c.type != IkConstraint::Type::Balance) continue;
    const double tol = c.tolerance >= 0 ? c.tolerance : options.tolerance;
    if (r.residual[i] > std::max(10.0 * tol, 0.5 * c.margin)) return false;
  }
  return true;
}

// IkOptions::trust_pursuit: the unbounded answer `toward` scaled back toward the region's centre
// until no site moves farther than the travel (a few passes: sites move nonlinearly with the
// scale), then the supports restored near it inside the region (an unregularised solve, stopping
// once they are met). The result's residuals are every constraint's, the holds measured from the
// centre. Empty when the restored pose loses a balance (the bounded solve decides then).
std::optional<IkResult> pursue(const Figure& figure, KinematicsData& data, const TrustRegion& box,
                               const IkResult& toward, const std::vector<IkConstraint>& constraints,
                               const IkOptions& options, const std::vector<bool>* free_dofs) {
  Eigen::VectorXd q = toward.q;
  for (int pass = 0; pass < kPursuitScalings; ++pass) {
    forward_kinematics(figure, data, q);
    const double far = largest_site_move(figure, data, box.sites);
    if (far <= box.travel * (1.0 + 1e-3)) break;
    q = box.centre + (box.travel / far) * (q - box.centre);
  }
  // The holds keep their targets of the centre (the start of the frame), not of q.
  std::vector<IkConstraint> held = constraints, supports;
  forward_kinematics(figure, data, box.centre);
  for (IkConstraint& c : held) {
    if (c.type == IkConstraint::Type::Hold && c.hold_start) {
      c.target = world_point(data, c.point.segment, c.point.local);
      c.hold_start = false;
    }
    if (c.is_support) supports.push_back(c);
  }
  IkResult r;
  r.q = q;
  int iterations = toward.iterations;
  if (!supports.empty()) {
    IkOptions restore = options;
    restore.regularization = 0.0;
    restore.step_tolerance = 0.0;
    restore.reference.resize(0);
    // The region around the centre, wide enough to hold the scaled pose.
    TrustRegion region = box;
    region.half = region.half.cwiseMax((q - box.centre).cwiseAbs());
    region.shrinks = kTrustShrinks;
    r = solve_from(figure, data, q, supports, restore, free_dofs, &region);
    iterations += r.iterations;
  }
  forward_kinematics(figure, data, r.q);
  IkResult out;
  out.q = r.q;
  out.iterations = iterations;
  out.bounded = true;
  out.converged = true;
  out.residual.reserve(held.size());
  for (const IkConstraint& c : held) {
    out.residual.push_back(constraint_residual(figure, data, c));
    const double tol = c.tolerance >= 0 ? c.tolerance
                       : c.type == IkConstraint::Type::Orientation ? options.angle_tolerance
                                                                   : options.tolerance;
    out.converged = out.converged && out.residual.back() <= tol;
  }
  if (!balance_holds(constraints, options, out)) return std::nullopt;
  return out;
}

}  // namespace

IkResult solve_ik(const Figure& figure, KinematicsData& data, const Eigen::VectorXd& q_start,
                  const std::vector<IkConstraint>& constraints, const IkOptions& options,
                  const std::vector<bool>* free_dofs) {
  if (!(options.max_site_travel > 0.0)) return solve_from(figure, data, q_start, constraints, options, free_dofs, nullptr);
  if (q_start.size() != figure.dof_count()) throw std::invalid_argument("solve_ik: q_start has the wrong size");
  // The trust region (IkOptions::max_site_travel). Most frames do not need it: the unbounded
  // answer is taken when no site moves farther than the travel (watched: it stops early once a
  // site is kWatchFactor times the travel away). Otherwise the solve starts again from q_start
  // bounded around it, shrunk inside the solve while some site goes farther than the travel
  // (solve_from), then, while a balance does not hold, widened kTrustWidening times by
  // kTrustGrowth, each solve going on from the last: a frame does not lose its balance to the
  // bound, it moves only as far as it must to keep it.
  constexpr int kTrustWidening = 8;
  constexpr double kTrustGrowth = 2.0;
  TrustRegion box;
  box.centre = figure.clamp(q_start);
  box.travel = options.max_site_travel;
  forward_kinematics(figure, data, box.centre);
  site_positions(figure, data, box.sites);
  Watch watch{&box.sites, kWatchFactor * box.travel, false};
  const IkResult unbounded = solve_from(figure, data, box.centre, constraints, options, free_dofs, nullptr, &watch);
  if (!watch.tripped && largest_site_move(figure, data, box.sites) <= box.travel * (1.0 + 1e-3))  // data: unbounded.q
    return unbounded;
  forward_kinematics(figure, data, box.centre);
  box.half = trust_half_widths(figure, data, box.travel);
  if (options.trust_pursuit) {
    std::optional<IkResult> pursued = pursue(figure, data, box, unbounded, constraints, options, free_dofs);
    if (pursued) return *pursued;
    forward_kinematics(figure, data, box.centre);
  }
  box.shrinks = kTrustShrinks;
  IkResult r = solve_from(figure, data, box.centre, constraints, options, free_dofs, &box);
  int iterations = unbounded.iterations + r.iterations;
  if (!balance_holds(constraints, options, r)) {
    // Going on from r.q: the holds keep the targets of the start and the regulariser its reference.
    std::vector<IkConstraint> from_start = constraints;
    forward_kinematics(figure, data, box.centre);
    for (IkConstraint& c : from_start)
      if (c.type == IkConstraint::Type::Hold && c.hold_start) {
        c.target = world_point(data, c.point.segment, c.point.local);
        c.hold_start = false;
      }
    IkOptions go_on = options;
    if (go_on.reference.size() == 0) go_on.reference = box.centre;
    for (int widen = 0; widen < kTrustWidening && !balance_holds(constraints, options, r); ++widen) {
      // kTrustGrowth times the region as the shrinks left it (r.q is inside it), not shrunk again.
      box.half *= kTrustGrowth;
      box.shrinks = 0;
      r = solve_from(figure, data, r.q, from_start, go_on, free_dofs, &box);
      iterations += r.iterations;
    }
  }
  r.iterations = iterations;
  r.bounded = true;
  return r;
}

bool operator==(const IkConstraint& a, const IkConstraint& b) {
  if (a.type != b.type || a.name != b.name || a.point.segment != b.point.segment ||
      !same_values(a.point.local, b.point.local) || !same_values(a.target, b.target) ||
      !same_values(a.normal, b.normal) || a.one_sided != b.one_sided || !same_values(a.rotation, b.rotation) ||
      a.axes != b.axes || a.margin != b.margin || a.hold_start != b.hold_start ||
      !same_values(a.joint_target, b.joint_target) || a.weight != b.weight || a.priority != b.priority ||
      !(a.joints == b.joints) || a.tolerance != b.tolerance || a.is_support != b.is_support ||
      a.support.size() != b.support.size())
    return false;
  for (std::size_t i = 0; i < a.support.size(); ++i)
    if (!same_values(a.support[i], b.support[i])) return false;
  return true;
}

}  // namespace posture
