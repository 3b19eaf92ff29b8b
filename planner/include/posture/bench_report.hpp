#pragma once
// Writing a benchmark run's outputs into a directory, all atomically (each file is written to a
// temporary name and renamed):
//   results.csv           one row per problem × method × run (bench_result.hpp)
//   summary.md            per suite: medians, 95th percentiles and success rates per method
//   <suite>_success.svg   success rate against time budget (planning suites)
//   <suite>_time.svg      time distributions per method (box plots)
//   distance_error.svg    distance error against time as the sensor spacing varies
//   <suite>.log           OMPL benchmark log (ompl_benchmark_statistics.py reads it)
//   manifest.json         suite seed, quick flag, shard, budgets (used by `posture bench merge`)
#include <cstdint>
#include <string>
#include <vector>

#include "posture/bench_result.hpp"

namespace posture::bench {

struct RunInfo {
  std::vector<std::string> suites;  // suites in this run, in order
  std::uint64_t seed = 1;
  bool quick = false;
  int shard_index = 0, shard_count = 1;  // shard of the run (merged: 0/1)
  double time_limit = 1.0;               // wall-clock cap per planning run (s)
  int check_budget = 0;                  // collision-check budget per planning run
  long neutral_witness_checks = 0;       // escape: checks of the lattice witness search (0: off)
  double total_seconds = 0.0;            // wall time spent
  std::string host;                      // machine name
  std::string started;                   // "2026-12-13 14:00:00 UTC"
  std::vector<std::string> setup;        // per suite (same order): the setup description
};

/// summary.md text.
std::string summary_markdown(const std::vector<BenchRow>& rows, const RunInfo& info);
/// OMPL benchmark log of one suite's rows (each method is a "planner"; each row a run).
std::string ompl_log(const std::vector<BenchRow>& rows, const RunInfo& info, const std::string& suite,
                     const std::string& setup);
/// The plots of one suite: file name -> SVG text.
std::vector<std::pair<std::string, std::string>> suite_plots(const std::vector<BenchRow>& rows, const std::string& suite,
                                                             double time_limit);
std::string manifest_json(const RunInfo& info);
/// Reads DIR/manifest.json (InputError naming the file and field).
RunInfo read_manifest(const std::string& path);

/// Writes every output file for `rows` into `dir` (created if missing).
void write_outputs(const std::string& dir, const std::vector<BenchRow>& rows, const RunInfo& info);

}  // namespace posture::bench
