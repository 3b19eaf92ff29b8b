#pragma once
// Intersection of two boxes, for the branch-and-bound searches (internal to geometry).
#include "posture/support.hpp"

namespace posture::detail {

/// Shrinks `box` to its intersection with `other`; false if they do not overlap.
inline bool clip_to(Aabb& box, const Aabb& other) {
  box.min = box.min.cwiseMax(other.min);
  box.max = box.max.cwiseMin(other.max);
  return !(box.min.array() > box.max.array()).any();
}

}  // namespace posture::detail
