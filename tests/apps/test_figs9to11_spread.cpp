// scripts/figs9to11_spread.py, the Figs. 9-11 sensitivity measurement: it runs the transit with the
// beam moved by k * STEP and tabulates what the summaries say. These tests run it on two beam
// heights (reactive, analytic: a few seconds) and check that its table is what the runs did, so a
// change of the summary's wording that the script no longer reads fails here, not in a study.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_run.hpp"

namespace fs = std::filesystem;
using posture::test::quote;
using posture::test::run;

namespace {

const fs::path kScript = fs::path(POSTURE_DATA_DIR) / ".." / "scripts" / "figs9to11_spread.py";

std::vector<std::vector<std::string>> read_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("posture-test-spread-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST(Figs9to11Spread, TabulatesEachBeamHeightsRunFromItsSummary) {
  ASSERT_TRUE(fs::exists(kScript)) << kScript;
  const fs::path out = scratch("two");
  const auto r = run("python3 " + quote(kScript.string()) + " --posture " + quote(POSTURE_CLI) + " --k 0,1 --out " +
                     quote(out.string()) + " -- --avoid reactive --distance analytic --seed 3");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("of 2 end over 0.14 rad"), std::string::npos) << r.out;
  const auto rows = read_rows(out / "spread.csv");
  ASSERT_EQ(rows.size(), 3u) << "a header and one row per k";
  const std::vector<std::string> header{"k", "beam_z", "arc_b_end_rad", "end_rad", "min_clearance_cm",
                                        "closest_pair", "frames", "seconds", "error"};
  EXPECT_EQ(rows[0], header);
  std::vector<double> beam;
  int straightened = 0;  // rows whose end stage ended straighter than arc b
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& row = rows[i];
    ASSERT_EQ(row.size(), header.size()) << "row " << i;
    EXPECT_EQ(row[0], std::to_string(i - 1));
    EXPECT_TRUE(row[8].empty()) << "error: " << row[8];
    beam.push_back(std::stod(row[1]));
    const double arc_b = std::stod(row[2]), end = std::stod(row[3]), clearance_cm = std::stod(row[4]);
    // The end stage keeps arc b's end unless it finds a straighter stand.
    EXPECT_GE(end, 0.0);
    EXPECT_LE(end, arc_b + 1e-12) << "k = " << row[0];
    EXPECT_LT(arc_b, M_PI);
    if (end < arc_b - 0.01) ++straightened;
    // No frame deeper than the filter's 1 mm penetration tolerance (docs/avoidance.md).
    EXPECT_GE(clearance_cm, -0.1) << "k = " << row[0];
    EXPECT_NE(row[5].find('|'), std::string::npos) << "a pair of names: " << row[5];
    EXPECT_GE(std::stoi(row[6]), 120) << "arcs f and b at 30 fps last over 4 s";
    EXPECT_TRUE(fs::exists(out / ("run_" + row[0] + ".json"))) << "the run's frames";
  }
  ASSERT_EQ(beam.size(), 2u);
  // Both columns are read: arc b ends bent under the beam (0.15-0.5 rad from upright in every
  // analytic run since session 11) and the end stage straightens it (to about 0.1 rad).
  EXPECT_GE(straightened, 1) << "the table tells arc b's end from the end stage's";
  EXPECT_NEAR(beam[1] - beam[0], 1e-9, 1e-15) << "the beam moved by one STEP (default 1e-9 m)";
  EXPECT_TRUE(fs::exists(out / "spread.md"));
  fs::remove_all(out);
}

TEST(Figs9to11Spread, BadInputIsOneLineNamingTheOptionAndWritesNothing) {
  ASSERT_TRUE(fs::exists(kScript)) << kScript;
  const fs::path out = scratch("bad");
  for (const std::string& args : {std::string("--posture ") + quote(POSTURE_CLI) + " --k 0,x",
                                  std::string("--posture /nonexistent/posture --k 0"),
                                  std::string("--posture ") + quote(POSTURE_CLI) + " --step -1"}) {
    const auto r = run("python3 " + quote(kScript.string()) + " " + args + " --out " + quote(out.string()));
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    const std::string option = args.find("--k 0,x") != std::string::npos ? "--k"
                               : args.find("nonexistent") != std::string::npos ? "--posture" : "--step";
    EXPECT_NE(r.err.find(option), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args << ": nothing written";
  }
}
