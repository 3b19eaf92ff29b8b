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

TEST(TransitCli, UserGraphPostureUnknownToThePaperGraphIsBadInput) {
  // Without --graph the paper's graph has no Sit on Heels: a one-line error, exit 2, no file.
  const std::string out = ::testing::TempDir() + "/never_heels.json";
  std::filesystem::remove(out);
  const auto r = posture::test::posture_cli_merged("transit --from Stand --to \"Sit on Heels\" --out " + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown posture 'Sit on Heels'"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}
