#pragma once
// Motion checks that skip samples a measured clearance proves free (the suites' swept bound).
//
// A straight joint motion a -> b is checked at samples i = 0..n (every `resolution` rad,
// max-norm). Between two samples i and j no point of a moving shape moves further, relative to
// anything it is measured against, than |i - j| · step, with
//
//   step = sum over the moved DOFs of lever_k · |b_k - a_k| / n        (m)
//
// where lever_k bounds the distance from DOF k's joint centre to any point of a moving shape that
// DOF k turns (the joint chain's offsets plus the shape's extent in its segment frame; revolute
// DOFs only). Signed distance between rigid shapes changes by at most how far their points move,
// so a sample measured free with certified distance d (the smallest distance of every measured
// pair, floor included, capped at the checker's horizon) proves sample j free when
// d - |i - j| · step > kSweepMargin: it is not checked. The answer is the same as checking every
// sample (every sample is free, checked or proved), with fewer checks where there is room.
//
// When the searched DOFs do not lie on one chain (two of them on sibling branches), two moving
// shapes can both move: the bound is doubled.
#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include "posture/figure.hpp"

namespace posture::bench {

/// Distance a certificate must keep above zero (m): covers the analytic distances' own error;
/// the checker's 1 mm penetration tolerance is not used by certificates.
constexpr double kSweepMargin = 1e-4;

struct SweepBound {
  Eigen::VectorXd levers;  // per searched DOF, m/rad; empty: no bound (every sample is checked)
  /// Upper bound on how far any moving point moves along the straight motion by `delta` (m).
  double displacement(const Eigen::VectorXd& delta) const {
    return levers.size() == delta.size() ? levers.dot(delta.cwiseAbs()) : std::numeric_limits<double>::infinity();
  }
};

/// The levers of `dofs` (figure DOF indices) over the moving segments (size segment_count). Empty
/// levers when a DOF is prismatic.
SweepBound sweep_bound(const Figure& figure, const std::vector<int>& dofs, const std::vector<bool>& moving);

/// Samples 0..n of one motion in bisection order: n first (when check_n), then 0 (when check_0),
/// then the middle of each span, its halves, ... . `measure(i)` checks sample i and returns
/// {free, certified distance}; `d0`, `dn`: certified distances of the ends already known (NaN:
/// unknown; -inf: known free, no certificate). `step`: the swept bound between neighbouring
/// samples (m; infinity: no certificates, every sample checked, exactly the plain bisection).
/// A sample that a measured (or proved) neighbour's distance covers is skipped. Returns false at
/// the first colliding sample.
///
/// `measure` may also take the distance its answer is wanted up to, measure(i, need) (m): a
/// bound larger than `need` proves no more samples of this motion. The ends get infinity (a
/// later motion may start from them); a sample between gets what its span can use,
/// kSweepMargin + (its farthest unknown neighbour in the span) · step, and 0 when its span has
/// no unknown sample left beside it (then only the verdict counts). A measure may answer with
/// less than its true bound above `need` (a cheaper check): the answer stays the same.
template <class Measure>
bool certified_motion(int n, double step, double d0, double dn, bool check_0, bool check_n, const Measure& measure_at) {
  constexpr double unknown = -std::numeric_limits<double>::infinity();
  constexpr double everything = std::numeric_limits<double>::infinity();
  auto measure = [&](int i, double need) -> std::pair<bool, double> {
    if constexpr (std::is_invocable_v<const Measure&, int, double>)
      return measure_at(i, need);
    else
      return measure_at(i);
  };
  std::vector<double> bound(std::size_t(n + 1), unknown);  // a lower bound on each sample's distance
  auto from_known = [](double d) { return std::isnan(d) ? unknown : d; };
  bound[0] = from_known(d0);
  bound[std::size_t(n)] = from_known(dn);
  auto take = [&](int i, double need) {
    const auto [free, d] = measure(i, need);
    if (!free) return false;
    bound[std::size_t(i)] = std::isnan(d) ? unknown : d;
    return true;
  };
  if (check_n && !take(n, everything)) return false;
  if (check_0 && !take(0, everything)) return false;
  const bool certify = std::isfinite(step) && step >= 0;
  // What sample mid of span [lo, hi] can prove: its neighbours up to the span's ends.
  auto wanted = [&](int lo, int mid, int hi) {
    const int k = std::max(mid - lo, hi - mid) - 1;
    return certify && k > 0 ? kSweepMargin + (double(k) + 1e-3) * step : 0.0;
  };
  std::vector<std::pair<int, int>> spans{{0, n}};
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const auto [lo, hi] = spans[k];
    if (hi - lo < 2) continue;
    const int mid = (lo + hi) / 2;
    if (certify) {
      const double blo = bound[std::size_t(lo)], bhi = bound[std::size_t(hi)];
      // The samples each end proves: lo + 1 .. lo + klo and hi - khi .. hi - 1.
      auto reach = [&](double b) {
        if (!(b > kSweepMargin)) return 0.0;
        return step > 0 ? std::floor((b - kSweepMargin) / step * (1 - 1e-12)) : double(hi - lo);
      };
      if (reach(blo) + reach(bhi) >= double(hi - lo - 1)) continue;  // the whole span is proved free
      const double proved = std::max(blo - (mid - lo) * step, bhi - (hi - mid) * step);
      if (proved > kSweepMargin) {
        bound[std::size_t(mid)] = proved;  // proved free, not checked; its bound carries on
      } else if (!take(mid, wanted(lo, mid, hi))) {
        return false;
      }
    } else if (!take(mid, 0.0)) {
      return false;
    }
    spans.push_back({lo, mid});
    spans.push_back({mid, hi});
  }
  return true;
}

}  // namespace posture::bench
