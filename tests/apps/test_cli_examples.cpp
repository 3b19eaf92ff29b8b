// Every command's --help example runs as written on the shipped data (in an empty directory,
// `posture` being the built tool), exits 0 and writes what it names; `posture --help` lists every
// command, each with a one-line summary and an example.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"

#ifndef POSTURE_VIEWER_JS
#define POSTURE_VIEWER_JS ""
#endif

namespace fs = std::filesystem;
using namespace posture;

namespace {

const std::vector<std::string> kCommands = {"bench", "convert", "demo",  "distance", "figure", "matrix",
                                            "path",  "reach",   "snapshot", "transit", "view"};

// The commands `posture --help` lists (CLI11: a "SUBCOMMANDS:" block of "  name  description").
std::set<std::string> listed_commands() {
  const auto r = test::posture_cli("--help");
  std::set<std::string> names;
  std::istringstream in(r.out);
  std::string line;
  bool in_list = false;
  while (std::getline(in, line)) {
    std::string upper = line;
    std::transform(upper.begin(), upper.end(), upper.begin(), ::toupper);
    if (upper.rfind("SUBCOMMANDS:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (!in_list) continue;
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"(  ([a-z]+)\s+\S.*)"))) names.insert(m[1]);
  }
  return names;
}

// The example line of a command's help, with every `posture` invocation pointed at the built tool.
std::string example_of(const std::string& command) {
  const auto r = test::posture_cli(command + " --help");
  const auto at = r.out.find("Example: ");
  if (r.code != 0 || at == std::string::npos) return "";
  std::string ex = r.out.substr(at + 9, r.out.find('\n', at) - at - 9);
  return std::regex_replace(ex, std::regex(R"((^|&& )posture )"), "$1" + test::quote(POSTURE_CLI) + " ");
}

bool needs_browser(const std::string& command) { return command == "view" || command == "snapshot"; }

class CliExample : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(CliHelp, ListsEveryCommandWithAnExample) {
  const std::set<std::string> listed = listed_commands();
  EXPECT_EQ(listed, std::set<std::string>(kCommands.begin(), kCommands.end()))
      << "a new command needs its example in tests/apps/test_cli_examples.cpp";
  for (const auto& c : kCommands) EXPECT_NE(example_of(c), "") << c << " --help has no 'Example: posture ...'";
}

TEST_P(CliExample, RunsAsWrittenOnShippedData) {
  const std::string command = GetParam();
  if (needs_browser(command) && (!fs::exists(POSTURE_VIEWER_JS) || (command == "snapshot" && !fs::exists("/usr/bin/chromium"))))
    GTEST_SKIP() << "needs the viewer bundle" << (command == "snapshot" ? " and /usr/bin/chromium" : "");
  const std::string example = example_of(command);
  ASSERT_NE(example, "") << command;
  const fs::path dir = fs::temp_directory_path() / ("posture-test-example-" + command);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto r = test::run("cd " + test::quote(dir.string()) + " && " + example);
  EXPECT_EQ(r.code, 0) << example << "\n" << r.out << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  // Every file or directory the example names with --out (or as convert's output) exists, whole.
  std::smatch m;
  std::string rest = example;
  std::vector<std::string> outputs;
  while (std::regex_search(rest, m, std::regex(R"(--out (\S+))"))) {
    outputs.push_back(m[1]);
    rest = m.suffix();
  }
  if (command == "convert") {
    rest = example;
    while (std::regex_search(rest, m, std::regex(R"(convert \S+ (\S+))"))) {
      outputs.push_back(m[1]);
      rest = m.suffix();
    }
  }
  for (const auto& o : outputs) {
    const fs::path p = dir / o;
    EXPECT_TRUE(fs::exists(p)) << o << " not written by: " << example;
    if (fs::is_regular_file(p)) {
      EXPECT_GT(fs::file_size(p), 0u) << o;
    }
    if (fs::is_directory(p)) {
      EXPECT_FALSE(fs::is_empty(p)) << o;
    }
  }
  // Nothing half-written is left behind (atomic writes leave no temporary files).
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, CliExample, ::testing::ValuesIn(kCommands),
                         [](const auto& info) { return info.param; });

// Shipped data by name: `--scene low_beam` is scenes/chair_low_beam.json (its name contains the
// words), `--figure human` is figures/human.json; a name two shipped files share is a one-line error
// listing them.
TEST(CliNames, ShippedFilesByName) {
  const auto by_path = test::posture_cli("distance --scene scenes/chair_low_beam.json --figure figures/human.json --json");
  ASSERT_EQ(by_path.code, 0) << by_path.err;
  const auto by_name = test::posture_cli("distance --scene low_beam --figure human --json");
  EXPECT_EQ(by_name.code, 0) << by_name.err;
  // The same pairs at the same distances (witness points of tied pairs, e.g. a flat face on the
  // floor, may differ).
  const auto pairs_by_path = nlohmann::json::parse(by_path.out), pairs_by_name = nlohmann::json::parse(by_name.out, nullptr, false);
  ASSERT_FALSE(pairs_by_name.is_discarded()) << by_name.out;
  ASSERT_EQ(pairs_by_name.size(), pairs_by_path.size());
  for (std::size_t i = 0; i < pairs_by_path.size(); ++i) {
    EXPECT_EQ(pairs_by_name[i]["a"], pairs_by_path[i]["a"]);
    EXPECT_EQ(pairs_by_name[i]["b"], pairs_by_path[i]["b"]);
    EXPECT_EQ(pairs_by_name[i]["distance"], pairs_by_path[i]["distance"]);
  }
  const auto task = test::posture_cli("--quiet reach --task fig8_reach --out " +
                                      test::quote((fs::temp_directory_path() / "posture-test-names-reach.json").string()));
  EXPECT_NE(task.code, 2) << task.err;
  const auto ambiguous = test::posture_cli("figure --pose squat");
  EXPECT_EQ(ambiguous.code, 2);
  EXPECT_EQ(ambiguous.err,
            "posture: error: squat: names several shipped files (poses/squat.json, postures/squat.json); give one of them\n");
  const auto missing = test::posture_cli("distance --scene no_such_scene");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no_such_scene"), std::string::npos) << missing.err;
}
