// Paper Figs. 9-11 end to end: `posture transit` from Sit on Chair to Stand under the low beam of
// data/scenes/chair_low_beam.json (the beam runs across right above where the figure stands up,
// its underside at 1.60 m). Every frame is re-checked here, independently of the filter: the
// head against the beam by an exact signed distance (geometry's distance()), the whole body
// against the scene and itself with a fresh analytic BodyProximity (the chair is the seat, a
// support, not an obstacle), the feet against where they were on the first frame.
//
// With `--distance sensor` the filter sees obstacles only through sensors 3 cm apart, and a flat
// obstacle can reach between them by up to the shape's sensor gap (geometry's sensor_gap: 1.3 mm
// on the head, 3.0 mm at most on the figure) with every sensor reading free. The exact re-check of
// a sensor run therefore allows the filter's 1 mm plus that gap: the guarantee sensors give.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "posture/avoidance_model.hpp"
#include "posture/collision_filter.hpp"
#include "posture/distance.hpp"
#include "posture/graph_file.hpp"
#include "posture/kinematics.hpp"
#include "posture/sensor_gap.hpp"
#include "posture/motion_library.hpp"
#include "posture/timeline.hpp"
#include "posture/trajectory_io.hpp"
#include "posture/transition_matrix.hpp"
#include "reach_recheck.hpp"

using namespace posture;

namespace {

const char* kScene = POSTURE_DATA_DIR "/scenes/chair_low_beam.json";

struct Outcome {
  int exit_code = -1;
  bool goal_reached = true;
  std::size_t frames = 0;
  int penetrating = 0;              // frames with any pair deeper than 1 mm (analytic re-check)
  double min_clearance = 1e9;       // over every frame and pair (capped at 5 cm)
  double min_head_beam = 1e9;       // exact signed distance head <-> beam over every frame
  double final_head_beam = 1e9;
  int unbalanced = 0;               // frames with the COM outside the support (the timeline's flag)
  double foot_drift = 0;            // largest move of a sole corner from frame 0, m
  double final_pelvis_z = 0;        // root height of the last frame
  double final_head_top = 0;
  int missing_clearance = 0;        // frames without a recorded clearance
  int blocked_moves = 0;            // moves between consecutive frames passing through something
  double head_tolerance = 1e-3;     // m: how deep the head may be in the beam (1 mm; sensors: + its gap)
};

// The deepest an obstacle can be in `segment` (or, with segment < 0, in any part of the figure)
// with every sensor at the planner's spacing outside it, by sensor_gap.
double sensor_slack(const Figure& f, int segment) {
  const double spacing = BodyProximityOptions{}.sensor_spacing;
  double gap = 0;
  for (int s = 0; s < f.segment_count(); ++s)
    if (segment < 0 || s == segment)
      for (const Shape& sh : f.segments[std::size_t(s)].shapes)
        gap = std::max(gap, sensor_gap(sh.geometry, place_sensors(sh.geometry, spacing)).gap);
  return gap;
}

// The frames of a run re-checked (exit_code is left to the caller); `sensors`: the run measured
// obstacles with sensors, so a frame may reach into an obstacle by the sensor gap more (part-part
// pairs are measured exactly in sensor runs too: they keep 1 mm).
Outcome recheck(const Trajectory& t, bool sensors = false) {
  Outcome r;
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Scene s = load_scene(kScene);
  BodyProximityOptions o;
  o.ignore_obstacles = {"chair"};
  BodyProximity body(f, &s, o);
  BodyProximityOptions obstacles_only = o;  // sensor runs: the obstacles with the gap, ...
  obstacles_only.proximity.self_collision = false;
  obstacles_only.penetration_tolerance += sensors ? sensor_slack(f, -1) : 0.0;
  BodyProximity obstacle_body(f, &s, obstacles_only);
  BodyProximity self_body(f, nullptr, o);  // ... the parts against each other with 1 mm
  if (sensors) r.head_tolerance += sensor_slack(f, f.segment_index("head"));
  const Shape* beam = nullptr;
  for (const Obstacle& ob : s.obstacles)
    if (ob.name == "beam") beam = &ob.shape;
  if (!beam) ADD_FAILURE() << "no beam in " << kScene;
  const int head = f.segment_index("head");
  const char* soles[] = {"left_heel_medial",  "left_heel_lateral",  "left_ball_medial",  "left_ball_lateral",
                         "right_heel_medial", "right_heel_lateral", "right_ball_medial", "right_ball_lateral"};
  KinematicsData d(f);
  std::vector<Eigen::Vector3d> sole0;
  r.frames = t.frames.size();
  r.goal_reached = t.goal_reached;
  for (std::size_t i = 0; i < t.frames.size(); ++i) {
    const TrajectoryFrame& fr = t.frames[i];
    const BodyEvaluation e = body.evaluate(fr.q);
    if (sensors ? !obstacle_body.evaluate(fr.q).free || !self_body.evaluate(fr.q).free : !e.free) ++r.penetrating;
    r.min_clearance = std::min(r.min_clearance, e.clearance);
    r.unbalanced += fr.balanced ? 0 : 1;
    if (!std::isfinite(fr.clearance)) ++r.missing_clearance;
    forward_kinematics(f, d, fr.q);
    const WorldShapes ws = world_shapes(f, d);
    double hb = 1e9;
    for (std::size_t k = 0; k < ws.shapes.size(); ++k)
      if (ws.segment[k] == head && beam) hb = std::min(hb, distance(ws.shapes[k], *beam).distance);
    r.min_head_beam = std::min(r.min_head_beam, hb);
    r.final_head_beam = hb;
    for (std::size_t k = 0; k < std::size(soles); ++k) {
      const Eigen::Vector3d p = site_position(f, d, f.site_index(soles[k]));
      if (i == 0) sole0.push_back(p);
      else r.foot_drift = std::max(r.foot_drift, (p - sole0[k]).norm());
    }
    // The straight joint motion from the frame before, every 0.01 rad (the floor aside: a motion
    // between two poses above it cannot pass through it).
    if (i > 0 && test::motion_blocked(body, t.frames[i - 1].q, fr.q)) ++r.blocked_moves;
    r.final_pelvis_z = fr.q[2];
    r.final_head_top = site_position(f, d, f.site_index("head_top")).z();
  }
  return r;
}

Outcome run(const std::string& args, const std::string& tag) {
  const std::string out = ::testing::TempDir() + "/fig911_" + tag + ".json";
  const std::string cmd = std::string(POSTURE_CLI) + " --quiet transit --from \"Sit on Chair\" --to Stand --scene " +
                          kScene + " " + args + " --out " + out;
  const int rc = std::system(cmd.c_str());
  Outcome r = recheck(read_trajectory(out), args.find("--distance sensor") != std::string::npos);
  r.exit_code = WEXITSTATUS(rc);
  return r;
}

// The same transit through the library, with full avoidance under the given clearance-plane
// settings (seed 3, analytic, as `posture transit` runs it).
Outcome run_with(const ClearanceConstraintOptions& clearance) {
  const Figure figure = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const PostureGraph graph = load_posture_graph(POSTURE_DATA_DIR "/graphs/paper.json");
  const Scene scene = load_scene(kScene);
  MotionLibrary library(figure, load_body_map(figure, POSTURE_DATA_DIR "/postures/body.json"), graph,
                        seat_from_scene(kScene), POSTURE_DATA_DIR);
  const std::size_t x = graph.resolve("Sit on Chair", "from"), y = graph.resolve("Stand", "to");
  AvoidanceOptions o;
  o.walk.seed = 3;
  o.clearance = clearance;
  CollisionFilter filter(figure, &scene, o);
  const Trajectory t = run_arcs(library, transit(TransitionMatrix(graph), x, y),
                                library.start_pose(x, scene.figure_root), {}, &filter);
  return recheck(t);
}

void expect_avoided(const Outcome& r, const Outcome& off, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(r.frames, off.frames);
  EXPECT_EQ(r.penetrating, 0) << "no frame penetrates anything (min clearance " << r.min_clearance << " m)";
  EXPECT_EQ(r.blocked_moves, 0) << "no move between two frames passes through anything";
  EXPECT_GE(r.min_head_beam, -r.head_tolerance) << "the head never enters the beam";
  EXPECT_EQ(r.unbalanced, 0) << "every frame balanced";
  EXPECT_LT(r.foot_drift, 5e-3) << "the feet stay planted";
  // As straight as the beam allows: the head ends just under it (not ducked far below), the
  // pelvis ends within 2 cm of Stand's height (the clearance ranks below the supports and the
  // pelvis height above the torso and head orientation, so the figure bends under the beam rather
  // than stay low and upright), and the head top ends lower than standing upright puts it (the
  // head is 12.5 cm into the beam without avoidance).
  EXPECT_LT(r.final_head_beam, 0.02) << "the head ends just under the beam";
  EXPECT_GT(r.final_pelvis_z, off.final_pelvis_z - 0.02) << "the pelvis ends within 2 cm of Stand's height";
  EXPECT_LT(r.final_head_top, off.final_head_top - 0.04) << "the beam keeps it from standing upright";
  std::printf("%s: final pelvis %.4f m (Stand %.4f m), head top %.4f m (upright %.4f m)\n", what.c_str(),
              r.final_pelvis_z, off.final_pelvis_z, r.final_head_top, off.final_head_top);
  // The Stand goal cannot be met exactly under the beam: exit 1, best result written and marked.
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_EQ(r.missing_clearance, 0) << "every frame, the first included, records its clearance";
}

}  // namespace

TEST(AvoidTransit, Figs9to11WithoutAvoidanceTheHeadGoesThroughTheBeam) {
  const Outcome off = run("--avoid off", "off");
  ASSERT_GT(off.frames, 60u);
  EXPECT_EQ(off.exit_code, 0) << "without avoidance the figure stands fully";
  EXPECT_LT(off.min_head_beam, -0.03) << "the head penetrates the beam by several cm";
  EXPECT_GT(off.penetrating, 0);
  EXPECT_EQ(off.missing_clearance, 0) << "with a scene, frames record their clearance even with avoidance off";
}

TEST(AvoidTransit, Figs9to11FullAnalyticStandsAsStraightAsTheBeamAllows) {
  const Outcome off = run("--avoid off", "off2");
  expect_avoided(run("--avoid full --distance analytic --seed 3", "full"), off, "full, analytic");
}

TEST(AvoidTransit, Figs9to11FullSensorStandsAsStraightAsTheBeamAllows) {
  const Outcome off = run("--avoid off", "off3");
  expect_avoided(run("--avoid full --distance sensor --seed 3", "sensor"), off, "full, sensor");
}

TEST(AvoidTransit, Figs9to11ReactiveDoesNotPenetrate) {
  const Outcome r = run("--avoid reactive", "reactive");
  EXPECT_EQ(r.penetrating, 0);
  EXPECT_EQ(r.blocked_moves, 0);
  EXPECT_GE(r.min_head_beam, -1e-3);
  EXPECT_EQ(r.unbalanced, 0);
}

// Robustness to the clearance-plane settings (clearance_constraints.hpp): each setting moved on its
// own across a sensible range round its default (activation 1 cm, margin 3 mm, span 2 cm), and
// the Figs. 9-11 outcomes must hold: nothing penetrated, no move between frames through anything,
// the head never in the beam and ending just under it, every frame balanced, the feet planted.
TEST(AvoidTransit, Figs9to11HoldAcrossClearancePlaneSettings) {
  struct Setting {
    const char* what;
    double activation, margin, span;
  };
  const Setting settings[] = {{"activation 5 mm", 0.005, 0.003, 0.02}, {"activation 1.5 cm", 0.015, 0.003, 0.02},
                              {"margin 2 mm", 0.01, 0.002, 0.02},      {"margin 6 mm", 0.01, 0.006, 0.02},
                              {"span 1 cm", 0.01, 0.003, 0.01},        {"span 4 cm", 0.01, 0.003, 0.04}};
  const Outcome off = run("--avoid off", "off4");
  for (const Setting& k : settings) {
    SCOPED_TRACE(k.what);
    ClearanceConstraintOptions c;
    c.activation = k.activation;
    c.margin = k.margin;
    c.span = k.span;
    const Outcome r = run_with(c);
    EXPECT_EQ(r.penetrating, 0) << "min clearance " << r.min_clearance;
    EXPECT_EQ(r.blocked_moves, 0);
    EXPECT_GE(r.min_head_beam, -1e-3);
    EXPECT_LT(r.final_head_beam, 0.02) << "the head ends just under the beam";
    EXPECT_GT(r.final_pelvis_z, off.final_pelvis_z - 0.02) << "the pelvis ends within 2 cm of Stand's";
    EXPECT_EQ(r.unbalanced, 0);
    EXPECT_LT(r.foot_drift, 5e-3);
    std::printf("%s: final pelvis %.4f m, final head-beam distance %.4f m\n", k.what, r.final_pelvis_z, r.final_head_beam);
  }
}
