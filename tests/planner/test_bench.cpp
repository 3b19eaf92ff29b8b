// The benchmark suite: file formats (CSV, summary, SVG, OMPL log), seeds, threads, shards, merge,
// bad input, and the escape problem generator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/cli_run.hpp"
#include "posture/avoidance_model.hpp"
#include "posture/bench_planning.hpp"
#include "posture/bench_report.hpp"
#include "posture/bench_stats.hpp"
#include "posture/bench_suite.hpp"
#include "posture/bench_svg.hpp"
#include "posture/error.hpp"

namespace fs = std::filesystem;
using namespace posture;
using namespace posture::bench;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("posture-test-bench-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  return d;
}

/// results.csv with the wall-clock columns blanked (every method's rows, OMPL's included: each
/// OMPL run re-seeds OMPL's seed generator from the run's seed, see bench_ompl.cpp).
std::string deterministic_csv(const fs::path& dir) {
  return to_csv(read_csv_file((dir / "results.csv").string()), /*with_timing=*/false);
}

/// A minimal XML well-formedness check: balanced tags, quoted attributes, known entities.
bool well_formed_xml(const std::string& s, std::string* why) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  auto fail = [&](const std::string& w) {
    *why = w + " at " + std::to_string(i);
    return false;
  };
  while (i < s.size()) {
    if (s[i] == '&') {
      const auto semi = s.find(';', i);
      if (semi == std::string::npos) return fail("bare &");
      const std::string ent = s.substr(i, semi - i + 1);
      if (ent != "&amp;" && ent != "&lt;" && ent != "&gt;" && ent != "&quot;" && ent != "&apos;")
        return fail("unknown entity " + ent);
      i = semi + 1;
      continue;
    }
    if (s[i] != '<') {
      if (s[i] == '>') return fail("bare >");
      ++i;
      continue;
    }
    const auto end = s.find('>', i);
    if (end == std::string::npos) return fail("unclosed tag");
    std::string tag = s.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.rfind("?xml", 0) == 0) continue;
    if (tag.empty()) return fail("empty tag");
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) return fail("mismatched </" + tag.substr(1) + ">");
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.pop_back();
    // Attributes: name="value" pairs with even quotes.
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return fail("unbalanced quotes in <" + tag + ">");
    if (tag.find('<') != std::string::npos) return fail("< inside a tag");
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n"));
    if (!self_closing) stack.push_back(name);
  }
  if (!stack.empty()) return fail("unclosed <" + stack.back() + ">");
  return true;
}

/// Reads an OMPL benchmark log the way ompl_benchmark_statistics.py (OMPL 1.5) does, checking
/// each line it relies on. Returns planner name -> number of runs; throws on a structural error.
std::map<std::string, int> read_ompl_log(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  auto next = [&]() {
    if (!std::getline(in, line)) throw std::runtime_error("log ends early");
    return line;
  };
  auto words = [](const std::string& l) {
    std::istringstream ws(l);
    std::vector<std::string> w;
    std::string x;
    while (ws >> x) w.push_back(x);
    return w;
  };
  auto expect_suffix = [&](const std::string& l, const std::vector<std::string>& suffix) {
    const auto w = words(l);
    if (w.size() < suffix.size() + 1) throw std::runtime_error("short line: " + l);
    for (std::size_t k = 0; k < suffix.size(); ++k)
      if (w[w.size() - suffix.size() + k] != suffix[k]) throw std::runtime_error("unexpected line: " + l);
    std::stod(w[0]);  // the value
  };
  if (words(next()).at(1) != "version") throw std::runtime_error("no version line");
  if (words(next()).at(0) != "Experiment") throw std::runtime_error("no experiment line");
  if (words(next()).at(0) != "Running") throw std::runtime_error("no host line");
  if (words(next()).at(0) != "Starting") throw std::runtime_error("no date line");
  for (int block = 0; block < 2; ++block) {  // setup and cpu info blocks
    if (next() != "<<<|") throw std::runtime_error("no <<<| block");
    while (next() != "|>>>") {
    }
  }
  expect_suffix(next(), {"is", "the", "random", "seed"});
  expect_suffix(next(), {"seconds", "per", "run"});
  expect_suffix(next(), {"MB", "per", "run"});
  expect_suffix(next(), {"runs", "per", "planner"});
  expect_suffix(next(), {"seconds", "spent", "to", "collect", "the", "data"});
  const auto enums = words(next());
  if (enums.size() < 3 || enums[1] != "enum") throw std::runtime_error("no enum count");
  for (int k = 0; k < std::stoi(enums[0]); ++k)
    if (next().find('|') == std::string::npos) throw std::runtime_error("bad enum line");
  const auto planners = words(next());
  if (planners.size() != 2 || planners[1] != "planners") throw std::runtime_error("no planner count");
  std::map<std::string, int> out;
  for (int p = 0; p < std::stoi(planners[0]); ++p) {
    const std::string name = next();
    const int common = std::stoi(words(next()).at(0));
    for (int k = 0; k < common; ++k) next();
    const int props = std::stoi(words(next()).at(0));
    for (int k = 0; k < props; ++k) {
      const auto w = words(next());
      static const std::set<std::string> types = {"REAL", "INTEGER", "BOOLEAN", "ENUM", "VARCHAR(512)"};
      if (w.size() < 2 || !types.count(w.back())) throw std::runtime_error("bad property line: " + line);
    }
    const int runs = std::stoi(words(next()).at(0));
    for (int r = 0; r < runs; ++r) {
      next();
      // values separated by "; ", each empty or a number, with a trailing "; "
      if (line.size() < 2 || line.substr(line.size() - 2) != "; ") throw std::runtime_error("bad run line: " + line);
      int cells = 0;
      std::size_t pos = 0;
      while (pos < line.size()) {
        const auto sep = line.find("; ", pos);
        const std::string cell = line.substr(pos, sep - pos);
        if (!cell.empty()) std::stod(cell);
        ++cells;
        pos = sep + 2;
      }
      if (cells != props) throw std::runtime_error("run line has " + std::to_string(cells) + " values, not " + std::to_string(props));
    }
    if (next() != ".") throw std::runtime_error("planner block not ended by '.'");
    out[name] = runs;
  }
  return out;
}

BenchRow sample_row(int problem, const std::string& method) {
  BenchRow r;
  r.suite = "escape";
  r.problem = problem;
  r.family = "box";
  r.difficulty = 2;
  r.method = method;
  r.seed = derive_seed(1, std::uint64_t(problem));
  r.dofs = 4;
  r.solved = problem % 2 == 0;
  r.time_s = 0.001 * (problem + 1);
  r.collision_checks = 100.0 * (problem + 1);
  r.path_length = 1.0 / 3.0;
  return r;
}

}  // namespace

TEST(BenchStats, PercentilesInterpolateBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 95), 4.8);
  EXPECT_DOUBLE_EQ(percentile({7}, 95), 7);
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_DOUBLE_EQ(median({1, kNaN, 3}), 2.0);
}

TEST(BenchStats, SuccessWithinBudgetCountsSolvedRunsNoSlowerThanTheBudget) {
  std::vector<BenchRow> rows;
  for (int p = 0; p < 4; ++p) rows.push_back(sample_row(p, "m"));  // solved: p = 0 (1 ms), 2 (3 ms)
  EXPECT_DOUBLE_EQ(success_within(rows, "m", 0.0015), 0.25);
  EXPECT_DOUBLE_EQ(success_within(rows, "m", 0.01), 0.5);
  EXPECT_DOUBLE_EQ(success_rate(rows, "m"), 0.5);
}

TEST(BenchSeeds, ShardsPartitionTheProblemsAndSeedsDependOnProblemAndRunOnly) {
  std::vector<int> all;
  for (int k = 0; k < 3; ++k)
    for (int p : shard_problems(10, k, 3)) all.push_back(p);
  std::sort(all.begin(), all.end());
  std::vector<int> expected(10);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(all, expected);
  EXPECT_THROW(shard_problems(10, 3, 3), std::invalid_argument);
  EXPECT_EQ(derive_seed(5, 3, 1), derive_seed(5, 3, 1));
  EXPECT_NE(derive_seed(5, 3, 1), derive_seed(5, 4, 1));
  EXPECT_NE(derive_seed(5, 3, 1), derive_seed(5, 3, 2));
  EXPECT_NE(derive_seed(5, 3, 1), derive_seed(6, 3, 1));
}

TEST(BenchCsv, RoundTripsAndRejectsMalformedFilesNamingLineAndColumn) {
  std::vector<BenchRow> rows = {sample_row(0, "RRTConnect"), sample_row(1, "full")};
  rows[1].witness = "via";
  const std::string text = to_csv(rows);
  EXPECT_EQ(to_csv(parse_csv(text, "r.csv")), text);
  EXPECT_EQ(parse_csv(text, "r.csv")[1].witness, "via");
  const auto header_end = text.find('\n');
  EXPECT_EQ(text.substr(0, header_end).find("suite,problem,family,difficulty,method,run,seed"), 0u);
  // A bad number in a known column.
  std::string bad = text;
  bad.replace(bad.find(",0.333333333"), 12, ",zero");
  try {
    parse_csv(bad, "r.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "r.csv");
    EXPECT_NE(e.field().find("line 2 column path_length"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_csv("a,b\n", "r.csv"), InputError);
  EXPECT_THROW(parse_csv(text.substr(0, header_end + 1) + "escape,1,box\n", "r.csv"), InputError);
}

// A results.csv written before the cpu_time_s column (session 13) still reads, that column empty,
// so shards of an older run merge with newer ones; a header missing any other column does not.
TEST(BenchCsv, FileFromBeforeTheCpuTimeColumnReadsWithItEmpty) {
  std::vector<BenchRow> rows = {sample_row(0, "RRTConnect"), sample_row(1, "full")};
  rows[0].cpu_time_s = 0.25;
  rows[1].cpu_time_s = 0.5;
  const std::string text = to_csv(rows);
  auto split_line = [](const std::string& line) {  // results.csv cells hold no commas
    std::vector<std::string> cells(1);
    for (char c : line)
      if (c == ',')
        cells.emplace_back();
      else
        cells.back().push_back(c);
    return cells;
  };
  const auto header = split_line(text.substr(0, text.find('\n')));
  const auto at = std::size_t(std::find(header.begin(), header.end(), "cpu_time_s") - header.begin());
  ASSERT_LT(at, header.size());
  auto drop = [&](const std::string& line, std::size_t k) {
    auto cells = split_line(line);
    cells.erase(cells.begin() + std::ptrdiff_t(k));
    std::string out;
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    return out + "\n";
  };
  auto older = [&](std::size_t k) {
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line)) out += drop(line, k);
    return out;
  };
  const std::vector<BenchRow> read = parse_csv(older(at), "old.csv");
  ASSERT_EQ(read.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(std::isnan(read[i].cpu_time_s)) << i;
    BenchRow expect = rows[i];
    expect.cpu_time_s = read[i].cpu_time_s;
    EXPECT_EQ(to_csv({read[i]}), to_csv({expect})) << "every other column as written";
  }
  EXPECT_THROW(parse_csv(older(at - 1), "old.csv"), InputError) << "another column missing";
}

TEST(BenchSvg, ChartsAreWellFormedXmlWithEscapedText) {
  SvgChart c("a <title> & \"quotes\"", "x", "y");
  c.set_log_x(true);
  c.add_series({"m<1>", {{1e-3, 0.0}, {1e-2, 50.0}, {1.0, 100.0}}, true, true});
  c.add_series({"empty", {}, false, true});
  std::string why;
  EXPECT_TRUE(well_formed_xml(c.render(), &why)) << why;
  SvgChart b("boxes", "method", "time (s)");
  b.set_log_y(true);
  b.add_box({"a&b", 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 10});
  b.add_box({"none", 0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(well_formed_xml(b.render(), &why)) << why;
  EXPECT_FALSE(well_formed_xml("<svg><g></svg>", &why));  // the checker itself rejects bad XML
}

TEST(BenchOmplLog, HasTheStructureOmplBenchmarkStatisticsReads) {
  std::vector<BenchRow> rows;
  for (int p = 0; p < 3; ++p) {
    rows.push_back(sample_row(p, "RRTConnect"));
    rows.push_back(sample_row(p, "descent+walk"));
  }
  RunInfo info;
  info.suites = {"escape"};
  info.setup = {"two lines\nof setup"};
  const auto planners = read_ompl_log(ompl_log(rows, info, "escape", info.setup[0]));
  ASSERT_EQ(planners.size(), 2u);
  EXPECT_EQ(planners.at("geometric_RRTConnect"), 3);
  EXPECT_EQ(planners.at("posture_descent_walk"), 3);
}

TEST(BenchEscape, GeneratesAHundredFreeGradedTrapProblems) {
  const Figure figure = load_figure(std::string(POSTURE_DATA_DIR) + "/figures/human.json");
  std::map<std::string, int> families;
  std::set<int> difficulties;
  std::map<std::string, int> witness_kinds;
  int blocked = 0;
  for (int i = 0; i < 100; ++i) {
    const PlanningProblem p = make_escape_problem(figure, i, derive_seed(1, std::uint64_t(i), 0xe5c));
    ++families[p.family];
    difficulties.insert(p.difficulty);
    blocked += p.straight_line_blocked ? 1 : 0;
    ASSERT_EQ(p.start.size(), Eigen::Index(p.dofs.size()));
    for (Eigen::Index k = 0; k < p.start.size(); ++k) {
      EXPECT_GE(p.start[k], p.lower[k]);
      EXPECT_LE(p.goal[k], p.upper[k]);
    }
    // Start and goal are free under the shared checker.
    const std::vector<bool> moving = moving_segments(figure, p.dofs);
    BodyProximityOptions o;
    BodyProximity body(figure, &p.scene, o, &moving, &p.q_base);
    EXPECT_TRUE(body.evaluate(p.full(p.start)).free) << "problem " << i;
    EXPECT_TRUE(body.evaluate(p.full(p.goal)).free) << "problem " << i;
    // Every problem can be solved: its witness runs from start to goal and is collision-free,
    // checked again here every 0.02 rad (finer than the generator's 0.05) by a checker of the
    // test's own.
    ASSERT_GE(p.witness.size(), 2u) << "problem " << i << " has no witness path";
    EXPECT_EQ(p.witness.front(), p.start) << "problem " << i;
    EXPECT_EQ(p.witness.back(), p.goal) << "problem " << i;
    ++witness_kinds[p.witness_kind];
    for (std::size_t k = 1; k < p.witness.size(); ++k) {
      const Eigen::VectorXd& a = p.witness[k - 1];
      const Eigen::VectorXd& b = p.witness[k];
      const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>() / 0.02)));
      for (int j = 0; j <= n; ++j) {
        const Eigen::VectorXd x = a + (b - a) * (double(j) / n);
        ASSERT_GE(body.evaluate(p.full(x)).clearance, -2e-3) << "problem " << i << " witness segment " << k;
      }
    }
    EXPECT_TRUE(path_free(figure, p, p.witness)) << "problem " << i;
    // The generator's checker asks BodyProximity::check for the verdict only (need 0): on the
    // straight start -> goal, sampled every 0.05 rad as it was, evaluate() gives the same verdict.
    {
      BodyProximityOptions shared = o;  // the suite's checker: only the searched DOFs' pairs
      shared.moving_dofs = p.dofs;
      BodyProximity checker(figure, &p.scene, shared, &moving, &p.q_base);
      const Eigen::VectorXd delta = p.goal - p.start;
      const int n = std::max(1, int(std::ceil(delta.lpNorm<Eigen::Infinity>() / 0.05)));
      bool blocked_by_evaluate = false;
      for (int j = 0; j <= n && !blocked_by_evaluate; ++j)
        blocked_by_evaluate = !checker.evaluate(p.full(p.start + delta * (double(j) / n))).free;
      EXPECT_EQ(p.straight_line_blocked, blocked_by_evaluate) << "problem " << i;
      EXPECT_EQ(path_free(figure, p, {p.start, p.goal}), !blocked_by_evaluate) << "problem " << i;
    }
    if (i < 5) {  // same seed, same problem
      const PlanningProblem again = make_escape_problem(figure, i, derive_seed(1, std::uint64_t(i), 0xe5c));
      EXPECT_EQ(again.start, p.start);
      EXPECT_EQ(again.scene.obstacles.size(), p.scene.obstacles.size());
    }
  }
  EXPECT_EQ(families.size(), 5u);
  for (const auto& [f, n] : families) EXPECT_EQ(n, 20) << f;
  EXPECT_EQ(difficulties.size(), 5u);
  EXPECT_GE(blocked, 50) << "most problems should be traps (straight joint-space path blocked)";
  for (const auto& [kind, n] : witness_kinds) std::cout << "[escape] witness " << kind << ": " << n << "\n";
}

// The CLI: a quick suite, its files, determinism across threads and shards, and bad input.
class BenchCli : public ::testing::Test {
 protected:
  static std::string args(const fs::path& out, const std::string& extra) {
    return "bench escape --quick --checks 400 --seed 3 " + extra + " --out " + test::quote(out.string());
  }
};

TEST_F(BenchCli, QuickRunWritesWellFormedFiles) {
  const fs::path out = temp_dir("files");
  const auto r = test::posture_cli("--quiet bench distance --quick --seed 2 --threads 2 --out " + test::quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv_file((out / "results.csv").string());
  ASSERT_FALSE(rows.empty());
  std::set<std::string> methods;
  std::map<int, double> analytic_distance;
  for (const auto& row : rows)
    if (row.method == "analytic") analytic_distance[row.problem] = row.distance;
  for (const auto& row : rows) {
    methods.insert(row.method);
    EXPECT_EQ(row.suite, "distance");
    if (row.method == "analytic") {
      EXPECT_DOUBLE_EQ(row.distance_error, 0.0);
      EXPECT_DOUBLE_EQ(row.missed_collisions, 0.0);
    }
    if (row.method.rfind("sensor_", 0) == 0) {
      EXPECT_GT(row.sensors, 0);
      // Sensors sit on the body's surface: the smallest distance they see is never below the
      // exact minimum signed distance (a point is never deeper than the penetration depth).
      ASSERT_TRUE(analytic_distance.count(row.problem));
      EXPECT_GE(row.distance, analytic_distance[row.problem] - 1e-6) << row.method << " problem " << row.problem;
      EXPECT_NEAR(row.distance_error, row.distance - analytic_distance[row.problem], 1e-6);
    }
  }
  EXPECT_TRUE(methods.count("analytic"));
  EXPECT_TRUE(methods.count("sensor_0.020"));
  const std::string summary = slurp(out / "summary.md");
  for (const auto& m : methods)
    if (m != "fcl") {
      EXPECT_NE(summary.find("| " + m + " |"), std::string::npos) << m;
    }
  EXPECT_NE(summary.find("Sensors match analytic accuracy"), std::string::npos);
  std::string why;
  for (const char* svg : {"distance_time.svg", "distance_error.svg"}) {
    ASSERT_TRUE(fs::exists(out / svg)) << svg;
    EXPECT_TRUE(well_formed_xml(slurp(out / svg), &why)) << svg << ": " << why;
  }
  const auto planners = read_ompl_log(slurp(out / "distance.log"));
  EXPECT_EQ(planners.size(), methods.size());
  EXPECT_EQ(read_manifest((out / "manifest.json").string()).seed, 2u);
  fs::remove_all(out);
}

TEST_F(BenchCli, PlanningSuiteIsIdenticalOnTwoThreadsAndWhenShardedAndMerged) {
  const fs::path one = temp_dir("one"), two = temp_dir("two"), s0 = temp_dir("s0"), s1 = temp_dir("s1"),
                 merged = temp_dir("merged"), other = temp_dir("other");
  ASSERT_EQ(test::posture_cli("--quiet " + args(one, "--threads 1")).code, 0);
  // A planning run's thread CPU time: measured, and on one thread no more than its wall time.
  for (const auto& row : read_csv_file((one / "results.csv").string())) {
    EXPECT_GT(row.cpu_time_s, 0.0) << row.method << " problem " << row.problem;
    EXPECT_LE(row.cpu_time_s, row.time_s + 1e-3) << row.method << " problem " << row.problem;
  }
  const auto r2 = test::posture_cli("--quiet " + args(two, "--threads 2"));
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(deterministic_csv(one), deterministic_csv(two));
  ASSERT_EQ(test::posture_cli("--quiet " + args(s0, "--threads 2 --shard 0/2")).code, 0);
  ASSERT_EQ(test::posture_cli("--quiet " + args(s1, "--threads 2 --shard 1/2")).code, 0);
  EXPECT_NE(deterministic_csv(s0), deterministic_csv(one));  // a shard is part of the run
  const auto m = test::posture_cli("--quiet bench merge " + test::quote(s0.string()) + " " + test::quote(s1.string()) +
                                   " --out " + test::quote(merged.string()));
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(deterministic_csv(merged), deterministic_csv(one));
  // Shards run under other budgets or another neutral-witness setting do not merge: the error
  // names the manifest and its field, and nothing is written.
  for (const auto& [field, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"check_budget", 300}, {"time_limit", 2.0}, {"neutral_witness_checks", 1000}}) {
    const fs::path changed = temp_dir("changed"), out = temp_dir("refused");
    fs::remove_all(out);
    fs::copy(s1, changed, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    nlohmann::json j = nlohmann::json::parse(slurp(changed / "manifest.json"));
    EXPECT_TRUE(j.contains(field)) << field;
    j[field] = value;
    std::ofstream(changed / "manifest.json") << j.dump(2);
    const auto bad = test::posture_cli("--quiet bench merge " + test::quote(s0.string()) + " " +
                                       test::quote(changed.string()) + " --out " + test::quote(out.string()));
    EXPECT_NE(bad.code, 0) << field;
    EXPECT_NE(bad.err.find(field), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("manifest.json"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(out / "results.csv")) << field;
    fs::remove_all(changed);
    fs::remove_all(out);
  }
  // Files of the escape suite are well-formed.
  const auto rows = read_csv_file((one / "results.csv").string());
  std::set<std::string> methods;
  for (const auto& row : rows) {
    methods.insert(row.method);
    // Budget respected (the descent methods look at it between descent chunks: some slack).
    const bool ompl = row.method == "PRM" || row.method == "RRTConnect" || row.method == "KPIECE1";
    EXPECT_LE(row.collision_checks, ompl ? 400 : 400 + 64) << row.method;
    EXPECT_GE(row.comfort, 0.0);
    EXPECT_LE(row.comfort, 1.0);
    if (row.solved) {
      EXPECT_GT(row.path_length, 0.0);
    }
  }
  for (const char* mth : {"descent", "descent+walk", "descent+search", "full", "astar"}) EXPECT_TRUE(methods.count(mth)) << mth;
  std::string why;
  EXPECT_TRUE(well_formed_xml(slurp(one / "escape_success.svg"), &why)) << why;
  EXPECT_TRUE(well_formed_xml(slurp(one / "escape_time.svg"), &why)) << why;
  EXPECT_EQ(read_ompl_log(slurp(one / "escape.log")).size(), methods.size());
  const std::string summary = slurp(merged / "summary.md");
  for (const auto& mth : methods) EXPECT_NE(summary.find("| " + mth + " |"), std::string::npos) << mth;
  // Every escape row names its problem's witness source, the same for every method, and the
  // summary gives success per source.
  std::map<int, std::string> witness;
  for (const auto& row : rows) {
    EXPECT_TRUE(row.witness == "straight" || row.witness == "via" || row.witness == "RRTConnect") << row.witness;
    const auto [it, fresh] = witness.emplace(row.problem, row.witness);
    EXPECT_EQ(it->second, row.witness) << "problem " << row.problem;
  }
  EXPECT_NE(summary.find("Solved per witness source"), std::string::npos);
  // --problems runs exactly those rows of the whole run (and generates only those problems).
  const fs::path some = temp_dir("some");
  const auto rs = test::posture_cli("--quiet " + args(some, "--threads 2 --problems 7,2"));
  ASSERT_EQ(rs.code, 0) << rs.err;
  std::vector<BenchRow> expected;
  for (const auto& row : read_csv_file((one / "results.csv").string()))
    if (row.problem == 2 || row.problem == 7) expected.push_back(row);
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(deterministic_csv(some), to_csv(expected, /*with_timing=*/false));
  EXPECT_NE(read_manifest((some / "manifest.json").string()).setup.at(0).find("2 selected"), std::string::npos);
  fs::remove_all(some);
  // Another seed gives other problems.
  ASSERT_EQ(test::posture_cli("--quiet bench escape --quick --checks 400 --seed 4 --out " + test::quote(other.string())).code, 0);
  EXPECT_NE(deterministic_csv(other), deterministic_csv(one));
  for (const auto& d : {one, two, s0, s1, merged, other}) fs::remove_all(d);
}

TEST_F(BenchCli, BadInputGivesOneLineErrorsAndWritesNothing) {
  const fs::path out = temp_dir("bad");
  auto r = test::posture_cli(args(out, "--shard 2/2"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--shard"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out / "results.csv"));
  r = test::posture_cli(args(out, "--problems 3,x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--problems"), std::string::npos) << r.err;
  r = test::posture_cli(args(out, "--problems 10"));  // the quick escape suite has problems 0-9
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("beyond"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "results.csv"));
  r = test::posture_cli("bench nonsense --out " + test::quote(out.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown suite"), std::string::npos) << r.err;
  // merge: a directory without a manifest, then a corrupt results.csv.
  fs::create_directories(out / "a");
  r = test::posture_cli("bench merge " + test::quote((out / "a").string()) + " --out " + test::quote((out / "m").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("manifest.json"), std::string::npos) << r.err;
  RunInfo info;
  info.suites = {"escape"};
  info.setup = {"x"};
  info.host = "h";
  info.started = "t";
  info.time_limit = 1;
  { std::ofstream(out / "a" / "manifest.json") << manifest_json(info); }
  { std::ofstream(out / "a" / "results.csv") << to_csv({sample_row(0, "full")}) << "escape,1,box,x\n"; }
  r = test::posture_cli("bench merge " + test::quote((out / "a").string()) + " --out " + test::quote((out / "m").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("results.csv: line 3"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "m" / "results.csv"));
  fs::remove_all(out);
}
