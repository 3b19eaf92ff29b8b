// `posture transit --graph` with a user graph, as a user runs it: the tenth posture of
// data/graphs/with_sit_on_heels.json is reached end to end, and the written frames end in it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "support/cli_run.hpp"

TEST(TransitCli, UserGraphTenthPostureStandToSitOnHeels) {
  const std::string out = ::testing::TempDir() + "/stand_sit_on_heels.json";
  std::filesystem::remove(out);
  const auto r = posture::test::posture_cli_merged("transit --graph graphs/with_sit_on_heels.json --from Stand --to "
                                                   "\"Sit on Heels\" --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;  // 1 would mean an arc ended off its posture
  EXPECT_NE(r.out.find("arcs a e k q"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("goal not met"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(out));
  EXPECT_TRUE(j["goal_reached"].get<bool>());
  const auto& frames = j["frames"];
  ASSERT_EQ(frames.size(), 196u);  // 1.5 + 2 + 1.5 + 1.5 s at 30 fps, plus the first frame
  for (const auto& f : frames) EXPECT_TRUE(f["balanced"].get<bool>()) << "t = " << f["t"];
  // The last frame rests on Sit on Heels' supports: both knees and both toes.
  std::set<std::string> last;
  for (const auto& c : frames.back()["contacts"]) last.insert(c.get<std::string>());
  EXPECT_EQ(last, (std::set<std::string>{"left_knee", "right_knee", "left_toes", "right_toes"}));
  EXPECT_EQ(frames.back()["arc"].get<std::string>(), "q");
}

namespace {
// `posture transit ARGS --out FILE` is bad input: exit 2, an error containing `message`, no file.
void expect_bad_transit(const std::string& args, const std::string& file, const std::string& message) {
  const std::string out = ::testing::TempDir() + "/" + file;
  std::filesystem::remove(out);
  const auto r = posture::test::posture_cli_merged("transit " + args + " --out " + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}
}  // namespace

TEST(TransitCli, UserGraphPostureUnknownToThePaperGraphIsBadInput) {
  // Without --graph the paper's graph has no Sit on Heels: a one-line error, exit 2, no file.
  expect_bad_transit("--from Stand --to \"Sit on Heels\"", "never_heels.json", "unknown posture 'Sit on Heels'");
}

// `--stepping` as a user runs it: the lean of data/graphs/reach_and_step.json carries the centre
// of mass off the planted feet (frames off balance without stepping); with --stepping a foot steps
// (recorded as an automatic step motion, the foot leaving the contacts) and every frame is balanced.
TEST(TransitCli, SteppingSwitchCatchesTheLean) {
  auto run = [](const std::string& extra, const std::string& name) {
    const std::string out = ::testing::TempDir() + "/" + name + ".json";
    std::filesystem::remove(out);
    const auto r = posture::test::posture_cli_merged(
        "transit --graph graphs/reach_and_step.json --from Stand --to \"Lean Forward\" " + extra + " --out " + out);
    EXPECT_EQ(r.code, 0) << r.out;
    return nlohmann::json::parse(std::ifstream(out));
  };
  auto count = [](const nlohmann::json& j, auto pred) {
    int n = 0;
    for (const auto& f : j["frames"]) n += pred(f) ? 1 : 0;
    return n;
  };
  auto off_balance = [](const nlohmann::json& f) { return !f["balanced"].get<bool>(); };
  auto stepping = [](const nlohmann::json& f) {
    for (const auto& m : f["motions"])
      if (m.get<std::string>().find("(automatic)") != std::string::npos) return true;
    return false;
  };
  auto one_foot = [](const nlohmann::json& f) { return f["contacts"].size() == 1u; };
  const nlohmann::json without = run("", "lean_no_step");
  EXPECT_GT(count(without, off_balance), 0);
  EXPECT_EQ(count(without, stepping), 0);
  const nlohmann::json with = run("--stepping", "lean_step");
  EXPECT_EQ(count(with, off_balance), 0);
  EXPECT_GT(count(with, stepping), 0);
  EXPECT_GT(count(with, one_foot), 0);  // a foot was in the air
}

TEST(TransitCli, IkOptionOtherThanDefaultOrRegularizedIsBadInput) {
  expect_bad_transit("--from Stand --to Squat --ik fast", "bad_ik.json", "--ik");
}
