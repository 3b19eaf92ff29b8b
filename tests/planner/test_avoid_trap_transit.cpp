// The trap in a transit (paper section 4.4, issue 5's "a trap scene where plain descent gets
// stuck"): data/graphs/hand_in_box.json's arc u (Stand -> Hand over Box) in
// data/scenes/hand_in_box.json. The right hand reaches into a box open only towards the figure,
// then for a point 24 cm above the lid (the pelvis where that reach starts + [0.50, -0.20, 0.72],
// data/motions/u_stand_to_hand_over_box.json). Each run is `posture transit` as a user runs it,
// its frames re-checked independently of the filter (reach_recheck.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "posture/avoidance_model.hpp"
#include "posture/goal_escape.hpp"
#include "posture/kinematics.hpp"
#include "posture/trajectory_io.hpp"
#include "planner/reach_recheck.hpp"
#include "planner/transit_summary.hpp"
#include "support/cli_run.hpp"

using namespace posture;
using posture::test::summary_count;

namespace {

const char* kScene = POSTURE_DATA_DIR "/scenes/hand_in_box.json";
constexpr double kLastReachStart = 2.0;  // s: "right hand above the lid"

struct TrapRun {
  int code = -1;
  std::string out;
  Trajectory t;
  int penetrating = 0;     // frames with a pair deeper than 1 mm (independent re-check)
  int blocked_moves = 0;   // frame-to-frame motions passing through something deeper than 1 mm
  int escape_frames = 0;   // frames recording an escape
  int search_frames = 0;   // of those, frames recording the search
  int walk_frames = 0;     // of those, frames recording the random walk
  int unbalanced = 0;
  double final_error = 1e9;  // palm to the last reach's target at the last frame, m
  double final_palm_z = 0;   // m
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

TrapRun run(const std::string& mode, const std::string& tag, int seed = 3) {
  TrapRun r;
  const std::string file = ::testing::TempDir() + "/trap_transit_" + tag + ".json";
  std::filesystem::remove(file);
  const auto cli = test::posture_cli_merged("transit --graph graphs/hand_in_box.json --from Stand --to \"Hand over Box\" "
                                            "--scene " + std::string(kScene) + " --avoid " + mode +
                                            " --seed " + std::to_string(seed) + " --out " + file);
  r.code = cli.code;
  r.out = cli.out;
  if (!std::filesystem::exists(file)) return r;
  r.t = read_trajectory(file);
  const test::ReachRecheck c = test::recheck_reach(r.t, kScene, kLastReachStart, Eigen::Vector3d(0.50, -0.20, 0.72));
  r.penetrating = c.penetrating;
  r.blocked_moves = c.blocked_moves;
  r.escape_frames = c.escape_frames;
  r.target = c.target;
  r.final_error = c.final_error;
  r.final_palm_z = c.final_palm.z();
  for (const TrajectoryFrame& fr : r.t.frames) {
    if (fr.escape == "search") ++r.search_frames;
    if (fr.escape == "random_walk") ++r.walk_frames;
    if (!fr.balanced) ++r.unbalanced;
  }
  return r;
}


}  // namespace

constexpr double kLidBottom = 1.36, kLidTop = 1.38;  // m (data/scenes/hand_in_box.json)

TEST(AvoidTrapTransit, WithoutAvoidanceTheHandGoesThroughTheLid) {
  const TrapRun off = run("off", "off");
  ASSERT_EQ(off.code, 0) << off.out;
  EXPECT_GT(off.penetrating, 3) << "the forearm and hand rise through the lid";
  EXPECT_LT(off.final_error, 0.01) << "and the hand reaches its target above it";
}

// Plain descent (reactive: the descent and the behaviours' re-solve, no escape) keeps the hand
// pressed under the lid: the goal is held back on many frames and the hand ends inside the box,
// far from its target; no frame penetrates and no move between frames passes through the box.
TEST(AvoidTrapTransit, ReactiveStaysStuckUnderTheLid) {
  const TrapRun reactive = run("reactive", "reactive");
  ASSERT_FALSE(reactive.t.frames.empty()) << reactive.out;
  EXPECT_GT(reactive.final_error, 0.25) << "the hand stays in the box";
  EXPECT_LT(reactive.final_palm_z, kLidBottom) << "below the lid";
  EXPECT_GT(summary_count(reactive.out, "frames with a goal held back by collision"), 30) << reactive.out;
  EXPECT_EQ(reactive.escape_frames, 0);
  EXPECT_NE(reactive.out.find("0 random walks, 0 searches"), std::string::npos) << reactive.out;
  EXPECT_EQ(reactive.penetrating, 0);
  EXPECT_EQ(reactive.blocked_moves, 0);
  EXPECT_EQ(reactive.unbalanced, 0);
}

// Full avoidance frees the hand: the held reach is escaped by the search (the walk fails first:
// a random walk descending towards the target stays under the lid), its path followed back out
// of the open side and over the lid, and the hand ends at its target, with no frame penetrating
// (re-checked independently), no move between frames passing through the box, every frame
// balanced.
TEST(AvoidTrapTransit, FullFreesTheHandBySearch) {
  const TrapRun full = run("full", "full");
  ASSERT_FALSE(full.t.frames.empty()) << full.out;
  EXPECT_LT(full.final_error, 0.01) << full.out;
  EXPECT_GT(full.final_palm_z, kLidTop) << "above the lid";
  EXPECT_GE(summary_count(full.out, "reached, their path followed"), 1) << full.out;
  // The escape aims at the reach's end above the lid (ProposedFrame::final_constraints), so the
  // first one, run while the reach's target still moves through the lid, reaches it: no escape
  // fails (session 11, aimed at that moving target, the first failed and a second one reached).
  EXPECT_EQ(summary_count(full.out, "motion goals escaped"), summary_count(full.out, "motion goals escaped ("))
      << full.out;
  EXPECT_GT(full.search_frames, 10) << "the search's path was followed (recorded in the frames)";
  // The path is shortcut (corner to corner, then between any two of its poses, each checked):
  // 92-95 poses in session 11 against the grid path's 119-126 before; 67-68 aimed at the reach's end.
  EXPECT_LT(summary_count(full.out, "frames), "), 110) << "the escape path followed is shortcut\n" << full.out;
  EXPECT_EQ(full.walk_frames, 0) << "no random walk reached the target";
  // The escape that freed it: the last frame recording an escape records the search.
  std::string last;
  for (const TrajectoryFrame& f : full.t.frames)
    if (!f.escape.empty()) last = f.escape;
  EXPECT_EQ(last, "search");
  EXPECT_EQ(full.penetrating, 0);
  EXPECT_EQ(full.blocked_moves, 0);
  EXPECT_EQ(full.unbalanced, 0);
  std::printf("trap full: final palm error %.4f m, %d search frames\n", full.final_error, full.search_frames);
}

TEST(AvoidTrapTransit, SameSeedSameFrames) {
  const TrapRun a = run("full", "seed_a", 11);
  const TrapRun b = run("full", "seed_b", 11);
  ASSERT_FALSE(a.t.frames.empty());
  EXPECT_GT(a.search_frames, 0) << "seed 11 escapes too (two identical failing runs would not do)";
  EXPECT_LT(a.final_error, 0.01);
  ASSERT_EQ(a.t.frames.size(), b.t.frames.size());
  for (std::size_t i = 0; i < a.t.frames.size(); ++i) {
    EXPECT_EQ(a.t.frames[i].q, b.t.frames[i].q) << "frame " << i;
    EXPECT_EQ(a.t.frames[i].escape, b.t.frames[i].escape) << "frame " << i;
  }
}
