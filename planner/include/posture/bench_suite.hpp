#pragma once
// The benchmark framework: a Suite is a list of problems and methods; run_suite runs every
// (problem of this shard) × method × run job, on N threads, and returns the rows in canonical
// order. Every random choice of a job comes from its seed, derived from the suite seed, the
// problem index and the run index only, so results do not depend on threads, shards or order
// (wall-clock columns aside).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "posture/bench_result.hpp"

namespace posture::bench {

struct SuiteOptions {
  bool quick = false;          // the small CI version of each suite
  std::uint64_t seed = 1;      // suite seed
  int threads = 1;             // worker threads (>= 1)
  int shard_index = 0;         // run problems shard_index, shard_index + shard_count, ...
  int shard_count = 1;
  std::string figure = "figures/human.json";  // resolved figure file
  double time_limit = 1.0;     // planning: wall-clock budget per run (s)
  int check_budget = 0;        // planning: collision-check budget per run (0: the suite's default)
  std::vector<std::string> methods;  // planning: run only these methods (empty: all of the suite's)
  std::vector<int> problems;   // run only these problem indices (empty: all; combined with the shard)
  /// escape: check budget of the planner-neutral (lattice) witness search for the problems whose
  /// witness came from RRTConnect (0: none; bench_planning.hpp's make_escape_problem)
  long neutral_witness_checks = 0;
};

/// The indices of the `count` problems run under `options`: its shard (shard_problems), and of
/// those the ones in its problem list if one is given. Throws std::invalid_argument on a bad shard.
std::vector<int> selected_problems(const SuiteOptions& options, int count);

/// SplitMix64 mixing of (seed, a, b): the seed of problem a, run b.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0);

/// Problem indices of shard k of n (k in [0, n)): k, k + n, k + 2n, ... below count.
std::vector<int> shard_problems(int count, int k, int n);

class Suite {
 public:
  virtual ~Suite() = default;
  virtual std::string name() const = 0;
  virtual int problem_count() const = 0;
  virtual const std::vector<std::string>& methods() const = 0;
  virtual int runs() const = 0;
  /// One job. Called concurrently for different jobs: must only read shared state.
  virtual BenchRow run(int problem, int method, int run, std::uint64_t seed) const = 0;
  /// Text for the OMPL log's setup block.
  virtual std::string describe() const = 0;
  /// Time limit per run (s) reported in the OMPL log.
  virtual double time_limit() const = 0;
};

/// Progress callback: jobs done, jobs total, label of the job just finished.
using ProgressFn = std::function<void(std::size_t, std::size_t, const std::string&)>;

/// Runs the shard of `suite` selected by options (threads, shard); rows sorted (sort_rows).
std::vector<BenchRow> run_suite(const Suite& suite, const SuiteOptions& options, const ProgressFn& progress = {});

/// Builds a suite by name ("escape", "reach", "distance"); throws std::invalid_argument otherwise.
std::unique_ptr<Suite> make_suite(const std::string& name, const SuiteOptions& options);

}  // namespace posture::bench
