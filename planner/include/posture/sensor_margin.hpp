#pragma once
// How far a sensor reading can overstate a body part's clearance (geometry/sensor_gap.hpp): a flat
// obstacle (or one curving away from the part, like the underside of the Figs. 9-11 beam) can
// reach `gap` into a shape while every sensor on it reads free, so a reading c guarantees an exact
// clearance of at least c - gap. With BodyProximityOptions::obstacle_margins set to these gaps, a
// sensor-mode pose is free only if every obstacle reading is at least gap - penetration_tolerance:
// then its exact clearance against such obstacles is at least -penetration_tolerance.
#include <vector>

#include "posture/figure.hpp"

namespace posture {

/// Per figure segment (size segment_count), the largest sensor gap over its shapes with sensors
/// placed at `spacing` as the sensor model places them (place_sensors), m; 0 for a segment
/// without shapes. Each shape's gap is computed once per process (cached by its geometry and the
/// spacing), so building many BodyProximity models of one figure costs it once.
std::vector<double> segment_sensor_gaps(const Figure& figure, double spacing);

}  // namespace posture
