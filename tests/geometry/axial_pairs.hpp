#pragma once
// The random axial pairs the polish and depth tests sweep: every ordered pair of cylinder,
// elliptical cylinder and capsule but capsule-capsule (a closed form), each pair of kinds from its
// own seed (seed + 10 * kind a + kind b), so that one pair of kinds can be rerun alone.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "random_shapes.hpp"

namespace posture::test {

/// Calls check(a, b) on `per_kind_pair` random pairs of each pair of axial kinds, poses within
/// `extent`, under a trace naming the kinds and the pair's index. Stops at a fatal failure.
template <class Check>
void for_each_random_axial_pair(unsigned seed, int per_kind_pair, double extent, Check&& check) {
  const Kind kinds[] = {Kind::Cylinder, Kind::EllipticalCylinder, Kind::Capsule};
  for (Kind ka : kinds)
    for (Kind kb : kinds) {
      if (ka == Kind::Capsule && kb == Kind::Capsule) continue;
      std::mt19937 rng(seed + 10 * int(ka) + int(kb));
      for (int i = 0; i < per_kind_pair; ++i) {
        const Shape a = random_shape(rng, ka, extent), b = random_shape(rng, kb, extent);
        SCOPED_TRACE(std::string(kind_name(ka)) + " vs " + kind_name(kb) + " pair " + std::to_string(i));
        check(a, b);
        if (::testing::Test::HasFatalFailure()) return;
      }
    }
}

}  // namespace posture::test
