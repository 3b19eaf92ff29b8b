#pragma once
// Broad phase: sweep-and-prune over world AABBs, returning candidate pairs whose boxes are within
// a margin, so that a figure against a scene (or against itself) does not test every pair.
#include <utility>
#include <vector>

#include "posture/support.hpp"

namespace posture {

/// Boxes that do not move (a scene's obstacles, a frozen body), kept for
/// SweepAndPrune::cross_pairs with their centres' bounds, so that they are not boxed again.
class StaticBoxes {
 public:
  StaticBoxes() = default;
  StaticBoxes(std::vector<Aabb> boxes, double margin);
  const std::vector<Aabb>& boxes() const { return boxes_; }
  double margin() const { return margin_; }

 private:
  friend class SweepAndPrune;
  std::vector<Aabb> boxes_;
  double margin_ = 0.0;
  Aabb centres_;  // bounds of the boxes' centres
  bool nan_ = false;
};

/// Sweep and prune along the axis of largest spread. Reuse one object between frames: its
/// buffers are kept.
class SweepAndPrune {
 public:
  /// Pairs (i, j), i < j, of boxes in `boxes` whose distance is <= margin. With `skip` (n × n
  /// flags, n = boxes.size()), pairs with skip[i * n + j] set are left out before their boxes are
  /// compared; the others come in the same order as without.
  const std::vector<std::pair<int, int>>& self_pairs(const std::vector<Aabb>& boxes, double margin,
                                                     const std::vector<char>* skip = nullptr);
  /// Pairs (i, j) with i in `a` and j in `b` whose box distance is <= margin.
  const std::vector<std::pair<int, int>>& cross_pairs(const std::vector<Aabb>& a, const std::vector<Aabb>& b,
                                                      double margin);
  /// The same pairs in the same order as cross_pairs(a, b.boxes(), b.margin()) (the same sweep:
  /// the same entries sorted the same way, equal keys included), without passing over the pairs
  /// of two b boxes: each entry goes straight to the later entries of the other set.
  const std::vector<std::pair<int, int>>& cross_pairs(const std::vector<Aabb>& a, const StaticBoxes& b);
  /// The same with another margin than b's (the pairs whose box distance is <= margin).
  const std::vector<std::pair<int, int>>& cross_pairs(const std::vector<Aabb>& a, const StaticBoxes& b, double margin);

 private:
  struct Entry {
    double lo, hi;
    int index;
    int set;
  };
  std::vector<Entry> entries_;
  std::vector<std::size_t> positions_[2];  // cross_pairs: sweep positions of each set's entries
  std::vector<std::pair<int, int>> pairs_;
};

}  // namespace posture
