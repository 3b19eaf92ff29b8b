// The collision filter's speed limit (AvoidanceOptions::max_site_speed, session 13; off by
// default, see collision_filter.hpp): an accepted pose moves no site of the figure more than
// 2 m/s x the frame time from the pose accepted before; a faster answer is taken part of the way
// (FrameVerdict::held_back) and the rest on the following frames. Measured here by forward
// kinematics of the written frames, every site of the figure. (Figs. 9-11 with the limit: the arcs
// still move a site 82 cm where the limit yields to a new support in arc f, docs/avoidance.md.)
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "posture/collision_filter.hpp"
#include "posture/graph_file.hpp"
#include "posture/motion_library.hpp"
#include "posture/trajectory_io.hpp"
#include "posture/transit_run.hpp"
#include "posture/transition_matrix.hpp"
#include "reach_recheck.hpp"
#include "site_steps.hpp"

using namespace posture;

namespace {

constexpr double kMaxSpeed = 2.0;                   // m/s: AvoidanceOptions' default
constexpr double kMaxStep = kMaxSpeed / 30.0;       // m a frame at the transits' 30 fps

const Figure& human() {
  static const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  return f;
}

// A transit through the library as `posture transit --avoid MODE --seed 3` runs it, with the
// filter's speed limit given.
struct FilteredRun {
  Trajectory t;
  AvoidanceStats stats;
};
FilteredRun filtered_run(const char* graph_file, const char* scene_file, const char* from, const char* to, AvoidMode mode,
                double max_site_speed) {
  const PostureGraph graph = load_posture_graph(graph_file);
  const Scene scene = load_scene(scene_file);
  const MotionLibrary library(human(), load_body_map(human(), POSTURE_DATA_DIR "/postures/body.json"), graph,
                              seat_from_scene(scene_file), POSTURE_DATA_DIR);
  const std::size_t x = graph.resolve(from, "from"), y = graph.resolve(to, "to");
  AvoidanceOptions o;
  o.mode = mode;
  o.walk.seed = 3;
  o.max_site_speed = max_site_speed;
  CollisionFilter filter(human(), &scene, o);
  FilteredRun r;
  r.t = run_arcs_avoiding(library, transit(TransitionMatrix(graph), x, y), library.start_pose(x, scene.figure_root),
                          {}, &filter)
            .trajectory;
  r.stats = filter.stats();
  return r;
}

const char* kTrapGraph = POSTURE_DATA_DIR "/graphs/hand_in_box.json";
const char* kTrapScene = POSTURE_DATA_DIR "/scenes/hand_in_box.json";
FilteredRun trap(AvoidMode mode, double max_site_speed) {
  return filtered_run(kTrapGraph, kTrapScene, "Stand", "Hand over Box", mode, max_site_speed);
}
// The palm to the last reach's target at the last frame (the pelvis where that reach starts, 2 s,
// plus [0.50, -0.20, 0.72], as the motion reads it), m.
double trap_final_error(const Trajectory& t) {
  return test::recheck_reach(t, kTrapScene, 2.0, Eigen::Vector3d(0.50, -0.20, 0.72)).final_error;
}

void expect_within(const test::SiteStep& s, const char* what) {
  EXPECT_LE(s.distance, kMaxStep) << what << ": " << s.site << " moves " << 100 * s.distance << " cm between frames "
                                  << s.frame - 1 << " and " << s.frame;
}

}  // namespace

// The trap's reactive run: without the limit the measurement sees the jump (session 12: the
// correction moved the palm 53.5 cm out of the box's open side between frames 234 and 235; the
// motion's own reach end moves the right elbow 15.5 cm at frame 55); with it no site moves faster
// than 2 m/s, and the hand still stays in the box, far from its target, nothing colliding.
TEST(AvoidFilterSpeed, TrapReactiveNoSiteFasterThanTheLimitAndWithoutItAJump) {
  const FilteredRun off = trap(AvoidMode::Reactive, 0.0);
  const test::SiteStep s0 = test::largest_site_step(human(), off.t);
  std::printf("trap reactive without the limit: %s moves %.1f cm between frames %zu and %zu\n", s0.site.c_str(),
              100 * s0.distance, s0.frame - 1, s0.frame);
  EXPECT_GT(s0.distance, kMaxStep) << "without the limit some site moves faster";
  EXPECT_EQ(off.stats.frames_held_back, 0);

  const FilteredRun on = trap(AvoidMode::Reactive, kMaxSpeed);
  const test::SiteStep s1 = test::largest_site_step(human(), on.t);
  std::printf("trap reactive with the limit: %s moves %.2f cm (frame %zu), %d frames held back\n", s1.site.c_str(),
              100 * s1.distance, s1.frame, on.stats.frames_held_back);
  expect_within(s1, "trap reactive");
  EXPECT_GT(on.stats.frames_held_back, 0);
  EXPECT_EQ(on.stats.frames_colliding, 0);
  EXPECT_GT(trap_final_error(on.t), 0.25) << "the hand stays in the box";
}

// The trap's full run with the limit: the escape still frees the hand (it ends at its target),
// and no site moves faster than the limit, the escape path's frames included.
TEST(AvoidFilterSpeed, TrapFullWithTheLimitReachesTheTarget) {
  const FilteredRun on = trap(AvoidMode::Full, kMaxSpeed);
  const test::SiteStep s = test::largest_site_step(human(), on.t);
  std::printf("trap full with the limit: %s moves %.2f cm (frame %zu), %d frames held back, %d escapes (%d reached)\n",
              s.site.c_str(), 100 * s.distance, s.frame, on.stats.frames_held_back, on.stats.goal_escapes,
              on.stats.goal_escapes_succeeded);
  expect_within(s, "trap full");
  EXPECT_LT(trap_final_error(on.t), 0.01);
  EXPECT_GE(on.stats.goal_escapes_succeeded, 1);
  EXPECT_EQ(on.stats.frames_colliding, 0);
}
