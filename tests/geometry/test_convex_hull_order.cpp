// The convex hull comes out in one canonical order, whatever the order of the input points and
// wherever CGAL's nodes land in memory: support functions break ties by vertex order, so an
// order that varied with the heap's layout made the same command give different motions.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "posture/mesh_io.hpp"

namespace posture {
namespace {

TEST(ConvexHullOrder, SamePointsInAnyOrderGiveTheSameHullBitForBit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 300; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  // A flat face with many points on it (ties for the support in its normal direction), like the
  // figure's finger and foot meshes.
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) pts.emplace_back(-0.06 + 0.03 * i, -0.06 + 0.03 * j, -0.06);
  const auto first = convex_hull(pts);
  ASSERT_GE(first->vertices.size(), 4u);
  EXPECT_TRUE(std::is_sorted(first->vertices.begin(), first->vertices.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  }));
  // Still a closed surface with every triangle facing out: each edge in two triangles, once in
  // each direction, and every vertex on or behind every triangle's plane.
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : first->triangles)
    for (int k = 0; k < 3; ++k) ++edges[{t[std::size_t(k)], t[std::size_t((k + 1) % 3)]}];
  for (const auto& [e, n] : edges) {
    EXPECT_EQ(n, 1) << "edge " << e.first << "-" << e.second;
    EXPECT_EQ(edges.count({e.second, e.first}), 1u) << "edge " << e.first << "-" << e.second << " has a twin";
  }
  for (const auto& t : first->triangles) {
    const Eigen::Vector3d a = first->vertices[std::size_t(t[0])], b = first->vertices[std::size_t(t[1])],
                          c = first->vertices[std::size_t(t[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    EXPECT_GT(n.norm(), 0.0) << "no zero-area triangle";
    for (const auto& v : first->vertices) EXPECT_LE(n.normalized().dot(v - a), 1e-12);
  }
  for (int trial = 0; trial < 20; ++trial) {
    std::shuffle(pts.begin(), pts.end(), rng);
    std::vector<std::vector<char>> junk(std::size_t(trial) * 7 + 1, std::vector<char>(std::size_t(trial) * 13 + 5));
    const auto again = convex_hull(pts);  // a different input order and heap layout
    ASSERT_EQ(again->vertices.size(), first->vertices.size());
    for (std::size_t k = 0; k < first->vertices.size(); ++k)
      EXPECT_EQ(again->vertices[k], first->vertices[k]) << "vertex " << k << ", trial " << trial;
    EXPECT_EQ(again->triangles, first->triangles) << "trial " << trial;
  }
}

}  // namespace
}  // namespace posture
