// `posture transit` as a user runs it: a trajectory file on success; on bad input exit 2, a
// one-line error and no output file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "posture/goal_escape.hpp"
#include "posture/kinematics.hpp"
#include "posture/trajectory_io.hpp"
#include "planner/site_steps.hpp"
#include "planner/transit_summary.hpp"
#include "support/cli_run.hpp"

namespace {
// What a user sees: stdout and stderr together.
posture::test::RunResult run_cli(const std::string& args) { return posture::test::posture_cli_merged(args); }
}  // namespace

TEST(TransitCli, StandToSquatWritesFrames) {
  const std::string out = ::testing::TempDir() + "/stand_squat.json";
  std::filesystem::remove(out);
  const auto r = run_cli("transit --from Stand --to Squat --fps 20 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(out));
  ASSERT_TRUE(j.contains("frames"));
  EXPECT_EQ(j["frames"].size(), 31u);  // 1.5 s at 20 fps, plus the first frame
  EXPECT_NE(r.out.find("arcs a"), std::string::npos) << r.out;
}

// --reference-cache: the first run writes the solved reference pose it starts from, a second run
// loads it, and both give the frames of a run without a cache.
TEST(TransitCli, ReferenceCacheKeepsPosesAndChangesNothing) {
  namespace fs = std::filesystem;
  const std::string dir = ::testing::TempDir() + "/reference_cache_cli";
  fs::remove_all(dir);
  const std::string plain = ::testing::TempDir() + "/cache_plain.json";
  const auto r0 = run_cli("transit --from Stand --to Squat --fps 20 --out " + plain);
  ASSERT_EQ(r0.code, 0) << r0.out;
  const nlohmann::json expected = nlohmann::json::parse(std::ifstream(plain))["frames"];
  for (int run = 0; run < 2; ++run) {
    const std::string out = ::testing::TempDir() + "/cache_run" + std::to_string(run) + ".json";
    const auto r = run_cli("transit --from Stand --to Squat --fps 20 --reference-cache " + dir + " --out " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    bool stand = false;  // the start posture's solved pose, the one arc a uses
    for (const auto& e : fs::directory_iterator(dir))
      stand = stand || (e.path().filename().string().rfind("stand-", 0) == 0 && e.path().extension() == ".json");
    EXPECT_TRUE(stand) << "run " << run << ": no cached Stand reference pose in " << dir;
    const nlohmann::json frames = nlohmann::json::parse(std::ifstream(out))["frames"];
    ASSERT_EQ(frames.size(), expected.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const auto& a = frames[i]["q"];
      const auto& b = expected[i]["q"];
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k)
        ASSERT_NEAR(a[k].get<double>(), b[k].get<double>(), 1e-9) << "run " << run << " frame " << i << " dof " << k;
    }
  }
}

TEST(TransitCli, UnknownPostureIsBadInputAndWritesNothing) {
  const std::string out = ::testing::TempDir() + "/never.json";
  std::filesystem::remove(out);
  const auto r = run_cli("transit --from Stand --to Fly --out " + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--to: unknown posture 'Fly'"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// --landing measured (TimelineOptions::landing.measured, the default since 2026-12-14 session 12)
// and --landing timed: Stand -> Kneel on One Knee (arcs a e: the right knee and toes land) ends in
// its posture either way (exit 0), the timed landing moves the figure otherwise than the measured
// one (the flag reaches the timeline), and without the flag the frames are the measured landing's.
TEST(TransitCli, MeasuredLandingEndsInThePostureAndChangesTheMotion) {
  const std::string timed = ::testing::TempDir() + "/landing_timed.json";
  const std::string measured = ::testing::TempDir() + "/landing_measured.json";
  const std::string plain = ::testing::TempDir() + "/landing_default.json";
  for (const std::string& f : {timed, measured, plain}) std::filesystem::remove(f);
  const auto r0 = run_cli("transit --from Stand --to \"Kneel on One Knee\" --fps 20 --landing timed --out " + timed);
  ASSERT_EQ(r0.code, 0) << r0.out;
  const auto r = run_cli("transit --from Stand --to \"Kneel on One Knee\" --fps 20 --landing measured --out " + measured);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto r1 = run_cli("transit --from Stand --to \"Kneel on One Knee\" --fps 20 --out " + plain);
  ASSERT_EQ(r1.code, 0) << r1.out;
  const nlohmann::json a = nlohmann::json::parse(std::ifstream(timed))["frames"];
  const nlohmann::json b = nlohmann::json::parse(std::ifstream(measured))["frames"];
  const nlohmann::json c = nlohmann::json::parse(std::ifstream(plain))["frames"];
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(b.size(), c.size());
  double largest = 0.0, from_default = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < a[i]["q"].size(); ++k) {
      largest = std::max(largest, std::abs(a[i]["q"][k].get<double>() - b[i]["q"][k].get<double>()));
      from_default = std::max(from_default, std::abs(c[i]["q"][k].get<double>() - b[i]["q"][k].get<double>()));
    }
  EXPECT_GT(largest, 1e-3) << "--landing timed gave the measured landing's frames";
  EXPECT_EQ(from_default, 0.0) << "the default landing is the measured one";
}

TEST(TransitCli, UnknownLandingIsBadInputAndWritesNothing) {
  const std::string out = ::testing::TempDir() + "/landing_never.json";
  std::filesystem::remove(out);
  const auto r = run_cli("transit --from Stand --to Squat --landing sideways --out " + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--landing: must be timed or measured"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// --speed-limit (the filter's AvoidanceOptions::max_site_speed) and --ik-speed-limit (the timeline's
// TimelineOptions::max_site_speed, which sets the per-frame IK's trust region IkOptions::max_site_travel
// = limit / fps and waits for frames it holds back): bad values and a filter limit without a filter
// are bad input, and nothing is written.
TEST(TransitCli, BadSpeedLimitsAreBadInputAndWriteNothing) {
  const std::string out = ::testing::TempDir() + "/speed_never.json";
  std::filesystem::remove(out);
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--speed-limit -1 --avoid reactive", "--speed-limit: must be a speed in m/s >= 0"},
           {"--speed-limit 2", "--speed-limit: limits the collision filter: add --avoid reactive or full"},
           {"--ik-speed-limit -0.5", "--ik-speed-limit: must be a speed in m/s >= 0"}}) {
    const auto r = run_cli("transit --from Stand --to Squat " + args + " --out " + out);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << args << "\n" << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

// --ik-speed-limit: Kneel on Both Knees -> Crawl (arc m alone). Without it the hands cannot reach
// the floor while balance keeps the COM behind the knees, and the landing's press twists the trunk:
// the head moves about 50 cm in one frame (docs/motion.md, session 16; arc c was the example until
// its buttocks landed on the front of the seat); with a 1.8 m/s trust region no site moves much
// more than 6 cm a frame, and the path still ends in its posture (exit 0).
TEST(TransitCli, IkSpeedLimitKeepsKneelToCrawlWithinAPersonsSpeed) {
  const posture::Figure f = posture::load_figure(POSTURE_DATA_DIR "/figures/human.json");
  double largest[2] = {0.0, 0.0};
  for (int limited = 0; limited < 2; ++limited) {
    const std::string out = ::testing::TempDir() + "/crawl_speed_" + std::to_string(limited) + ".json";
    std::filesystem::remove(out);
    const auto r = run_cli("transit --from \"Kneel on Both Knees\" --to Crawl " +
                           std::string(limited ? "--ik-speed-limit 1.8 " : "") + "--out " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    largest[limited] = posture::test::largest_site_step(f, posture::read_trajectory(out)).distance;
  }
  std::printf("Kneel on Both Knees -> Crawl: largest site step %.4f m a frame, %.4f m with --ik-speed-limit 1.8\n",
              largest[0], largest[1]);
  EXPECT_GT(largest[0], 0.15) << "without the trust region arc m jumps";
  EXPECT_LT(largest[1], 0.07) << "1.8 m/s at 30 fps is 6 cm a frame (the region may end a little past it)";
}

TEST(TransitCli, BadFpsIsBadInput) {
  const auto r = run_cli("transit --from Stand --to Squat --fps -3 --out " + ::testing::TempDir() + "/x.json");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--fps"), std::string::npos) << r.out;
}


// The shipped trap (data/scenes/hand_in_box.json, arc u of data/graphs/hand_in_box.json) as a user
// runs it with full avoidance: exit 0 (the arc's goals met), the summary reports the held reach
// escaped by the search (cells searched, within the search's check budget per escape) and no frame
// left colliding, and the written trajectory ends with the right palm at the last reach's target
// (the pelvis where that reach starts, 2 s, plus [0.50, -0.20, 0.72], as the motion reads it).
TEST(TransitCli, TrapSceneFullAvoidanceEscapesToTheTarget) {
  const std::string out = ::testing::TempDir() + "/trap_cli.json";
  std::filesystem::remove(out);
  const auto r = run_cli("transit --graph graphs/hand_in_box.json --from Stand --to \"Hand over Box\" --scene "
                         "scenes/hand_in_box.json --avoid full --seed 3 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  using posture::test::summary_count;
  const long escaped = summary_count(r.out, "motion goals escaped");
  const long reached = summary_count(r.out, "motion goals escaped (");
  const long searches = summary_count(r.out, "searches");
  const long cells = summary_count(r.out, "searches (");
  EXPECT_GE(escaped, 1) << r.out;
  EXPECT_GE(reached, 1) << r.out;
  EXPECT_GE(searches, 1) << r.out;
  EXPECT_GT(cells, 0) << r.out;
  EXPECT_LE(cells, searches * posture::GoalEscapeOptions::default_budget().max_checks) << r.out;
  EXPECT_EQ(summary_count(r.out, "frames still colliding"), 0) << r.out;
  // The goal-escape log: one line per escape (frame, the goal, reached or not, cells, checks).
  int logged = 0, logged_reached = 0;
  for (std::size_t at = r.out.find("  goal escape at frame "); at != std::string::npos;
       at = r.out.find("  goal escape at frame ", at + 1)) {
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    ++logged;
    logged_reached += line.find(", reached by the ") != std::string::npos ? 1 : 0;
    EXPECT_NE(line.find("'right hand above the lid'"), std::string::npos) << line;
    EXPECT_NE(line.find(" cells, "), std::string::npos) << line;
    EXPECT_NE(line.find(" checks)"), std::string::npos) << line;
  }
  EXPECT_EQ(logged, escaped) << r.out;
  EXPECT_EQ(logged_reached, reached) << r.out;

  const posture::Trajectory t = posture::read_trajectory(out);
  const posture::Figure f = posture::load_figure(POSTURE_DATA_DIR "/figures/human.json");
  ASSERT_GT(t.frames.size(), 60u);
  posture::KinematicsData d(f);
  posture::forward_kinematics(f, d, t.frames[std::size_t(std::lround(2.0 * t.fps)) - 1].q);
  const Eigen::Vector3d target = d.world[0].translation() + Eigen::Vector3d(0.50, -0.20, 0.72);
  posture::forward_kinematics(f, d, t.frames.back().q);
  const double miss = (posture::site_position(f, d, f.site_index("right_palm")) - target).norm();
  EXPECT_LT(miss, 0.01) << "the palm ends " << miss << " m from its target\n" << r.out;
  int escape_frames = 0;
  for (const posture::TrajectoryFrame& fr : t.frames) escape_frames += fr.escape == "search" ? 1 : 0;
  EXPECT_GT(escape_frames, 10) << "the search's path is played over the frames that follow it";
}

// --speed-limit 2 on the shipped trap, reactive: without it the filter's correction carries the hand
// out of the box's open side, 51-65 cm in one frame (a free move, so no check catches it;
// test_avoid_filter_speed.cpp); with it no site moves more than 2 m/s between frames, the summary
// counts the frames held back, and none is left colliding.
TEST(TransitCli, SpeedLimitKeepsTheReactiveTrapWithinIt) {
  const std::string out = ::testing::TempDir() + "/trap_speed.json";
  std::filesystem::remove(out);
  const auto r = run_cli("transit --graph graphs/hand_in_box.json --from Stand --to \"Hand over Box\" --scene "
                         "scenes/hand_in_box.json --avoid reactive --seed 3 --speed-limit 2 --out " + out);
  ASSERT_TRUE(std::filesystem::exists(out)) << r.out;
  EXPECT_NE(r.out.find("frames held back by the speed limit of 2 m/s"), std::string::npos) << r.out;
  EXPECT_EQ(posture::test::summary_count(r.out, "frames still colliding"), 0) << r.out;
  const posture::Trajectory t = posture::read_trajectory(out);
  const posture::Figure f = posture::load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const posture::test::SiteStep worst = posture::test::largest_site_step(f, t);
  EXPECT_LE(worst.distance, 2.0 / t.fps + 1e-9) << worst.site << " moves " << worst.distance << " m at frame " << worst.frame;
}

// Issue 5's "no frame penetrates" allows the checker's 1 mm penetration tolerance: a pose is free
// down to -1 mm, so a run can measure a negative minimum clearance with no frame left colliding
// (Figs. 9-11, sensor, seed 3 in session 16: right_middle_3|right_thigh at -0.0997 cm, frames 84-85,
// the exact distance of that self pair). The summary says so: its minimum is the written frames'
// (the end stage's too), with the frame, how many frames measure below 0 and how many deeper than
// the tolerance, and none deeper than it when no frame is left colliding.
TEST(TransitCli, SummaryMinimumClearanceIsTheWrittenFramesAgainstTheTolerance) {
  const std::string out = ::testing::TempDir() + "/figs9to11_sensor_summary.json";
  std::filesystem::remove(out);
  const auto r = run_cli("transit --from \"Sit on Chair\" --to Stand --scene scenes/chair_low_beam.json --avoid full "
                         "--distance sensor --seed 3 --out " + out);
  ASSERT_TRUE(std::filesystem::exists(out)) << r.out;
  const std::size_t at = r.out.find(" corrected, min clearance ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
  // The line read in order: each literal where expected, each number right after it.
  std::size_t b = 0;
  const auto literal = [&](const std::string& text) {
    const bool ok = line.compare(b, text.size(), text) == 0;
    b += ok ? text.size() : 0;
    return ok;
  };
  const auto number = [&] {
    std::size_t used = 0;
    const double v = std::stod(line.substr(b), &used);
    b += used;
    return v;
  };
  ASSERT_TRUE(literal(" corrected, min clearance ")) << line;
  const double printed_cm = number();
  ASSERT_TRUE(literal(" cm (")) << line;
  const std::size_t frame_at = line.find(", frame ", b);
  ASSERT_NE(frame_at, std::string::npos) << line;
  const std::string pair = line.substr(b, frame_at - b);
  b = frame_at;
  ASSERT_TRUE(literal(", frame ")) << line;
  const int frame = int(number());
  ASSERT_TRUE(literal("; ")) << line;
  const int below = int(number());
  ASSERT_TRUE(literal(" frames below 0, ")) << line;
  const int beyond = int(number());
  ASSERT_TRUE(literal(" deeper than the ")) << line;
  const double tolerance_cm = number();
  ASSERT_TRUE(literal(" cm penetration tolerance)")) << line;
  EXPECT_DOUBLE_EQ(tolerance_cm, 0.1) << line;

  const posture::Trajectory t = posture::read_trajectory(out);
  ASSERT_FALSE(t.frames.empty());
  double lowest = std::numeric_limits<double>::infinity();
  int lowest_frame = -1, n_below = 0, n_beyond = 0;
  for (std::size_t i = 0; i < t.frames.size(); ++i) {
    const double c = t.frames[i].clearance;
    if (c < lowest) lowest = c, lowest_frame = int(i);
    n_below += c < 0 ? 1 : 0;
    n_beyond += c < -tolerance_cm / 100 ? 1 : 0;
  }
  ASSERT_GE(lowest_frame, 0);
  EXPECT_NEAR(printed_cm, lowest * 100, 1e-5 * std::max(1.0, std::abs(lowest * 100))) << line;
  EXPECT_EQ(frame, lowest_frame) << line;
  EXPECT_EQ(pair, t.frames[std::size_t(lowest_frame)].closest_pair) << line;
  EXPECT_EQ(below, n_below) << line;
  EXPECT_EQ(beyond, n_beyond) << line;
  // A written frame deeper than the tolerance is not free: the filter counts it colliding (the end
  // stage appends free frames only).
  if (posture::test::summary_count(r.out, "frames still colliding") == 0) {
    EXPECT_EQ(beyond, 0) << r.out;
  }
}
