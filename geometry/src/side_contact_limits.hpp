#pragma once
// Where the side-contact closed forms (capsule_sandwich, straight_sides) leave a pair to GJK/EPA.
// Internal to geometry.

namespace posture::detail {

constexpr double kMargin = 1e-9;    // m: closest or crossing points this near a segment end
constexpr double kCrossing = 1e-5;  // least sine of the angle between the axes for their crossing solve

}  // namespace posture::detail
