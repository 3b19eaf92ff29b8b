// `posture demo`, the README's main job: it runs end to end on shipped data and what it writes
// is the paper's examples — without avoidance the head goes through the beam, with avoidance no
// frame penetrates, and the Fig. 8 reach ends at its goal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "support/cli_run.hpp"
#include "posture/trajectory_io.hpp"

namespace fs = std::filesystem;
using namespace posture;

namespace {

double min_clearance(const Trajectory& t) {
  double m = INFINITY;
  for (const TrajectoryFrame& f : t.frames)
    if (!std::isnan(f.clearance)) m = std::min(m, f.clearance);
  return m;
}

}  // namespace

TEST(Demo, RunsThePapersExamplesOnShippedData) {
  const fs::path dir = fs::temp_directory_path() / ("posture-demo-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto r = test::posture_cli("--quiet demo --no-viewer --out " + test::quote(dir.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;

  const Trajectory on = read_trajectory((dir / "sit_to_stand.json").string());
  const Trajectory off = read_trajectory((dir / "sit_to_stand_no_avoidance.json").string());
  ASSERT_GT(on.frames.size(), 30u);
  // The arcs' frames, then (avoided) those of the end stage continuing toward Stand.
  ASSERT_GE(on.frames.size(), off.frames.size());
  // Under the low beam the figure cannot stand fully: the best result is written and marked.
  EXPECT_FALSE(on.goal_reached);
  EXPECT_TRUE(off.goal_reached) << off.note;
  // With avoidance every proposed frame (all but the given start pose) carries its clearance,
  // and none penetrates (1 mm tolerance).
  for (std::size_t i = 1; i < on.frames.size(); ++i)
    ASSERT_FALSE(std::isnan(on.frames[i].clearance)) << "frame at t=" << on.frames[i].t;
  EXPECT_GT(min_clearance(on), -1e-3);
  // The two runs differ: avoidance changed the motion.
  double largest = 0.0;
  for (std::size_t i = 0; i < off.frames.size(); ++i)
    largest = std::max(largest, (on.frames[i].q - off.frames[i].q).cwiseAbs().maxCoeff());
  EXPECT_GT(largest, 0.05);

  const Trajectory reach = read_trajectory((dir / "fig8_reach.json").string());
  EXPECT_TRUE(reach.goal_reached) << reach.note;
  ASSERT_TRUE(reach.extra.contains("cells_visited"));
  EXPECT_LE(reach.extra["cells_visited"].get<long>(), reach.extra["grid_cells"].get<long>());
  EXPECT_GT(min_clearance(reach), -1e-3);

  EXPECT_TRUE(fs::exists(dir / "sit_to_stand.bvh"));
  EXPECT_FALSE(fs::exists(dir / "sit_to_stand.html"));  // --no-viewer
  fs::remove_all(dir);
}

TEST(Demo, UnwritableOutputIsAOneLineError) {
  const auto r = test::posture_cli("demo --no-viewer --out /proc/posture-demo");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("posture: error: "), std::string::npos) << r.err;
}
