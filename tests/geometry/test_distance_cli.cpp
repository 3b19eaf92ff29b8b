// posture distance: JSON output for a shipped scene, and bad input (exit 2, one-line error).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "posture/distance.hpp"
#include "posture/scene.hpp"
#include "support/cli_run.hpp"

using posture::test::posture_cli;

TEST(DistanceCli, JsonForSceneAndFigure) {
  if (!std::filesystem::exists(POSTURE_CLI)) GTEST_SKIP() << "posture not built";
  const auto r = posture_cli("distance --scene " POSTURE_DATA_DIR "/scenes/chair_low_beam.json --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  // The beam-floor pair is the beam's lowest point above the floor, whatever the scene's layout.
  const posture::Scene scene = posture::load_scene(POSTURE_DATA_DIR "/scenes/chair_low_beam.json");
  const double underside =
      posture::floor_distance(scene.obstacles[std::size_t(scene.find("beam"))].shape, *scene.floor_height).distance;
  bool beam_floor = false;
  for (const auto& e : j) {
    ASSERT_TRUE(e.contains("a") && e.contains("b") && e.contains("distance") && e.contains("witness_a") && e.contains("witness_b"));
    if (e["a"] == "beam" && e["b"] == "floor") {
      beam_floor = true;
      EXPECT_NEAR(e["distance"].get<double>(), underside, 1e-9);
    }
  }
  EXPECT_TRUE(beam_floor);
  // With a figure, sensors against exact distances for the head and the beam: sensors lie on the
  // head's surface, so they are never closer than the exact distance, and at 3 cm spacing they
  // are within a spacing of it when separated.
  auto head_beam = [](const std::string& method) {
    const auto f = posture_cli("distance --scene scenes/chair_low_beam.json --figure figures/human.json --method " + method +
                               " --sensor-spacing 0.03 --json");
    EXPECT_EQ(f.code, 0) << f.err;
    for (const auto& e : nlohmann::json::parse(f.out))
      if (e["a"] == "head" && e["b"] == "beam") return e["distance"].get<double>();
    ADD_FAILURE() << "no head-beam pair with --method " << method;
    return 0.0;
  };
  const double sensor = head_beam("sensor"), exact = head_beam("analytic");
  EXPECT_GE(sensor, exact - 1e-9);
  if (exact > 0) {
    EXPECT_LE(sensor - exact, 0.03);
  }
}

TEST(DistanceCli, BadSceneIsOneLineErrorExitTwo) {
  if (!std::filesystem::exists(POSTURE_CLI)) GTEST_SKIP() << "posture not built";
  const auto path = std::filesystem::temp_directory_path() / "posture_bad_scene.json";
  std::ofstream(path) << R"({"obstacles": [{"name": "pole", "type": "cylinder", "from": [0,0,0], "to": [0,0,1], "radius": -2}]})";
  const auto r = posture_cli("distance --scene " + path.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  const std::string e = r.err;
  EXPECT_NE(e.find("obstacles[0] (pole).radius"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
}
