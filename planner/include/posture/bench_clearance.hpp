#pragma once
// The suites' validity check with a clearance per certificate group (bench_sweep.hpp): the verdict
// of BodyProximity::check (the same pairs, measured the same way), and instead of one lower bound
// on every pair's distance, one per group of moving segments (the group's shapes against the
// obstacles, the frozen body and the floor) and one for the pairs of two moving shapes.
//
// It is BodyProximity::check's analytic path (ProximityModel::check) with the bound kept per
// entry: the figure's moving shapes against the scene and the frozen segments (those allowed to
// touch a moving one left out, as BodyProximity leaves them out), excluding within the moving
// shapes the pairs BodyProximity excludes (the same segment, parent and child or an allowed
// contact, the same rigid part under the moving DOFs); each pair whose boxes are within its
// entry's need is measured at the loose tolerance, again as evaluate() measures it when that
// answer lies within the band of the collision depth, and stopped once certified farther apart
// than need + 2 tolerance. A pose is free exactly when BodyProximity::check says so (tested);
// entry g's bound is at most min(need_g, horizon).
//
// Only for the analytic model without obstacle margins, allowed touches or full_recompute (the
// suites' checker; the constructor refuses anything else).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/bench_sweep.hpp"
#include "posture/broad_phase.hpp"
#include "posture/figure.hpp"
#include "posture/kinematics.hpp"
#include "posture/scene.hpp"

namespace posture::bench {

struct GroupCheck {
  bool free = true;
  /// Free: per group a certified lower bound on its pairs' distances, then the moving pairs'
  /// (size groups + 1), each at most min(need, horizon). Not free: zeros.
  Clearances lower;
};

class GroupProximity {
 public:
  /// As BodyProximity(figure, scene, options, &moving, &q_frozen) with options.moving_dofs set;
  /// std::invalid_argument for options it does not answer for (sensors, margins, full_recompute,
  /// no moving DOFs). `scene` must outlive this object.
  GroupProximity(const Figure& figure, const Scene* scene, const BodyProximityOptions& options, const std::vector<bool>& moving,
                 const Eigen::VectorXd& q_frozen, CertificateGroups groups);
  /// The verdict and the per-entry bounds at pose q (full DOF vector), each wanted up to its
  /// entry of `need` (size groups + 1, m; the horizon caps it). One check (counted).
  GroupCheck check(const Eigen::VectorXd& q, const Clearances& need);
  int entries() const { return groups_.count + 1; }
  const CertificateGroups& groups() const { return groups_; }
  long evaluations() const { return evaluations_; }

 private:
  const Figure* figure_;
  BodyProximityOptions options_;
  CertificateGroups groups_;
  Scene obstacles_;                 // the scene's obstacles (not ignored) and the frozen body's shapes
  bool floor_ = false;
  double floor_height_ = 0.0;
  StaticBoxes static_boxes_;
  std::vector<int> shape_segment_, shape_local_, shape_group_;  // per moving shape
  std::vector<Shape> shapes_;       // placed at the last check
  std::vector<Aabb> boxes_;
  std::vector<char> skip_;          // moving shape pairs never measured (n x n)
  SweepAndPrune sap_;
  KinematicsData data_;
  std::vector<char> dirty_;
  long evaluations_ = 0;
};

}  // namespace posture::bench
