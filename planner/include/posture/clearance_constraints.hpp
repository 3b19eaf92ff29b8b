#pragma once
// Collision avoidance as constraints the behaviours keep (paper Fig. 5: avoidance and behaviours
// alternate until the pose is collision-free AND the constraints hold).
//
// Each pair the body measured closer than `activation` (at a free pose the descent found, or at
// the last accepted pose) becomes one-sided plane constraints for the behaviour re-solve
// (solve_ik): the plane is the tangent plane at the other witness, pushed out by `margin`, and
// the body part must stay on its free side. For a convex obstacle the half-space beyond a tangent
// plane holds none of it, so a part kept there cannot penetrate it. A part is held by points
// fixed in its segment that span it towards the plane: a sphere by its centre and a capsule by
// its axis ends (offset by the radius: exact), a box by its corners, a cylinder or elliptical
// cylinder by eight points round the rim of each end (its inscribed octagonal prism, within 8 %
// of a radius of the surface), each by the witness point itself; only points within
// `span` of the nearest one are used. A part–part pair gives planes for both parts, on either
// side of the pair's midpoint. The floor gives none (what rests on the floor is a contact).
//
// Above the motion's goals (by weight, or by priority level: the collision filter ranks them
// below the supports and above the goals), clearance wins over the goals, so a goal that
// collision forbids (the pelvis height of Stand under a low beam) is met as nearly as collision
// allows.
#include <array>
#include <map>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/ik.hpp"

namespace posture {

struct ClearanceConstraintOptions {
  double activation = 0.01;   // m: pairs closer than this get planes
  double margin = 0.003;      // m: the plane lies this far outside the other witness
  double span = 0.02;         // m: points of a part farther than this beyond its nearest are left out
  double weight = 400.0;      // IK weight (kWeightSupport)
  int priority = 0;           // the collision filter puts them in level 1 (AvoidanceOptions::rank_supports)
};

/// Appends one-sided plane constraints for the pairs of `evaluation` (its `near` pairs: evaluate
/// with BodyProximityOptions::near_within >= options.activation) that are closer than
/// options.activation. Returns how many were appended.
int append_clearance_constraints(const BodyEvaluation& evaluation, const ClearanceConstraintOptions& options,
                                 std::vector<IkConstraint>& out);

/// The clearance planes of one re-solve, one set per body pair (segment and obstacle, or two
/// segments): a pair measured again replaces its planes with the newest measurement's, so the
/// planes of several rounds and retries do not pile up (each pair's rows appear once).
class ClearancePlanes {
 public:
  explicit ClearancePlanes(ClearanceConstraintOptions options = {}) : options_(options) {}
  /// Takes the planes of `evaluation`'s near pairs closer than the activation; each pair's planes
  /// replace what an earlier evaluation gave that pair. Returns how many rows it took.
  int update(const BodyEvaluation& evaluation);
  /// Appends every pair's planes to `out`.
  void append_to(std::vector<IkConstraint>& out) const;

 private:
  using Key = std::array<int, 3>;  // pair kind, segment, other segment or obstacle index
  ClearanceConstraintOptions options_;
  std::map<Key, std::vector<IkConstraint>> planes_;
};

}  // namespace posture
