// The broad phase's prepared static boxes (StaticBoxes) and its skip table give the pairs the
// plain sweep gives, in the same order: random boxes, keys made equal on purpose (equal keys keep
// the plain sweep's order), a NaN box, and the skip table against filtering the plain sweep's
// pairs afterwards.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "posture/broad_phase.hpp"

using namespace posture;

namespace {

std::vector<Aabb> random_boxes(std::mt19937& rng, int n, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread), s(0.01, 0.3);
  std::vector<Aabb> boxes;
  for (int i = 0; i < n; ++i) {
    Aabb b;
    const Eigen::Vector3d c(u(rng), u(rng), 2.0 * u(rng));
    b.extend(c - Eigen::Vector3d(s(rng), s(rng), s(rng)));
    b.extend(c + Eigen::Vector3d(s(rng), s(rng), s(rng)));
    boxes.push_back(b);
  }
  return boxes;
}

}  // namespace

TEST(BroadPhase, StaticBoxesGiveThePlainSweepsPairsInItsOrder) {
  std::mt19937 rng(21);
  SweepAndPrune plain, prepared;
  std::size_t total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Aabb> fixed = random_boxes(rng, 1 + trial % 40, 1.0);
    if (trial % 3 == 1 && fixed.size() > 2) fixed[1].min = fixed[0].min;  // equal keys: a tie on every axis
    const double margin = trial % 2 ? 0.05 : 0.25;
    const StaticBoxes boxes(fixed, margin);
    for (int frame = 0; frame < 5; ++frame) {
      std::vector<Aabb> moving = random_boxes(rng, 1 + frame * 4, 1.2);
      if (frame == 3) moving[0].min = fixed[0].min;  // a moving key equal to a static one
      if (frame == 4 && moving.size() > 1) moving[1].min = moving[0].min;
      if (frame == 2 && trial % 10 == 0) moving[0].max.x() = std::numeric_limits<double>::quiet_NaN();
      const auto want = plain.cross_pairs(moving, fixed, margin);
      const auto got = prepared.cross_pairs(moving, boxes);
      ASSERT_EQ(got, want) << "trial " << trial << " frame " << frame;
      total += want.size();
    }
  }
  EXPECT_GT(total, 1000u);  // the boxes do meet
}

TEST(BroadPhase, SkipTableLeavesOutOnlyItsPairsInTheSameOrder) {
  std::mt19937 rng(22);
  SweepAndPrune sap;
  std::bernoulli_distribution coin(0.4);
  std::size_t skipped = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const std::vector<Aabb> boxes = random_boxes(rng, 2 + trial % 50, 0.6);
    const std::size_t n = boxes.size();
    std::vector<char> skip(n * n, 0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) skip[i * n + j] = skip[j * n + i] = coin(rng) ? 1 : 0;
    std::vector<std::pair<int, int>> want;
    for (auto [i, j] : sap.self_pairs(boxes, 0.1))
      if (!skip[std::size_t(i) * n + std::size_t(j)]) want.emplace_back(i, j);
      else ++skipped;
    const auto got = sap.self_pairs(boxes, 0.1, &skip);
    ASSERT_EQ(got, want) << "trial " << trial;
  }
  EXPECT_GT(skipped, 100u);
}
