// The BVH in Blender: imported with Blender's own BVH importer (bpy.ops.import_anim.bvh, run by
// tests/apps/blender_import_bvh.py in `blender --background`), the armature has the figure's joint
// count, the action every frame, and sampled frames put every bone where the BVH puts its joint.
// Skipped when Blender is not installed (scripts/setup --with-blender installs it).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "apps/bvh_reader.hpp"
#include "apps/test_motion.hpp"
#include "posture/trajectory_io.hpp"
#include "support/cli_run.hpp"

#ifndef POSTURE_BLENDER
#define POSTURE_BLENDER ""
#endif
#ifndef POSTURE_TESTS_APPS_DIR
#define POSTURE_TESTS_APPS_DIR ""
#endif

namespace fs = std::filesystem;
using namespace posture;
using nlohmann::json;

TEST(BvhInBlender, ImportHasEveryJointAndFrameAndTheMotion) {
  const std::string blender = POSTURE_BLENDER;
  if (blender.empty() || blender.find("NOTFOUND") != std::string::npos || !fs::exists(blender))
    GTEST_SKIP() << "blender not found at configure time (scripts/setup --with-blender, then re-run cmake)";
  const Figure fig = load_figure(test::data_file("figures/human.json"));
  const Trajectory tr = test::make_test_trajectory(fig, 24);
  const fs::path d = fs::temp_directory_path() / "posture-test-blender";
  fs::remove_all(d);
  fs::create_directories(d);
  write_trajectory(tr, fig, (d / "m.bvh").string());
  // What Blender should show, from the independent BVH reader (checked against forward kinematics
  // in test_trajectory_io).
  const test::BvhFile bvh = test::read_bvh_file((d / "m.bvh").string());
  json samples = json::array();
  for (int f : {0, 11, 23}) {
    const auto world = bvh.world(f);
    json names = json::array(), positions = json::array(), rotations = json::array();
    for (std::size_t i = 0; i < bvh.nodes.size(); ++i) {
      if (bvh.nodes[i].end_site) continue;
      names.push_back(bvh.nodes[i].name);
      const Eigen::Vector3d p = world[i].translation();
      positions.push_back({p.x(), p.y(), p.z()});
      const Eigen::Matrix3d R = world[i].linear();
      rotations.push_back({{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}});
    }
    samples.push_back({{"frame", f}, {"names", names}, {"positions", positions}, {"rotations", rotations}});
  }
  std::ofstream(d / "expected.json") << json{{"joints", fig.segment_count()}, {"frames", 24}, {"fps", tr.fps},
                                             {"samples", samples}}
                                            .dump();
  const std::string script = (fs::path(POSTURE_TESTS_APPS_DIR) / "blender_import_bvh.py").string();
  const auto r = test::run(test::quote(blender) + " --background --factory-startup --python-exit-code 1 --python " + test::quote(script) +
                           " -- " + test::quote((d / "m.bvh").string()) + " " + test::quote((d / "expected.json").string()));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("blender_import_bvh: ok " + std::to_string(fig.segment_count()) + " bones, 24 frames"),
            std::string::npos)
      << r.out << r.err;
}
