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

TEST(DistanceCli, MeshDepthByDefaultNoMeshDepthForTheOldReport) {
  if (!std::filesystem::exists(POSTURE_CLI)) GTEST_SKIP() << "posture not built";
  // A closed 1 m cube mesh and a ball of radius 0.1 centred 0.05 under its top face: the ball's
  // deepest point is 0.15 below the top face (0.5 from every other face).
  const auto dir = std::filesystem::temp_directory_path() / "posture_mesh_depth_cli";
  std::filesystem::create_directories(dir);
  std::ofstream obj(dir / "cube.obj");
  for (int k = 0; k < 8; ++k) obj << "v " << (k & 1 ? 0.5 : -0.5) << " " << (k & 2 ? 0.5 : -0.5) << " " << (k & 4 ? 0.5 : -0.5) << "\n";
  obj << "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  obj.close();
  std::ofstream(dir / "scene.json") << R"({"floor": null, "obstacles": [
    {"name": "block", "type": "mesh", "file": "cube.obj", "xyz": [0, 0, 0], "rpy": [0, 0, 0]},
    {"name": "ball", "type": "sphere", "center": [0.1, 0.2, 0.45], "radius": 0.1}]})";
  auto block_ball = [&](const std::string& flags) {
    const auto r = posture_cli("distance --scene " + (dir / "scene.json").string() + " --json" + flags);
    EXPECT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.size(), 1u);
    return j.at(0);
  };
  const auto deep = block_ball("");
  EXPECT_NEAR(deep["distance"].get<double>(), -0.15, 1e-6);
  EXPECT_NEAR(deep["witness_b"][2].get<double>(), 0.35, 1e-6);  // the ball's deepest point
  EXPECT_NEAR(deep["witness_a"][2].get<double>(), 0.5, 1e-6);   // its nearest point on the top face
  EXPECT_NEAR(block_ball(" --no-mesh-depth")["distance"].get<double>(), 0.0, 1e-12);  // surfaces cross
}
