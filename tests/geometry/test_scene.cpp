// Scene files: the shipped scenes load; every bad input is one InputError naming file, obstacle, field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "posture/distance.hpp"
#include "posture/error.hpp"
#include "posture/scene.hpp"

using namespace posture;

namespace {
std::string data(const std::string& p) { return std::string(POSTURE_DATA_DIR) + "/" + p; }

std::string write_scene(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "posture_scene_tests";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

// Loads `obstacle` (one JSON object) in a scene; returns the error message ("" if none).
std::string error_of(const std::string& obstacle, const std::string& extra = "") {
  const std::string path = write_scene("bad.json", "{" + extra + "\"obstacles\": [" + obstacle + "]}");
  try {
    load_scene(path);
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << "names the file";
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scene, ShippedScenesLoad) {
  for (const char* s : {"scenes/chair_low_beam.json", "scenes/table_reach.json", "scenes/bench_10.json", "scenes/all_shapes.json"}) {
    const Scene scene = load_scene(data(s));
    EXPECT_FALSE(scene.obstacles.empty()) << s;
    ASSERT_TRUE(scene.floor_height.has_value()) << s;
    EXPECT_TRUE(scene.figure_root.has_value()) << s;
  }
  EXPECT_EQ(load_scene(data("scenes/bench_10.json")).obstacles.size(), 10u);
}

TEST(Scene, ChairLowBeamGeometry) {
  const Scene s = load_scene(data("scenes/chair_low_beam.json"));
  const Shape& beam = s.obstacles[std::size_t(s.find("beam"))].shape;
  const Shape& chair = s.obstacles[std::size_t(s.find("chair"))].shape;
  // A low beam: its underside is above a seated head and below a standing one (1.75 m figure).
  const DistanceResult low = floor_distance(beam, 0.0);
  EXPECT_GT(low.distance, 1.35);
  EXPECT_LT(low.distance, 1.70);
  const Eigen::Vector3d under = low.point_a - Eigen::Vector3d(0, 0, 0.001);
  EXPECT_NEAR(point_distance(beam, under), 0.001, 1e-9);
  EXPECT_NEAR(point_distance(chair, {0.0, 0.0, 0.50}), 0.05, 1e-6);  // seat top at 0.45 (OBJ read as float)
  EXPECT_LT(point_distance(chair, {0.0, 0.0, 0.43}), 0.0);  // inside the seat board (closed mesh)
  // A standing head (top at 1.75 m) right under the beam's lowest point is in the beam.
  const Shape head{Sphere{0.1}, make_pose({low.point_a.x(), low.point_a.y(), 1.65})};
  EXPECT_LT(distance(head, beam).distance, 0.0);
}

TEST(Scene, AllShapesScene) {
  const Scene s = load_scene(data("scenes/all_shapes.json"));
  std::set<std::string> types;
  for (const auto& o : s.obstacles) types.insert(shape_type_name(o.shape.geometry));
  EXPECT_EQ(types.size(), 7u);
}

TEST(Scene, FloorOptions) {
  EXPECT_FALSE(load_scene(write_scene("f1.json", R"({"floor": false, "obstacles": []})")).floor_height.has_value());
  EXPECT_FALSE(load_scene(write_scene("f2.json", R"({"floor": null, "obstacles": []})")).floor_height.has_value());
  EXPECT_DOUBLE_EQ(*load_scene(write_scene("f3.json", R"({"floor": -0.2, "obstacles": []})")).floor_height, -0.2);
  EXPECT_DOUBLE_EQ(*load_scene(write_scene("f4.json", R"({"obstacles": []})")).floor_height, 0.0);
  const Shape f = floor_shape(0.3);
  EXPECT_NEAR(point_distance(f, {1, 2, 0.5}), 0.2, 1e-12);
}

TEST(Scene, BadInputNamesObstacleAndField) {
  auto has = [](const std::string& msg, std::initializer_list<const char*> parts) {
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  };
  has(error_of(R"({"name": "x", "type": "torus"})"), {"obstacles[0] (x).type", "unknown type 'torus'", "sphere"});
  has(error_of(R"({"name": "b", "type": "sphere", "center": [0,0,0]})"), {"obstacles[0] (b).radius", "missing"});
  has(error_of(R"({"name": "b", "type": "sphere", "center": [0,0,0], "radius": -1})"), {"(b).radius", "positive"});
  has(error_of(R"({"name": "c", "type": "cylinder", "from": [0,0,0], "to": [0,0,0], "radius": 0.1})"), {"(c).to", "degenerate"});
  has(error_of(R"({"name": "c", "type": "capsule", "from": [0,0,0], "to": [0,0,1], "radius": 0})"), {"(c).radius", "positive"});
  has(error_of(R"({"name": "e", "type": "elliptical_cylinder", "from": [0,0,0], "to": [1,0,0], "radii": [0.1, 0]})"), {"(e).radii[1]", "positive"});
  has(error_of(R"({"name": "e", "type": "elliptical_cylinder", "from": [0,0,0], "to": [0,0,1], "radii": [0.1, 0.1], "up": [0,0,2]})"), {"(e).up", "parallel"});
  has(error_of(R"({"name": "t", "type": "box", "center": [0,0,0], "size": [1, 0, 1]})"), {"(t).size[1]", "positive"});
  has(error_of(R"({"name": "t", "type": "box", "center": [0,0], "size": [1, 1, 1]})"), {"(t).center", "3 numbers"});
  has(error_of(R"({"name": "m", "type": "mesh", "file": "nope.obj"})"), {"(m).file", "does not exist"});
  has(error_of(R"({"name": "p", "type": "convex", "points": [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]})"), {"(p).points", "coplanar"});
  has(error_of(R"({"name": "p", "type": "convex"})"), {"(p)", "points"});
  has(error_of(R"({"name": "a", "type": "sphere", "center": [0,0,0], "radius": 1}, {"name": "a", "type": "sphere", "center": [0,0,0], "radius": 1})"),
      {"obstacles[1] (a).name", "duplicate"});
  has(error_of(R"({"type": "sphere"})"), {"obstacles[0].name", "missing"});
  has(error_of(R"({"name": "b", "type": "sphere", "center": [0,0,0], "radius": 1})", R"("floor": "low", )"), {"floor", "number"});
  // An empty mesh file.
  write_scene("empty.obj", "# nothing\n");
  has(error_of(R"({"name": "m", "type": "mesh", "file": "empty.obj"})"), {"(m).file"});
}
