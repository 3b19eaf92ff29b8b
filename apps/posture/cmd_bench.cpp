// posture bench: the benchmark suites (escape, reach, distance, all) and `bench merge` of shards.
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "command.hpp"
#include "posture/bench_report.hpp"
#include "posture/bench_suite.hpp"
#include "posture/error.hpp"
#include "progress.hpp"

namespace {

using namespace posture;

struct BenchArgs {
  std::vector<std::string> positional;
  bool quick = false;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string shard = "0/1";
  std::string out;
  std::string figure = "figures/human.json";
  double time_limit = 1.0;
  int checks = 0;
  std::string methods;  // comma-separated subset (escape, reach)
  std::string problems;  // comma-separated problem indices
  long neutral_witness = 0;  // escape: checks of the lattice witness search (0: off)
};

/// Splits "a,b,c" into its items; an empty item is refused naming `option` and an example.
std::vector<std::string> split_list(const std::string& text, const std::string& option, const std::string& example) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (;;) {
    const auto comma = text.find(',', from);
    const std::string item = text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (item.empty()) throw InputError("", option, "empty item in '" + text + "'; give e.g. " + example);
    out.push_back(item);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return out;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "UNKNOWN";
  return buf;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return buf;
}

void parse_shard(const std::string& text, int& k, int& n) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t p1 = 0, p2 = 0;
    k = std::stoi(text.substr(0, slash), &p1);
    n = std::stoi(text.substr(slash + 1), &p2);
    if (p1 != slash || p2 != text.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::logic_error&) {
    throw InputError("", "--shard", "'" + text + "' is not K/N; give e.g. --shard 0/4 (K from 0 to N-1)");
  }
  if (n < 1 || k < 0 || k >= n)
    throw InputError("", "--shard", "'" + text + "' needs 0 <= K < N; give e.g. --shard 0/4");
}

int run_suites(const BenchArgs& a) {
  const std::string& what = a.positional[0];
  std::vector<std::string> suites;
  if (what == "all")
    suites = {"escape", "reach", "distance"};
  else if (what == "escape" || what == "reach" || what == "distance")
    suites = {what};
  else
    throw InputError("", "SUITE", "unknown suite '" + what + "'; use escape, reach, distance, all or merge");
  if (a.positional.size() > 1)
    throw InputError("", "SUITE", "takes one suite name; got '" + a.positional[1] + "' too");
  if (a.out.empty()) throw InputError("", "--out", "missing; give the output directory, e.g. --out bench-out");
  if (a.threads < 1) throw InputError("", "--threads", "must be at least 1");
  if (!(a.time_limit > 0)) throw InputError("", "--time-limit", "must be positive (seconds)");
  if (a.checks < 0) throw InputError("", "--checks", "must be >= 0 (0: the suite's default)");
  bench::SuiteOptions o;
  o.quick = a.quick;
  o.seed = a.seed;
  o.threads = a.threads;
  parse_shard(a.shard, o.shard_index, o.shard_count);
  o.figure = cli::data_path(a.figure);
  o.time_limit = a.time_limit;
  o.check_budget = a.checks;
  if (a.neutral_witness < 0) throw InputError("", "--neutral-witness", "must be >= 0 checks (0: off), e.g. 400000");
  o.neutral_witness_checks = a.neutral_witness;
  if (!a.methods.empty()) {
    if (what != "escape" && what != "reach")
      throw InputError("", "--methods", "applies to the escape and reach suites only; drop it or name one of them");
    o.methods = split_list(a.methods, "--methods", "full,RRTConnect");
  }
  if (!a.problems.empty())
    for (const std::string& item : split_list(a.problems, "--problems", "17,40,47")) {
      std::size_t used = 0;
      int index = -1;
      try {
        index = std::stoi(item, &used);
      } catch (const std::logic_error&) {
        used = 0;
      }
      if (used != item.size() || index < 0)
        throw InputError("", "--problems", "'" + item + "' is not a problem index (0, 1, ...); give e.g. 17,40,47");
      o.problems.push_back(index);
    }
  bench::RunInfo info;
  info.suites = suites;
  info.seed = o.seed;
  info.quick = o.quick;
  info.shard_index = o.shard_index;
  info.shard_count = o.shard_count;
  info.time_limit = o.time_limit;
  info.check_budget = o.check_budget > 0 ? o.check_budget : (o.quick ? 3000 : 20000);
  info.neutral_witness_checks = o.neutral_witness_checks;
  info.host = host_name();
  info.started = utc_now();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<bench::BenchRow> rows;
  for (const auto& name : suites) {
    std::unique_ptr<bench::Suite> suite;
    try {
      suite = bench::make_suite(name, o);
    } catch (const std::invalid_argument& e) {
      if (o.methods.empty()) throw;
      throw InputError("", "--methods", e.what());
    }
    for (int index : o.problems)
      if (index >= suite->problem_count())
        throw InputError("", "--problems", "problem " + std::to_string(index) + " is beyond the " + name + " suite's " +
                                               std::to_string(suite->problem_count()) + " problems (0 to " +
                                               std::to_string(suite->problem_count() - 1) + ")");
    info.setup.push_back(suite->describe());
    cli::Progress bar("bench " + name, 0);
    auto part = bench::run_suite(*suite, o, [&](std::size_t done, std::size_t total, const std::string& label) {
      (void)total;
      bar.set(done, label);
    });
    bar.finish();
    rows.insert(rows.end(), part.begin(), part.end());
  }
  info.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bench::write_outputs(a.out, rows, info);
  if (!cli::global_options().quiet)
    std::cout << "posture bench: " << rows.size() << " rows in " << info.total_seconds << " s; wrote " << a.out
              << "/{results.csv,summary.md,*.svg,*.log}\n";
  return cli::kOk;
}

int run_merge(const BenchArgs& a) {
  if (a.positional.size() < 2)
    throw InputError("", "merge", "give the shard directories to merge: posture bench merge DIR... --out DIR");
  if (a.out.empty()) throw InputError("", "--out", "missing; give the merged output directory");
  std::vector<bench::BenchRow> rows;
  bench::RunInfo merged;
  std::set<int> shards;
  std::set<std::string> hosts;
  for (std::size_t i = 1; i < a.positional.size(); ++i) {
    const std::filesystem::path dir(a.positional[i]);
    const std::string manifest = (dir / "manifest.json").string();
    if (!std::filesystem::exists(manifest))
      throw InputError(manifest, "", "missing; give a directory written by `posture bench ... --out DIR`");
    const bench::RunInfo info = bench::read_manifest(manifest);
    if (i == 1) {
      merged = info;
      merged.total_seconds = 0;
    } else {
      if (info.seed != merged.seed) throw InputError(manifest, "seed", "differs from the first directory's; merge shards of one run");
      if (info.quick != merged.quick) throw InputError(manifest, "quick", "differs from the first directory's");
      if (info.suites != merged.suites) throw InputError(manifest, "suites", "differ from the first directory's");
      // Shards of one run share its budgets and its problems (the neutral witness can change
      // which problems are generated): rows run under other settings are not comparable.
      if (info.time_limit != merged.time_limit)
        throw InputError(manifest, "time_limit", "differs from the first directory's; give every shard the same --time-limit");
      if (info.check_budget != merged.check_budget)
        throw InputError(manifest, "check_budget", "differs from the first directory's; give every shard the same --checks");
      if (info.neutral_witness_checks != merged.neutral_witness_checks)
        throw InputError(manifest, "neutral_witness_checks",
                         "differs from the first directory's; give every shard the same --neutral-witness");
      if (info.shard_count != merged.shard_count)
        throw InputError(manifest, "shard", "has a different shard count N than the first directory's");
    }
    if (!shards.insert(info.shard_index).second)
      throw InputError(manifest, "shard", "shard " + std::to_string(info.shard_index) + " given twice");
    hosts.insert(info.host);
    merged.total_seconds += info.total_seconds;
    auto part = bench::read_csv_file((dir / "results.csv").string());
    rows.insert(rows.end(), part.begin(), part.end());
  }
  bench::sort_rows(rows);
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].suite == rows[i - 1].suite && rows[i].problem == rows[i - 1].problem &&
        rows[i].method == rows[i - 1].method && rows[i].run == rows[i - 1].run)
      throw InputError("", "merge", "row " + rows[i].suite + " problem " + std::to_string(rows[i].problem) + " " +
                                        rows[i].method + " appears in two directories; merge distinct shards");
  if (int(shards.size()) != merged.shard_count)
    std::cerr << "posture bench merge: warning: " << shards.size() << " of " << merged.shard_count
              << " shards given; the merged results are partial\n";
  else
    merged.shard_index = 0, merged.shard_count = 1;
  merged.host.clear();
  for (const auto& h : hosts) merged.host += (merged.host.empty() ? "" : "+") + h;
  bench::write_outputs(a.out, rows, merged);
  if (!cli::global_options().quiet)
    std::cout << "posture bench merge: " << rows.size() << " rows; wrote " << a.out << "\n";
  return cli::kOk;
}

std::function<int()> setup_bench(CLI::App& sub) {
  auto a = std::make_shared<BenchArgs>();
  sub.add_option("SUITE", a->positional,
                 "escape, reach, distance or all; or `merge DIR...` to join shard directories")
      ->required();
  sub.add_flag("--quick", a->quick, "The small version of each suite (under 2 minutes; run in CI)");
  sub.add_option("--seed", a->seed, "Suite seed (problems and runs derive their seeds from it; default 1)");
  sub.add_option("--threads", a->threads, "Worker threads (results identical to one thread; default 1)");
  sub.add_option("--shard", a->shard, "Run every N-th problem from K (K/N, K from 0), e.g. 2/8 for a job array");
  sub.add_option("--out", a->out, "Output directory (results.csv, summary.md, SVG plots, OMPL logs)");
  sub.add_option("--figure", a->figure, "Figure file (default figures/human.json)");
  sub.add_option("--time-limit", a->time_limit,
                 "Time budget per planning run in s for the success-rate columns (default 1; runs stop at 10x)");
  sub.add_option("--checks", a->checks, "Collision-check budget per planning run (default 20000; quick 3000)");
  sub.add_option("--methods", a->methods,
                 "escape/reach: run only these methods, comma-separated (e.g. full,RRTConnect; default all)");
  sub.add_option("--problems", a->problems,
                 "Run only these problems, by index, comma-separated (e.g. 17,40,47; combined with --shard)");
  sub.add_option("--neutral-witness", a->neutral_witness,
                 "escape: give the problems RRTConnect proved solvable a planner-neutral witness too, by an\n"
                 "exhaustive lattice flood fill of up to this many checks (e.g. 400000; default 0: off)");
  return [a] { return a->positional.at(0) == "merge" ? run_merge(*a) : run_suites(*a); };
}

posture::cli::CommandRegistrar reg{
    "bench",
    "Run a benchmark suite (escape, reach, distance, all) or merge shard results.\n"
    "Example: posture bench distance --quick --threads 2 --out bench-out",
    setup_bench};

}  // namespace
