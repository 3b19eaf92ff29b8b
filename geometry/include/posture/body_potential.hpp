#pragma once
// The analytic body potential of paper section 4.2 without sensors: the largest value that the
// obstacle's point potential (potential.hpp: eq. 1 for cylinders and its analogues) takes over a
// whole body shape,
//
//     P(body, obstacle) = max over x in body of P_obstacle(x),
//
// with the maximising point and the gradient of P_obstacle there (by the envelope theorem, the
// derivative of the maximum as the body moves rigidly is that of P_obstacle at the maximiser, so
// a planner pushes the body at that point with force -gradient).
//
// Methods, by obstacle type:
//   sphere   exact: P = R² - d², d = distance from the centre to the body (0 if inside it);
//   capsule  exact: the same with d = distance from the core segment to the body;
//   cylinder exact when the body point nearest to the axis segment lies between the flat ends
//            (P = R² - ρ², ρ = distance to the axis, is concave and equals R² - d² inside the
//            slab); otherwise branch and bound (below);
//   mesh     P = δ², δ = the body's deepest point below the surface of a closed mesh
//            (distance() with mesh_depth: branch and bound certified within mesh_depth_tolerance);
//   box, convex polyhedron, elliptical cylinder (and the cylinder case above): branch and bound
//            over cells of the body's box ∩ the obstacle's box. Writing P = D(u)² - ρ² (ρ = |x - r0|,
//            D(u) = distance from r0 to the surface along u = (x - r0)/ρ, m = ρ/D the obstacle's
//            gauge: max_f n_f·x/h_f for boxes and polyhedra, sqrt(x²/a² + y²/b²) for ellipses), over
//            a ball of radius h around c: P <= min(D_max, (ρ(c) + h)/m_lo)² - max(0, ρ(c) - h)²,
//            with m_lo a lower bound of m over the ball (each linear term at its smallest, and
//            (ρ - h)/D_max), and P = 0 if m_lo >= 1 or the ball is past a flat end. Cells wholly
//            inside the body are dropped (P grows along the ray towards r0, which leaves the body
//            through its surface), cells are split best bound first, candidates are cell centres
//            inside the body and their projections on it, and a projected ascent polishes the best
//            point. Certified: upper_bound - value <= tolerance unless max_evaluations ends the
//            search first (then upper_bound is still a certified bound).
// If the body contains the obstacle's centre (box, convex) or meets its axis (elliptical cylinder,
// between the ends), P has no maximum but its supremum, D_max² (half-diagonal², farthest vertex²,
// larger semi-axis²), approached along the longest direction: that is returned, at the centre
// (or the axis point), with a zero gradient.
#include <Eigen/Core>

#include "posture/shapes.hpp"

namespace posture {

struct BodyPotentialRequest {
  double tolerance = 1e-5;          // m²: certified absolute accuracy of the branch and bound
  int max_evaluations = 20000;      // cap on potential evaluations of the branch and bound
  double mesh_depth_tolerance = 1e-4;  // m: for mesh obstacles (depth, see DistanceRequest)
};

struct BodyPotential {
  double value = 0.0;        // max over the body of the obstacle's potential (m²); 0 = no overlap
  double upper_bound = 0.0;  // certified: value <= exact <= upper_bound
  Eigen::Vector3d point = Eigen::Vector3d::Zero();     // maximiser, in the body, world
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  // dP_obstacle/dx at point, world (m)
  int evaluations = 0;       // potential evaluations (0 for the closed forms)
};

/// Maximum of point_potential(obstacle, x) over x in `body` (any type; a mesh body must be closed).
BodyPotential body_potential(const Shape& body, const Shape& obstacle, const BodyPotentialRequest& request = {});

}  // namespace posture
