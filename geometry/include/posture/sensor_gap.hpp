#pragma once
// How much of a shape a sensor set can miss: the deepest a half-space can reach into the shape
// while every sensor stays outside it,
//
//   gap(S, P) = max over unit n of  h_S(n) − max_{p ∈ P} n·p,
//
// h_S the shape's support function. A flat obstacle (or one whose surface curves away from the
// shape, like the underside of a wide beam) can therefore penetrate the shape by up to `gap`
// while its sensors all read "free": with sensors, a clearance reading c guarantees an exact
// clearance of at least c − gap against such obstacles. The gap is where sensors are sparse on
// a rim or an edge (for a rim of radius r with sensors every s along it, about s²/(8r)).
#include "posture/sensors.hpp"
#include "posture/shapes.hpp"

namespace posture {

struct SensorGap {
  double gap = 0.0;                                 // m, >= 0 (0 for an empty set: no shape seen)
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // local frame, where the gap is largest
};

/// The gap of `sensors` (in the shape's local frame, as place_sensors returns them) on `g`.
/// Maximised over a Fibonacci sphere of `directions` directions, the best few then refined by a
/// shrinking-step pattern search to 1e-9 rad (probing the distance from a support point to the sensors' hull, which is smooth where the support gap has ridges); a lower bound of the true maximum that reaches it
/// when the maximum's basin is sampled (a few thousand directions suffice for spacings down to
/// a tenth of the shape's size). Deterministic.
SensorGap sensor_gap(const ShapeGeometry& g, const SensorSet& sensors, int directions = 4096);

}  // namespace posture
