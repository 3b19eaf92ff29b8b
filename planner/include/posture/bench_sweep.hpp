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
//
// Per group (session 16): the moving segments fall into certificate groups (certificate_groups:
// each segment that a searched DOF turns, and the rest of each such segment's rigid part), and a
// check measures each group's own clearance (its shapes against the obstacles, the frozen body and
// the floor; GroupProximity, bench_clearance.hpp) and, apart, the pairs of two moving shapes. A
// sample's certificate is then a vector (Clearances: one entry per group, and the moving pairs
// last), and so is the swept bound: group g's points move by at most
//
//   step_g = sum over the moved DOFs of lever_gk · |b_k - a_k| / n,
//
// lever_gk bounding the distance from DOF k's joint centre to any point of g's shapes (0 when k
// does not move g), and two moving shapes relative to each other by at most the single bound
// above (the moving pairs' entry). An obstacle pair of group g keeps its distance above zero
// while g's own points have moved less than g's clearance; a moving pair while the two shapes
// have moved relative to each other less than theirs. So sample j is proved free when, entry by
// entry, some measured (or proved) sample i has d_g(i) - |i - j| · step_g > kSweepMargin: the upper
// arm (0.3 m of lever per rad of shoulder) close to a wall no longer has to answer for the
// fingertips' 0.75 m, and a hand far from everything is not held to the upper arm's clearance.
#include <Eigen/Core>
#include <algorithm>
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

/// Most entries of a certificate (groups + the moving pairs).
constexpr int kMaxClearances = 16;
/// A sample's certificate: per entry a lower bound on a distance (m); -inf: none; NaN: unknown.
using Clearances = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxClearances, 1>;

/// The moving segments' certificate groups: per segment its group (0 .. count-1; -1 not moving).
/// A segment whose joint carries one of `dofs` is a group of its own; the moving segments below
/// it that no DOF of `dofs` turns relative to it (its rigid part) form one more group. When that
/// gives more than kMaxClearances - 1 groups, the rigid parts join their carrier's group.
struct CertificateGroups {
  std::vector<int> of_segment;
  int count = 0;
};
CertificateGroups certificate_groups(const Figure& figure, const std::vector<int>& dofs, const std::vector<bool>& moving);

struct SweepBound {
  /// Per entry (the groups, then the moving pairs) and searched DOF, m/rad; empty: no bound
  /// (every sample is checked). Without groups (one entry): the single bound over every moving
  /// segment, doubled for sibling branches.
  Eigen::MatrixXd levers;
  int entries() const { return int(levers.rows()); }
  /// Upper bound on how far each entry's points move along the straight motion by `delta` (m).
  Clearances displacement(const Eigen::VectorXd& delta) const {
    if (levers.cols() != delta.size() || levers.rows() == 0)
      return Clearances::Constant(std::max<Eigen::Index>(1, levers.rows()), std::numeric_limits<double>::infinity());
    return levers * delta.cwiseAbs();
  }
};

/// The single bound of `dofs` (figure DOF indices) over the moving segments (size segment_count):
/// one entry. Empty levers when a DOF is prismatic.
SweepBound sweep_bound(const Figure& figure, const std::vector<int>& dofs, const std::vector<bool>& moving);
/// Per group of `groups`, then the single bound for the moving pairs: groups.count + 1 entries.
SweepBound sweep_bound(const Figure& figure, const std::vector<int>& dofs, const std::vector<bool>& moving,
                       const CertificateGroups& groups);

/// Samples 0..n of one motion in bisection order: n first (when check_n), then 0 (when check_0),
/// then the middle of each span, its halves, ... . `measure(i, need)` checks sample i and returns
/// {free, certificate} (Clearances, as many entries as `step`); `d0`, `dn`: certificates of the
/// ends already known (NaN entries: unknown; -inf: known free, no certificate). `step`: the swept
/// bound between neighbouring samples per entry (m; infinity: no certificates, every sample
/// checked, exactly the plain bisection). A sample is skipped when every entry of it is covered,
/// each by a measured (or proved) neighbour's entry. Returns false at the first colliding sample.
///
/// `need` (per entry, m): a bound larger than this proves no more samples of this motion. The
/// ends get infinity (a later motion may start from them); a sample between gets what its span
/// can use, kSweepMargin + (its farthest unknown neighbour in the span) · step, and 0 when its
/// span has no unknown sample left beside it (then only the verdict counts). A measure may
/// answer with less than its true bound above `need` (a cheaper check): the answer stays the same.
template <class Measure>
bool certified_motion(int n, const Clearances& step, const Clearances& d0, const Clearances& dn, bool check_0, bool check_n,
                      const Measure& measure) {
  const Eigen::Index m = step.size();
  const Clearances unknown = Clearances::Constant(m, -std::numeric_limits<double>::infinity());
  const Clearances everything = Clearances::Constant(m, std::numeric_limits<double>::infinity());
  std::vector<Clearances> bound(std::size_t(n + 1), unknown);  // lower bounds on each sample's distances
  auto from_known = [&](const Clearances& d) {
    Clearances b = unknown;
    for (Eigen::Index g = 0; g < m && g < d.size(); ++g)
      if (!std::isnan(d[g])) b[g] = d[g];
    return b;
  };
  bound[0] = from_known(d0);
  bound[std::size_t(n)] = from_known(dn);
  auto take = [&](int i, const Clearances& need) {
    const auto [free, d] = measure(i, need);
    if (!free) return false;
    bound[std::size_t(i)] = from_known(d);
    return true;
  };
  if (check_n && !take(n, everything)) return false;
  if (check_0 && !take(0, everything)) return false;
  const bool certify = step.allFinite() && (step.array() >= 0).all();
  // What sample mid of span [lo, hi] can prove: its neighbours up to the span's ends.
  auto wanted = [&](int lo, int mid, int hi) {
    const int k = std::max(mid - lo, hi - mid) - 1;
    Clearances need = Clearances::Zero(m);
    if (certify && k > 0) need = (kSweepMargin + (double(k) + 1e-3) * step.array()).matrix();
    return need;
  };
  // How many samples next to a sample with bound b entry g proves (a span's length when step 0).
  auto reach = [&](double b, double s, int span) {
    if (!(b > kSweepMargin)) return 0.0;
    return s > 0 ? std::floor((b - kSweepMargin) / s * (1 - 1e-12)) : double(span);
  };
  std::vector<std::pair<int, int>> spans{{0, n}};
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const auto [lo, hi] = spans[k];
    if (hi - lo < 2) continue;
    const int mid = (lo + hi) / 2;
    if (certify) {
      const Clearances& blo = bound[std::size_t(lo)];
      const Clearances& bhi = bound[std::size_t(hi)];
      // Entry g of samples lo + 1 .. lo + reach(blo_g) and hi - reach(bhi_g) .. hi - 1 is covered:
      // the whole span is proved when every entry covers it.
      bool whole = true;
      for (Eigen::Index g = 0; g < m && whole; ++g)
        whole = reach(blo[g], step[g], hi - lo) + reach(bhi[g], step[g], hi - lo) >= double(hi - lo - 1);
      if (whole) continue;
      // Each entry from the nearer-covering end (every entry a lower bound, covered or not).
      const Clearances proved = (blo.array() - (mid - lo) * step.array()).max(bhi.array() - (hi - mid) * step.array()).matrix();
      if ((proved.array() > kSweepMargin).all()) {
        bound[std::size_t(mid)] = proved;  // proved free, not checked; its bounds carry on
      } else if (!take(mid, wanted(lo, mid, hi))) {
        return false;
      }
    } else if (!take(mid, Clearances::Zero(m))) {
      return false;
    }
    spans.push_back({lo, mid});
    spans.push_back({mid, hi});
  }
  return true;
}

/// The same with one entry (a scalar certificate and step): `measure(i)` or `measure(i, need)`
/// returns {free, distance}.
template <class Measure>
bool certified_motion(int n, double step, double d0, double dn, bool check_0, bool check_n, const Measure& measure_at) {
  auto one = [](double x) { return Clearances::Constant(1, x); };
  return certified_motion(n, one(step), one(d0), one(dn), check_0, check_n, [&](int i, const Clearances& need) {
    std::pair<bool, double> r;
    if constexpr (std::is_invocable_v<const Measure&, int, double>)
      r = measure_at(i, need[0]);
    else
      r = measure_at(i);
    return std::pair<bool, Clearances>{r.first, one(r.second)};
  });
}

}  // namespace posture::bench
