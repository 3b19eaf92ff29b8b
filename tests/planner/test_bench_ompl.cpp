// OMPL in the benchmark suite: every planner's run is reproducible from its seed (in one process,
// after other OMPL runs, and with runs on other threads at the same time), and the OMPL benchmark
// log is read, as OMPL's ompl_benchmark_statistics.py reads it, into SQLite
// (tests/planner/test_bench_ompl_log.py follows the script's parser line by line).
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "support/cli_run.hpp"
#include "posture/avoidance_model.hpp"
#include "posture/bench_planning.hpp"
#include "posture/bench_report.hpp"
#include "posture/bench_suite.hpp"

namespace fs = std::filesystem;
using namespace posture;
using namespace posture::bench;

namespace {

struct Problem {
  Figure figure = load_figure(std::string(POSTURE_DATA_DIR) + "/figures/human.json");
  PlanningProblem p;
  explicit Problem(int index) : p(make_escape_problem(figure, index, derive_seed(1, std::uint64_t(index), 0xe5c))) {}
  OmplOutcome run(const std::string& planner, std::uint64_t seed, long checks = 1500) const {
    const std::vector<bool> moving = moving_segments(figure, p.dofs);
    BodyProximityOptions o;
    o.moving_dofs = p.dofs;
    o.penetration_tolerance = 1e-3;
    BodyProximity body(figure, &p.scene, o, &moving, &p.q_base);
    PlanningBudget b;
    b.checks = checks;
    b.seconds = 600;  // never reached: the check budget ends the run
    return run_ompl(planner, p.lower, p.upper, p.start, p.goal,
                    [&](const Eigen::VectorXd& x) { return body.evaluate(p.full(x)).free; }, seed, b);
  }
};

bool same(const OmplOutcome& a, const OmplOutcome& b) {
  if (a.solved != b.solved || a.checks != b.checks || a.path.size() != b.path.size()) return false;
  for (std::size_t i = 0; i < a.path.size(); ++i)
    if (a.path[i] != b.path[i]) return false;
  return true;
}

}  // namespace

TEST(BenchOmpl, EveryPlannerRepeatsItsRunFromTheSeedEvenAfterOtherRuns) {
  if (!have_ompl()) GTEST_SKIP() << "built without OMPL";
  const Problem box(0);  // a box trap: KPIECE1 needs its discretization's random choices here
  for (const char* planner : {"KPIECE1", "RRTConnect", "PRM"}) {
    const OmplOutcome a = box.run(planner, 77);
    (void)box.run(planner, 78);  // other runs advance OMPL's process-wide seed generator
    (void)box.run("KPIECE1", 79);
    const OmplOutcome b = box.run(planner, 77);
    EXPECT_TRUE(same(a, b)) << planner << ": checks " << a.checks << " vs " << b.checks << ", path "
                            << a.path.size() << " vs " << b.path.size();
    EXPECT_GT(a.checks, 0) << planner;
  }
  // The seed matters: KPIECE1 with other seeds takes other paths.
  const OmplOutcome k1 = box.run("KPIECE1", 1), k2 = box.run("KPIECE1", 2);
  EXPECT_FALSE(same(k1, k2));
}

TEST(BenchOmpl, RunsOnOtherThreadsAtTheSameTimeDoNotChangeARun) {
  if (!have_ompl()) GTEST_SKIP() << "built without OMPL";
  const Problem box(0), bars(3);
  const OmplOutcome alone_a = box.run("KPIECE1", 5), alone_b = bars.run("KPIECE1", 6);
  for (int round = 0; round < 3; ++round) {
    OmplOutcome a, b;
    std::thread ta([&] { a = box.run("KPIECE1", 5); });
    std::thread tb([&] { b = bars.run("KPIECE1", 6); });
    ta.join();
    tb.join();
    EXPECT_TRUE(same(a, alone_a)) << "round " << round;
    EXPECT_TRUE(same(b, alone_b)) << "round " << round;
  }
}

TEST(BenchOmplLog, OmplBenchmarkStatisticsParserLoadsEveryRunOfEverySuite) {
  const fs::path script = fs::path(POSTURE_DATA_DIR) / ".." / "tests" / "planner" / "test_bench_ompl_log.py";
  ASSERT_TRUE(fs::exists(script)) << script;
  if (test::run("python3 -c 'import sqlite3'").code != 0) GTEST_SKIP() << "python3 with sqlite3 not available";
  const fs::path out = fs::temp_directory_path() / ("posture-test-ompl-log-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const auto r = test::posture_cli("--quiet bench all --quick --checks 300 --seed 5 --out " + test::quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv_file((out / "results.csv").string());
  for (const char* suite : {"escape", "reach", "distance"}) {
    // What the CSV holds, per log planner name: runs, solved runs, sum of problem indices.
    std::map<std::string, std::array<long, 3>> want;
    for (const auto& row : rows) {
      if (row.suite != suite) continue;
      const bool ompl = row.method == "RRTConnect" || row.method == "PRM" || row.method == "KPIECE1";
      std::string name = (ompl ? "geometric_" : "posture_") + row.method;
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
      auto& w = want[name];
      w[0] += 1;
      w[1] += row.solved ? 1 : 0;
      w[2] += row.problem;
    }
    ASSERT_FALSE(want.empty()) << suite;
    const auto p = test::run("python3 " + test::quote(script.string()) + " " + test::quote((out / (std::string(suite) + ".log")).string()));
    ASSERT_EQ(p.code, 0) << suite << ": " << p.out << p.err;
    std::map<std::string, std::array<long, 3>> got;
    std::istringstream in(p.out);
    std::string name;
    long n = 0, solved = 0, problems = 0;
    while (in >> name >> n >> solved >> problems) got[name] = {n, solved, problems};
    EXPECT_EQ(got, want) << suite << ":\n" << p.out;
  }
  // A log cut short, or with a run line missing a value, is refused as the script would.
  std::string log;
  {
    std::ifstream f(out / "escape.log");
    std::stringstream ss;
    ss << f.rdbuf();
    log = ss.str();
  }
  const fs::path bad = out / "bad.log";
  std::ofstream(bad) << log.substr(0, log.size() / 2);
  EXPECT_NE(test::run("python3 " + test::quote(script.string()) + " " + test::quote(bad.string())).code, 0);
  const auto runs_line = log.find(" runs\n");
  ASSERT_NE(runs_line, std::string::npos);
  const auto first_run = log.find('\n', runs_line + 1) + 1;
  std::string dropped = log;
  dropped.erase(dropped.find("; ", first_run), 2);  // two values run together: one value too few
  std::ofstream(bad) << dropped;
  EXPECT_NE(test::run("python3 " + test::quote(script.string()) + " " + test::quote(bad.string())).code, 0);
  fs::remove_all(out);
}
