#include "posture/broad_phase.hpp"

#include <algorithm>

namespace posture {

namespace {
int spread_axis(const std::vector<Aabb>& a, const std::vector<Aabb>* b) {
  Aabb c;
  for (const auto& x : a) c.extend(x.center());
  if (b)
    for (const auto& x : *b) c.extend(x.center());
  int axis = 0;
  (c.max - c.min).maxCoeff(&axis);
  return axis;
}
bool has_nan(const Aabb& x) { return x.min.hasNaN() || x.max.hasNaN() || x.center().hasNaN(); }
}  // namespace

const std::vector<std::pair<int, int>>& SweepAndPrune::self_pairs(const std::vector<Aabb>& boxes, double margin,
                                                                  const std::vector<char>* skip) {
  pairs_.clear();
  entries_.clear();
  if (boxes.size() < 2) return pairs_;
  const int axis = spread_axis(boxes, nullptr);
  for (std::size_t i = 0; i < boxes.size(); ++i)
    entries_.push_back({boxes[i].min[axis] - margin, boxes[i].max[axis], int(i), 0});
  std::sort(entries_.begin(), entries_.end(), [](const Entry& x, const Entry& y) { return x.lo < y.lo; });
  for (std::size_t i = 0; i < entries_.size(); ++i)
    for (std::size_t j = i + 1; j < entries_.size() && entries_[j].lo <= entries_[i].hi; ++j) {
      const int a = entries_[i].index, b = entries_[j].index;
      if (skip && (*skip)[std::size_t(a) * boxes.size() + std::size_t(b)]) continue;
      if (boxes[std::size_t(a)].distance(boxes[std::size_t(b)]) <= margin) pairs_.emplace_back(std::min(a, b), std::max(a, b));
    }
  return pairs_;
}

const std::vector<std::pair<int, int>>& SweepAndPrune::cross_pairs(const std::vector<Aabb>& a,
                                                                   const std::vector<Aabb>& b, double margin) {
  pairs_.clear();
  entries_.clear();
  if (a.empty() || b.empty()) return pairs_;
  const int axis = spread_axis(a, &b);
  for (std::size_t i = 0; i < a.size(); ++i) entries_.push_back({a[i].min[axis] - margin, a[i].max[axis], int(i), 0});
  for (std::size_t i = 0; i < b.size(); ++i) entries_.push_back({b[i].min[axis] - margin, b[i].max[axis], int(i), 1});
  std::sort(entries_.begin(), entries_.end(), [](const Entry& x, const Entry& y) { return x.lo < y.lo; });
  for (std::size_t i = 0; i < entries_.size(); ++i)
    for (std::size_t j = i + 1; j < entries_.size() && entries_[j].lo <= entries_[i].hi; ++j) {
      if (entries_[i].set == entries_[j].set) continue;
      const Entry& ea = entries_[i].set == 0 ? entries_[i] : entries_[j];
      const Entry& eb = entries_[i].set == 0 ? entries_[j] : entries_[i];
      if (a[std::size_t(ea.index)].distance(b[std::size_t(eb.index)]) <= margin) pairs_.emplace_back(ea.index, eb.index);
    }
  return pairs_;
}

StaticBoxes::StaticBoxes(std::vector<Aabb> boxes, double margin) : boxes_(std::move(boxes)), margin_(margin) {
  for (const auto& x : boxes_) {
    centres_.extend(x.center());
    nan_ = nan_ || has_nan(x);
  }
}

const std::vector<std::pair<int, int>>& SweepAndPrune::cross_pairs(const std::vector<Aabb>& a, const StaticBoxes& b) {
  return cross_pairs(a, b, b.margin_);
}

const std::vector<std::pair<int, int>>& SweepAndPrune::cross_pairs(const std::vector<Aabb>& a, const StaticBoxes& b,
                                                                   double margin) {
  const std::vector<Aabb>& bb = b.boxes_;
  bool nan = b.nan_;
  for (const auto& x : a) nan = nan || has_nan(x);
  if (nan) return cross_pairs(a, bb, margin);  // unordered keys: the plain sweep's own walk
  pairs_.clear();
  entries_.clear();
  if (a.empty() || bb.empty()) return pairs_;
  // spread_axis(a, &bb): min and max are exact, so extending by b's centres' bounds is extending
  // by each of b's centres.
  Aabb c;
  for (const auto& x : a) c.extend(x.center());
  c.extend(b.centres_);
  int axis = 0;
  (c.max - c.min).maxCoeff(&axis);
  for (std::size_t i = 0; i < a.size(); ++i) entries_.push_back({a[i].min[axis] - margin, a[i].max[axis], int(i), 0});
  for (std::size_t i = 0; i < bb.size(); ++i) entries_.push_back({bb[i].min[axis] - margin, bb[i].max[axis], int(i), 1});
  std::sort(entries_.begin(), entries_.end(), [](const Entry& x, const Entry& y) { return x.lo < y.lo; });
  // The keys are sorted, so the entries of the other set that the plain walk reaches from
  // position p are those after p, in order, up to the first whose key passes p's end.
  positions_[0].clear();
  positions_[1].clear();
  for (std::size_t p = 0; p < entries_.size(); ++p) positions_[entries_[p].set].push_back(p);
  std::size_t seen[2] = {0, 0};  // entries of each set at positions <= p
  for (std::size_t p = 0; p < entries_.size(); ++p) {
    const Entry& e = entries_[p];
    ++seen[e.set];
    const std::vector<std::size_t>& other = positions_[1 - e.set];
    for (std::size_t k = seen[1 - e.set]; k < other.size() && entries_[other[k]].lo <= e.hi; ++k) {
      const Entry& o = entries_[other[k]];
      const int ia = e.set == 0 ? e.index : o.index, ib = e.set == 0 ? o.index : e.index;
      if (a[std::size_t(ia)].distance(bb[std::size_t(ib)]) <= margin) pairs_.emplace_back(ia, ib);
    }
  }
  return pairs_;
}

}  // namespace posture
