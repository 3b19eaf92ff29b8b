// The CLI around the exports: convert between formats, one-line errors with exit code 2 and no
// output left behind, help texts with examples.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "apps/bvh_reader.hpp"
#include "support/cli_run.hpp"
#include "apps/test_motion.hpp"
#include "posture/trajectory_io.hpp"

namespace fs = std::filesystem;
using namespace posture;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("posture-test-cli-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A motion file naming the shipped figure by path.
fs::path motion_file(const fs::path& dir, int frames = 8) {
  static const Figure fig = load_figure(test::data_file("figures/human.json"));
  Trajectory tr = test::make_test_trajectory(fig, frames);
  tr.figure = test::data_file("figures/human.json");
  const fs::path p = dir / "motion.json";
  write_trajectory(tr, fig, p.string());
  return p;
}

bool one_error_line(const std::string& err) {
  return err.rfind("posture: error: ", 0) == 0 && err.find('\n') == err.size() - 1;
}

}  // namespace

TEST(CliConvert, JsonToBvhCsvAndJson) {
  const fs::path d = temp_dir("convert");
  const fs::path m = motion_file(d, 6);
  for (const char* out : {"m.bvh", "m.csv", "copy.json"}) {
    const auto r = test::posture_cli("convert " + test::quote(m.string()) + " " + test::quote((d / out).string()));
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d / out)) << out;
  }
  const test::BvhFile bvh = test::read_bvh_file((d / "m.bvh").string());
  EXPECT_EQ(bvh.frame_count, 6);
  const Trajectory a = read_trajectory(m.string()), b = read_trajectory((d / "copy.json").string());
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) EXPECT_EQ(a.frames[i].q, b.frames[i].q);
}

TEST(CliConvert, FigureByShippedName) {
  const fs::path d = temp_dir("convert_name");
  const fs::path m = motion_file(d, 3);
  // The motion names a figure path; --figure overrides it with the shipped name.
  const auto r = test::posture_cli("convert " + test::quote(m.string()) + " " + test::quote((d / "m.bvh").string()) +
                                   " --figure human");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "m.bvh"));
}

TEST(CliConvert, BadInputIsOneLineExitTwoAndWritesNothing) {
  const fs::path d = temp_dir("convert_bad");
  const fs::path m = motion_file(d, 3);
  struct Case {
    std::string args, mention;
  };
  std::ofstream(d / "broken.json") << R"({"format": "posture-trajectory", "version": 1, "dofs": ["a"], "frames": [{"t": 0, "q": [1, 2]}]})";
  const std::vector<Case> cases = {
      {"convert " + test::quote((d / "missing.json").string()) + " " + test::quote((d / "o.bvh").string()), "missing.json"},
      {"convert " + test::quote(m.string()) + " " + test::quote((d / "o.txt").string()), ".txt"},
      {"convert " + test::quote((d / "broken.json").string()) + " " + test::quote((d / "o.bvh").string()), "frames[0].q"},
      {"convert " + test::quote(m.string()) + " " + test::quote((d / "o.bvh").string()) + " --figure no_such_figure",
       "no_such_figure"},
      {"convert " + test::quote(m.string()) + " " + test::quote((d / "nodir" / "o.bvh").string()), "nodir"},
      {"convert " + test::quote(m.string()), ""},  // usage error
  };
  for (const auto& c : cases) {
    const auto r = test::posture_cli(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_TRUE(one_error_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(c.mention), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(d / "o.bvh"));
  EXPECT_FALSE(fs::exists(d / "o.txt"));
  EXPECT_FALSE(fs::exists(d / "nodir"));
}

TEST(CliHelp, ExportCommandsDescribeThemselvesWithAnExample) {
  for (const char* cmd : {"convert", "view", "snapshot"}) {
    const auto r = test::posture_cli(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.out.find("Example: posture "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("&& posture " + std::string(cmd) + " "), std::string::npos) << r.out;
  }
}

// All nine directions: JSON, BVH and CSV each converted to each, read back with the figure, give
// the motion's DOFs (BVH within its 10 printed digits, 1e-8; JSON and CSV exactly).
TEST(CliConvert, EveryFormatToEveryFormat) {
  const fs::path d = temp_dir("convert_nine");
  const fs::path m = motion_file(d, 7);
  const Figure fig = load_figure(test::data_file("figures/human.json"));
  const Trajectory original = read_trajectory(m.string());
  for (const char* from : {"json", "bvh", "csv"}) {
    const fs::path source = d / (std::string("src.") + from);
    auto r = test::posture_cli("--quiet convert " + test::quote(m.string()) + " " + test::quote(source.string()));
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* to : {"json", "bvh", "csv"}) {
      const fs::path target = d / (std::string(from) + "_to." + to);
      r = test::posture_cli("--quiet convert " + test::quote(source.string()) + " " + test::quote(target.string()));
      ASSERT_EQ(r.code, 0) << from << " -> " << to << ": " << r.err;
      const Trajectory back = read_trajectory(target.string(), fig);
      ASSERT_EQ(back.frames.size(), original.frames.size()) << from << " -> " << to;
      const bool lossy = std::string(from) == "bvh" || std::string(to) == "bvh";
      for (std::size_t f = 0; f < original.frames.size(); ++f)
        for (int k = 0; k < fig.dof_count(); ++k) {
          if (lossy) {
            EXPECT_NEAR(back.frames[f].q[k], original.frames[f].q[k], 1e-8) << from << " -> " << to;
          } else {
            EXPECT_EQ(back.frames[f].q[k], original.frames[f].q[k]) << from << " -> " << to;
          }
        }
    }
  }
  // A BVH whose always-zero channel was turned (e.g. in another program): one line naming the row.
  std::ifstream in(d / "src.bvh");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto motion = text.find("Frame Time:");
  const auto row = text.find('\n', motion) + 1;
  const auto last = text.find('\n', row);
  const auto space = text.rfind(' ', last);
  const std::string value = text.substr(space + 1, last - space - 1);
  ASSERT_EQ(value, "0") << "the last channel (right_toes, an axis it cannot turn about) is 0";
  text.replace(space + 1, last - space - 1, "12.5");
  std::ofstream(d / "turned.bvh") << text;
  const auto r = test::posture_cli("convert " + test::quote((d / "turned.bvh").string()) + " " +
                                   test::quote((d / "turned.json").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_error_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("frame 0: joint 'right_toes'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("keep that channel 0"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "turned.json"));
}
