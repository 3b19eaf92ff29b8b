// Paper Fig. 8: the shipped task data/tasks/fig8_reach.json (hand above the table to below it,
// two shoulder DOFs and the elbow, 10 x 10 x 10 grid, shoulder preferred over the elbow).
#include <gtest/gtest.h>

#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <sys/wait.h>
#include <fstream>
#include <iostream>

#include "posture/kinematics.hpp"
#include "posture/error.hpp"
#include "posture/reach.hpp"
#include "posture/trajectory_io.hpp"

using namespace posture;

namespace {

struct Fig8 {
  ReachTask task = load_reach_task(POSTURE_DATA_DIR "/tasks/fig8_reach.json");
  Figure figure = load_figure(POSTURE_DATA_DIR "/" + task.figure);
  Scene scene = load_scene(POSTURE_DATA_DIR "/" + task.scene);
  Eigen::VectorXd q0 = reach_start_pose(figure, &scene, pose_from_json(figure, task.start, task.source));
};

void expect_free_path(const Fig8& f, const ReachResult& r, const std::string& method = "analytic") {
  // Checked with an independent full-body model (every segment, not only the moving ones).
  BodyProximityOptions o;
  o.distance = method;
  BodyProximity body(f.figure, &f.scene, o);
  const auto& frames = r.trajectory.frames;
  ASSERT_EQ(frames.size(), r.search.path.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(body.evaluate(frames[i].q).free) << "pose " << i;
    EXPECT_TRUE(std::isfinite(frames[i].clearance));
    if (i > 0)
      for (int k = 1; k < 16; ++k) {
        const Eigen::VectorXd q = frames[i - 1].q + (frames[i].q - frames[i - 1].q) * (k / 16.0);
        EXPECT_TRUE(body.evaluate(q).free) << "step " << i << " at " << k << "/16";
      }
  }
}

}  // namespace

TEST(ReachFig8, StartAboveGoalBelowTheTable) {
  Fig8 f;
  KinematicsData d(f.figure);
  forward_kinematics(f.figure, d, f.q0);
  const int table = f.scene.find("table_top");
  ASSERT_GE(table, 0);
  const double top = f.scene.obstacles[std::size_t(table)].shape.pose.translation().z();
  EXPECT_GT(site_position(f.figure, d, f.figure.site_index(f.task.site)).z(), top);
  EXPECT_LT(f.task.goal.z(), top);
  BodyProximity body(f.figure, &f.scene);
  EXPECT_TRUE(body.evaluate(f.q0).free);
}

TEST(ReachFig8, ShippedGreedySearchReachesTheGoalCollisionFreeInFewerCellsThanThePaper) {
  Fig8 f;
  ASSERT_EQ(f.task.order, SearchOrder::Greedy);
  const ReachResult r = plan_reach(f.figure, f.scene, f.task, f.q0);
  ASSERT_TRUE(r.goal_reached) << r.search.message;
  EXPECT_LE(r.final_distance, f.task.goal_tolerance);
  expect_free_path(f, r);
  EXPECT_EQ(r.search.grid_cells, 1000);
  EXPECT_GT(r.search.cells_visited, 0);
  EXPECT_LT(r.search.cells_checked, 1000 / 2);  // lazy: a fraction of the grid
  // The paper searched 35 of the 1000 cells; lazy, going on from the cell just expanded, fewer.
  EXPECT_LT(r.search.cells_visited, 35);
  // Lazy: only expanded cells (and the ones found colliding when taken) are checked, and a
  // checked free cell is one the search expanded or whose step from its parent collided.
  long checked_cells = 0;
  for (const SearchedCell& c : r.search.cells) checked_cells += c.expanded || !c.free ? 1 : 0;
  EXPECT_LE(checked_cells, r.search.cells_checked);
  EXPECT_EQ(r.trajectory.extra["cells_checked"].get<long>(), r.search.cells_checked);
  EXPECT_EQ(r.trajectory.extra["cells"].size(), r.search.cells.size());
  std::cout << "[fig8] greedy: visited " << r.search.cells_visited << ", checked " << r.search.cells_checked
            << " of 1000, path " << r.search.path.size() << "\n";
  // The shoulder is preferred: over the path, the shoulder DOFs move more than the elbow.
  double shoulder = 0, elbow = 0;
  for (std::size_t i = 1; i < r.search.path.size(); ++i) {
    const Eigen::VectorXd dq = (r.search.path[i] - r.search.path[i - 1]).cwiseAbs();
    shoulder += dq[0] + dq[1];
    elbow += dq[2];
  }
  EXPECT_GT(shoulder, elbow);
}

TEST(ReachFig8, BestFirstAndAStarAlsoReachIt) {
  for (SearchOrder order : {SearchOrder::BestFirst, SearchOrder::AStar}) {
    Fig8 f;
    f.task.order = order;
    const ReachResult r = plan_reach(f.figure, f.scene, f.task, f.q0);
    ASSERT_TRUE(r.goal_reached) << to_string(order) << ": " << r.search.message;
    expect_free_path(f, r);
    std::cout << "[fig8] " << to_string(order) << ": visited " << r.search.cells_visited << ", checked "
              << r.search.cells_checked << "\n";
  }
}

TEST(ReachFig8, SensorDistanceAlsoWorks) {
  Fig8 f;
  f.task.distance = "sensor";
  const ReachResult r = plan_reach(f.figure, f.scene, f.task, f.q0);
  EXPECT_EQ(r.trajectory.extra["distance"], "sensor");
  ASSERT_TRUE(r.goal_reached) << r.search.message;
  expect_free_path(f, r, "sensor");
  // Sensors resolve about their spacing (3 cm): exact distances may dip that far, no further.
  BodyProximity exact(f.figure, &f.scene);
  for (const auto& fr : r.trajectory.frames) EXPECT_GT(exact.evaluate(fr.q).clearance, -0.03);
}

TEST(ReachFig8, BudgetIsRespected) {
  Fig8 f;
  f.task.budget.max_checks = 12;
  const ReachResult r = plan_reach(f.figure, f.scene, f.task, f.q0);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_EQ(r.search.status, GridSearchResult::Status::Budget);
  EXPECT_LE(r.search.cells_checked, 12);
  EXPECT_FALSE(r.trajectory.goal_reached);
  EXPECT_NE(r.trajectory.note.find("budget"), std::string::npos);
  ASSERT_FALSE(r.trajectory.frames.empty());
}

TEST(ReachFig8, BadTaskFieldsNameTheFileAndField) {
  const std::string path = ::testing::TempDir() + "/bad_reach_task.json";
  {
    std::ofstream o(path);
    o << R"({"format": "posture-reach-task", "version": 1, "scene": "scenes/table_reach.json",
             "site": "right_palm", "goal": [0, 0, 1], "dofs": [{"name": "right_elbow_flex"}],
             "weights": [0.5, 0.7, 0]})";
  }
  try {
    load_reach_task(path);
    FAIL() << "accepted weights summing to 1.2";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("weights"), std::string::npos) << e.what();
  }
  Fig8 f;
  f.task.dofs[0].name = "right_shoulder_flx";
  try {
    plan_reach(f.figure, f.scene, f.task, f.q0);
    FAIL() << "accepted an unknown DOF";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dofs[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("right_shoulder_flx"), std::string::npos) << e.what();
  }
}

TEST(ReachFig8, CommandWritesTheTrajectoryAndRejectsBadInput) {
  const std::string out = ::testing::TempDir() + "/fig8_reach_out.json";
  std::remove(out.c_str());
  const std::string cmd = std::string(POSTURE_CLI) + " reach --task " POSTURE_DATA_DIR "/tasks/fig8_reach.json --out " +
                          out + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const Trajectory t = read_trajectory(out);
  EXPECT_TRUE(t.goal_reached);
  EXPECT_GT(t.extra["cells_visited"].get<long>(), 0);
  EXPECT_EQ(t.extra["grid_cells"].get<long>(), 1000);
  ASSERT_FALSE(t.extra["cells"].empty());
  EXPECT_TRUE(t.extra["cells"][0].contains("promise"));

  const std::string bad_out = ::testing::TempDir() + "/fig8_bad_out.json";
  std::remove(bad_out.c_str());
  const std::string err = ::testing::TempDir() + "/fig8_bad_err.txt";
  const std::string bad = std::string(POSTURE_CLI) + " reach --task " POSTURE_DATA_DIR
                          "/tasks/fig8_reach.json --weights 0.5,0.6,0 --out " + bad_out + " > /dev/null 2> " + err;
  const int rc = std::system(bad.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream e(err);
  const std::string msg((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("--weights"), std::string::npos) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
  std::ifstream none(bad_out);
  EXPECT_FALSE(none.good()) << "no output on bad input";
}
