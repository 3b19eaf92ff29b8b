// EPA (geometry/src/epa.hpp) on its own: every run on random overlapping pairs ends on its
// tolerance (the support value at its normal within the tolerance of its depth), its depth is no
// deeper than the support function anywhere, and the adjacency walk that finds the faces a new
// point sees (since 2026-12-15) keeps the faces a closed surface.
#include <gtest/gtest.h>

#include <random>

#include "posture/distance.hpp"
#include "posture/support.hpp"
#include "../../geometry/src/epa.hpp"
#include "random_shapes.hpp"

using namespace posture;
using namespace posture::test;

namespace {

struct WorldMap {
  const Shape* s;
  Eigen::Vector3d operator()(const Eigen::Vector3d& d) const { return support_world(*s, d); }
};

// h(n) = h_A(n) + h_B(-n), the support function of A - B.
double support_value(const Shape& a, const Shape& b, const Eigen::Vector3d& n) {
  return n.dot(support_world(a, n) - support_world(b, -n));
}

}  // namespace

// Boxes and convex polyhedra against every convex kind (their flat faces make coplanar EPA faces,
// where the scan-and-match expansion before 2026-12-15 made a horizon that was not a loop: on
// pair 964 of cylinder-box, extent 0.6, it stopped at 20 000 faces with depth 0 where the depth is
// 0.2253; on pair 39 of convex-elliptical, extent 0.4, at 0.1197 where it is 0.1687). Each
// overlapping pair through distance()'s general solvers (EPA at 1e-9) ends on EPA's tolerance:
// the support value at its normal within 1e-9 of its depth; and no direction of 64 random ones
// has a support value below the depth.
TEST(Epa, EveryRunOnRandomPairsEndsOnItsTolerance) {
  const Kind flat[] = {Kind::Box, Kind::Convex};
  const Kind other[] = {Kind::Cylinder, Kind::EllipticalCylinder, Kind::Capsule, Kind::Box, Kind::Convex};
  DistanceRequest general;
  general.closed_forms = false;
  std::mt19937 directions(99);  // apart from the pairs' generator, so pair i is the i-th drawn
  std::normal_distribution<double> gauss;
  int runs = 0, worst_it = 0;
  double worst_gap = 0.0;
  for (const int extent : {40, 60})
    for (Kind ka : flat)
      for (Kind kb : other)
        for (int order = 0; order < 2; ++order) {
          const Kind k1 = order ? kb : ka, k2 = order ? ka : kb;
          std::mt19937 rng(1234 + 7 * int(k1) + int(k2) + extent);
          for (int i = 0; i < 1000; ++i) {
            const Shape a = random_shape(rng, k1, extent / 100.0), b = random_shape(rng, k2, extent / 100.0);
            const DistanceResult r = distance(a, b, general);
            if (!(r.distance < 0) && !(distance(a, b, DistanceRequest{}).distance < 0)) continue;
            ++runs;
            SCOPED_TRACE(std::string(kind_name(k1)) + "-" + kind_name(k2) + " pair " + std::to_string(i) + " extent " +
                         std::to_string(extent));
            const double depth = -r.distance;
            const double gap = support_value(a, b, r.normal) - depth;
            worst_gap = std::max(worst_gap, gap);
            worst_it = std::max(worst_it, r.iterations);
            ASSERT_LE(gap, 1e-9 + 1e-12) << "depth " << depth << " after " << r.iterations << " iterations";
            ASSERT_GE(gap, -1e-12);
            for (int k = 0; k < 64; ++k) {
              const Eigen::Vector3d n = Eigen::Vector3d(gauss(directions), gauss(directions), gauss(directions)).normalized();
              ASSERT_GE(support_value(a, b, n), depth - 1e-12);
            }
          }
        }
  std::printf("overlapping pairs %d, largest support value - depth %.2e, most GJK + EPA iterations %d\n", runs,
              worst_gap, worst_it);
  EXPECT_GE(runs, 5000);
  RecordProperty("runs", runs);
}

// The two pairs above through distance() (the general solvers): the depths the sampled support
// function gives (a 400 x 800 grid of directions: its minimum is an upper bound, within 1e-3).
TEST(Epa, PairsTheScanningExpansionGotWrong) {
  struct Known {
    Kind ka, kb;
    int extent, index;
    double depth;
  };
  const Known known[] = {{Kind::Cylinder, Kind::Box, 60, 964, 0.225385960359},
                         {Kind::Convex, Kind::EllipticalCylinder, 40, 39, 0.168742214247}};
  DistanceRequest general;
  general.closed_forms = false;
  for (const Known& k : known) {
    std::mt19937 rng(1234 + 7 * int(k.ka) + int(k.kb) + k.extent);
    Shape a, b;
    for (int i = 0; i <= k.index; ++i) {
      a = random_shape(rng, k.ka, k.extent / 100.0);
      b = random_shape(rng, k.kb, k.extent / 100.0);
    }
    const DistanceResult r = distance(a, b, general);
    EXPECT_LE(-r.distance, k.depth + 1e-9);
    EXPECT_GE(-r.distance, k.depth - 1e-3);
    EXPECT_NEAR(support_value(a, b, r.normal), -r.distance, 1e-9);
    EXPECT_NEAR(-distance(a, b).distance, -r.distance, 1e-9);
  }
}
