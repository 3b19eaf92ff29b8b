// Medians, percentiles and success rates over benchmark rows.
#include "posture/bench_stats.hpp"

#include <algorithm>
#include <cmath>

namespace posture::bench {

double percentile(std::vector<double> values, double p) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }), values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * double(values.size() - 1);
  const auto lo = std::size_t(std::floor(pos));
  const auto hi = std::min(lo + 1, values.size() - 1);
  const double f = pos - double(lo);
  return values[lo] + f * (values[hi] - values[lo]);
}

double column_value(const BenchRow& r, const std::string& c) {
  if (c == "problem") return r.problem;
  if (c == "difficulty") return r.difficulty;
  if (c == "run") return r.run;
  if (c == "dofs") return r.dofs;
  if (c == "solved") return r.solved ? 1.0 : 0.0;
  if (c == "time_s") return r.time_s;
  if (c == "collision_checks") return r.collision_checks;
  if (c == "cells_visited") return r.cells_visited;
  if (c == "cells_checked_share") return r.cells_checked_share;
  if (c == "path_length") return r.path_length;
  if (c == "min_clearance") return r.min_clearance;
  if (c == "comfort") return r.comfort;
  if (c == "obstacles") return r.obstacles;
  if (c == "spacing") return r.spacing;
  if (c == "sensors") return r.sensors;
  if (c == "potential") return r.potential;
  if (c == "potential_error") return r.potential_error;
  if (c == "distance") return r.distance;
  if (c == "distance_error") return r.distance_error;
  if (c == "missed_collisions") return r.missed_collisions;
  if (c == "penetrating_pairs") return r.penetrating_pairs;
  if (c == "pairs") return r.pairs;
  if (c == "reference_time_s") return r.reference_time_s;
  if (c == "cpu_time_s") return r.cpu_time_s;
  return kNaN;
}

std::vector<double> column_values(const std::vector<BenchRow>& rows, const std::string& column,
                                  const std::string& method, bool solved_only) {
  std::vector<double> out;
  for (const auto& r : rows) {
    if (!method.empty() && r.method != method) continue;
    if (solved_only && !r.solved) continue;
    const double v = column_value(r, column);
    if (!std::isnan(v)) out.push_back(v);
  }
  return out;
}

std::vector<std::string> methods_of(const std::vector<BenchRow>& rows) {
  std::vector<std::string> out;
  for (const auto& r : rows)
    if (std::find(out.begin(), out.end(), r.method) == out.end()) out.push_back(r.method);
  return out;
}

std::vector<BenchRow> rows_of_suite(const std::vector<BenchRow>& rows, const std::string& suite) {
  std::vector<BenchRow> out;
  for (const auto& r : rows)
    if (r.suite == suite) out.push_back(r);
  return out;
}

double success_within(const std::vector<BenchRow>& rows, const std::string& method, double budget) {
  std::size_t n = 0, ok = 0;
  for (const auto& r : rows) {
    if (r.method != method) continue;
    ++n;
    if (r.solved && r.time_s <= budget) ++ok;
  }
  return n ? double(ok) / double(n) : kNaN;
}

double success_rate(const std::vector<BenchRow>& rows, const std::string& method) {
  std::size_t n = 0, ok = 0;
  for (const auto& r : rows) {
    if (r.method != method) continue;
    ++n;
    ok += r.solved ? 1 : 0;
  }
  return n ? double(ok) / double(n) : kNaN;
}

}  // namespace posture::bench
