// The suite runner: seeds, shards and a thread pool over problem × method × run jobs.
#include "posture/bench_suite.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace posture::bench {

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(mix(seed) ^ a) ^ (b * 0x632be59bd9b4e019ULL + 1));
}

std::vector<int> shard_problems(int count, int k, int n) {
  if (n < 1 || k < 0 || k >= n) throw std::invalid_argument("shard K/N needs 0 <= K < N");
  std::vector<int> out;
  for (int i = k; i < count; i += n) out.push_back(i);
  return out;
}

std::vector<int> selected_problems(const SuiteOptions& options, int count) {
  std::vector<int> out;
  for (int i : shard_problems(count, options.shard_index, options.shard_count))
    if (options.problems.empty() || std::find(options.problems.begin(), options.problems.end(), i) != options.problems.end())
      out.push_back(i);
  return out;
}

std::vector<BenchRow> run_suite(const Suite& suite, const SuiteOptions& options, const ProgressFn& progress) {
  struct Job {
    int problem, method, run;
  };
  std::vector<Job> jobs;
  const int methods = int(suite.methods().size());
  for (int p : selected_problems(options, suite.problem_count())) {
    for (int r = 0; r < suite.runs(); ++r)
      for (int m = 0; m < methods; ++m) jobs.push_back({p, m, r});
  }
  std::vector<BenchRow> rows(jobs.size());
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      {
        std::lock_guard lock(mutex);
        if (error) return;
      }
      const Job& j = jobs[i];
      try {
        rows[i] = suite.run(j.problem, j.method, j.run, derive_seed(options.seed, std::uint64_t(j.problem), std::uint64_t(j.run)));
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        return;
      }
      std::lock_guard lock(mutex);
      ++done;
      if (progress)
        progress(done, jobs.size(),
                 suite.name() + " #" + std::to_string(j.problem) + " " + suite.methods()[std::size_t(j.method)]);
    }
  };
  const int threads = std::max(1, options.threads);
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  sort_rows(rows);
  return rows;
}

}  // namespace posture::bench

#include "posture/bench_distance.hpp"
#include "posture/bench_planning.hpp"

namespace posture::bench {

std::unique_ptr<Suite> make_suite(const std::string& name, const SuiteOptions& options) {
  if (name == "distance") return make_distance_suite(options);
  if (name == "escape") return make_escape_suite(options);
  if (name == "reach") return make_reach_suite(options);
  throw std::invalid_argument("unknown suite '" + name + "'; use escape, reach, distance or all");
}

}  // namespace posture::bench
