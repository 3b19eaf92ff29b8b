// Reference poses cached on disk (reference_cache.hpp): a solved pose is written, read back by the
// next library, checked against its posture's constraints when loaded (a pose that no longer
// meets them is solved again and the file rewritten), and the key changes with the posture data.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "motion_fixture.hpp"
#include "posture/reference_cache.hpp"

using namespace posture;
using posture::testing_motion::data;
using posture::testing_motion::shipped;

namespace {
namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("posture-reference-cache-" + std::to_string(::getpid()));
  TempDir() { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
};

void overwrite_q(const std::string& file, const Eigen::VectorXd& q) {
  nlohmann::json j;
  std::ifstream(file) >> j;
  j["q"] = std::vector<double>(q.data(), q.data() + q.size());
  std::ofstream(file) << j.dump();
}
}  // namespace

TEST(ReferenceCache, WrittenReadBackAndCheckedWhenLoaded) {
  auto& s = shipped();
  TempDir dir;
  const std::size_t squat = *s.graph.find("Squat");
  const std::string file =
      reference_cache_path(dir.path.string(), s.figure, s.library->goal(squat), s.library->seat(), false);

  // First run: solved (the same pose as without a cache) and written.
  MotionLibrary first(s.figure, s.body, s.graph, s.library->seat(), POSTURE_DATA_DIR);
  first.set_reference_cache(dir.path.string());
  const Eigen::VectorXd solved = first.reference_pose(squat);
  EXPECT_EQ(solved, s.library->reference_pose(squat));
  ASSERT_TRUE(fs::exists(file));

  // What a new library with this cache returns once the file holds q.
  auto next_run_with = [&](const Eigen::VectorXd& q) {
    overwrite_q(file, q);
    MotionLibrary next(s.figure, s.body, s.graph, s.library->seat(), POSTURE_DATA_DIR);
    next.set_reference_cache(dir.path.string());
    return Eigen::VectorXd(next.reference_pose(squat));
  };
  // A different pose that still meets Squat (the whole figure 10 cm forward): the next library
  // uses the file instead of solving.
  Eigen::VectorXd moved = solved;
  moved[0] += 0.10;
  EXPECT_EQ(next_run_with(moved), moved);
  // A pose that no longer meets Squat (pelvis 5 cm up, the feet off the floor): ignored, solved
  // again, and the file rewritten with the solved pose.
  Eigen::VectorXd lifted = solved;
  lifted[2] += 0.05;
  EXPECT_EQ(next_run_with(lifted), solved);
  const auto reread = load_cached_reference(file, s.figure, s.body, s.library->goal(squat), s.library->seat(), 0.0);
  ASSERT_TRUE(reread.has_value());
  EXPECT_EQ(*reread, solved);

  // Not a cache file at all: ignored.
  std::ofstream(file) << "{ not json";
  EXPECT_FALSE(load_cached_reference(file, s.figure, s.body, s.library->goal(squat), s.library->seat(), 0.0));
}

TEST(ReferenceCache, KeyChangesWithThePostureDataAndTheSeat) {
  auto& s = shipped();
  TempDir dir;
  fs::create_directories(dir.path);
  const std::size_t squat = *s.graph.find("Squat");
  const PostureGoal& goal = s.library->goal(squat);
  const std::string base = reference_cache_path(dir.path.string(), s.figure, goal, s.library->seat(), false);
  EXPECT_EQ(base, reference_cache_path(dir.path.string(), s.figure, goal, s.library->seat(), false));
  // The same posture with its pelvis 2 cm lower: another file.
  nlohmann::json j;
  std::ifstream(data("postures/squat.json")) >> j;
  j["pelvis"]["height"] = j["pelvis"]["height"].get<double>() - 0.02;
  const fs::path edited = dir.path / "squat.json";
  std::ofstream(edited) << j.dump();
  const PostureGoal lower = load_posture_goal(s.figure, s.body, edited.string());
  EXPECT_NE(base, reference_cache_path(dir.path.string(), s.figure, lower, s.library->seat(), false));
  // A posture on the seat: the seat is part of the key.
  const std::size_t chair = *s.graph.find("Sit on Chair");
  Seat moved = s.library->seat();
  moved.top.x() += 0.2;
  EXPECT_NE(reference_cache_path(dir.path.string(), s.figure, s.library->goal(chair), s.library->seat(), true),
            reference_cache_path(dir.path.string(), s.figure, s.library->goal(chair), moved, true));
}
