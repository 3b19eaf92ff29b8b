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
//
// Once arc b ends short of Stand, the transit continues toward it (goal_continuation.hpp): frames
// whose motion is "continue toward Stand" are appended, and the figure ends straighter than the
// per-frame avoidance left it; they are re-checked like every other frame, and their balance
// against the feet independently.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "posture/avoidance_model.hpp"
#include "posture/behaviour_state.hpp"
#include "posture/collision_filter.hpp"
#include "posture/distance.hpp"
#include "posture/goal_continuation.hpp"
#include "posture/graph_file.hpp"
#include "posture/kinematics.hpp"
#include "posture/sensor_gap.hpp"
#include "posture/motion_library.hpp"
#include "posture/timeline.hpp"
#include "posture/trajectory_io.hpp"
#include "posture/transit_run.hpp"
#include "posture/transition_matrix.hpp"
#include "reach_recheck.hpp"
#include "site_steps.hpp"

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
  int continued = 0;                // frames appended by the end stage ("continue toward Stand")
  int continued_unbalanced = 0;     // of those, with the COM outside the feet (re-computed here)
  double arc_end_angle = 0;         // rad from upright (pelvis or thorax, the larger) where arc b ended
  double arc_end_pelvis_z = 0;      // root height there
  double final_angle = 0;           // the same at the last frame
  Trajectory trajectory;            // what was re-checked
};

// How far the figure is from standing upright, rad: the larger of the pelvis's and the upper
// thorax's rotation from the heading's frame (as Stand's posture check measures it).
double upright_angle(const Figure& f, const KinematicsData& d, double heading) {
  const Eigen::Matrix3d up = heading_rotation(heading, 0.0, 0.0);
  const auto angle = [&](int segment) {
    return Eigen::AngleAxisd(d.world[std::size_t(segment)].linear().transpose() * up).angle();
  };
  return std::max(angle(0), angle(f.segment_index("thorax_upper")));
}

bool continuing(const TrajectoryFrame& fr) {
  return !fr.motions.empty() && fr.motions.front() == "continue toward Stand";
}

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
  // Sensor runs: the obstacles with the gap, the parts against each other with 1 mm.
  std::optional<BodyProximity> obstacle_body, self_body;
  if (sensors) {
    BodyProximityOptions obstacles_only = o;
    obstacles_only.proximity.self_collision = false;
    obstacles_only.penetration_tolerance += sensor_slack(f, -1);
    obstacle_body.emplace(f, &s, obstacles_only);
    self_body.emplace(f, nullptr, o);
    r.head_tolerance += sensor_slack(f, f.segment_index("head"));
  }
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
    if (sensors ? !obstacle_body->evaluate(fr.q).free || !self_body->evaluate(fr.q).free : !e.free) ++r.penetrating;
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
    std::vector<Eigen::Vector2d> feet;
    for (std::size_t k = 0; k < std::size(soles); ++k) {
      const Eigen::Vector3d p = site_position(f, d, f.site_index(soles[k]));
      feet.push_back(p.head<2>());
      if (i == 0) sole0.push_back(p);
      else r.foot_drift = std::max(r.foot_drift, (p - sole0[k]).norm());
    }
    if (continuing(fr)) {
      ++r.continued;
      if (polygon_inside_distance(convex_hull_2d(feet), d.com.head<2>()) < -1e-3) ++r.continued_unbalanced;
    } else {
      r.arc_end_angle = upright_angle(f, d, fr.q[3]);
      r.arc_end_pelvis_z = fr.q[2];
    }
    r.final_angle = upright_angle(f, d, fr.q[3]);
    // The straight joint motion from the frame before, every 0.01 rad (the floor aside: a motion
    // between two poses above it cannot pass through it); in sensor runs with the frames' tolerances.
    if (i > 0) {
      const Eigen::VectorXd& a = t.frames[i - 1].q;
      if (sensors ? test::motion_blocked(*obstacle_body, a, fr.q) || test::motion_blocked(*self_body, a, fr.q)
                  : test::motion_blocked(body, a, fr.q))
        ++r.blocked_moves;
    }
    r.final_pelvis_z = fr.q[2];
    r.final_head_top = site_position(f, d, f.site_index("head_top")).z();
  }
  r.trajectory = t;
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

// The Figs. 9-11 transit's data for library runs: Sit on Chair -> Stand in the low-beam scene.
struct Fig911 {
  Figure figure = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  PostureGraph graph = load_posture_graph(POSTURE_DATA_DIR "/graphs/paper.json");
  Scene scene = load_scene(kScene);
  MotionLibrary library{figure, load_body_map(figure, POSTURE_DATA_DIR "/postures/body.json"), graph,
                        seat_from_scene(kScene), POSTURE_DATA_DIR};
  std::size_t x = graph.resolve("Sit on Chair", "from"), y = graph.resolve("Stand", "to");
  std::vector<std::size_t> arcs() const { return transit(TransitionMatrix(graph), x, y); }
  Eigen::VectorXd start() const { return library.start_pose(x, scene.figure_root); }
};

// The same transit through the library, with full avoidance under the given clearance-plane
// settings (seed 3, analytic, as `posture transit` runs it: then continued toward Stand).
Outcome run_with(const ClearanceConstraintOptions& clearance) {
  const Fig911 p;
  AvoidanceOptions o;
  o.walk.seed = 3;
  o.clearance = clearance;
  CollisionFilter filter(p.figure, &p.scene, o);
  GoalContinuationOptions end;  // the end stage with the same planes
  end.clearance = clearance;
  end.clearance.priority = GoalContinuationOptions::default_clearance().priority;
  return recheck(run_arcs_avoiding(p.library, p.arcs(), p.start(), {}, &filter, end).trajectory);
}

// The end stage's frames: some appended (at most its 2 s), each balanced over the feet, and the
// figure ends straighter than the arc left it.
void expect_continued(const Outcome& r, const Outcome& off) {
  EXPECT_EQ(r.frames, off.frames + std::size_t(r.continued)) << "the arcs' frames, then the end stage's";
  EXPECT_GE(r.continued, 1) << "the end stage continues toward Stand";
  EXPECT_LE(r.continued, 60) << "within its 2 s at 30 fps";
  EXPECT_EQ(r.continued_unbalanced, 0) << "every appended frame balanced over the feet";
  EXPECT_LT(r.final_angle, r.arc_end_angle - 0.01) << "the end stage straightens the figure";
}

// The end stage's frames keep a person's speed: no site of the figure (figure.sites, FK of
// consecutive frames, from the frame before the first appended one) moves more than 2 m/s, 6.7 cm
// a frame at 30 fps. Returns the largest step (m).
double expect_end_stage_within_speed(const Outcome& r, const std::string& what) {
  SCOPED_TRACE(what);
  const Figure f = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const Trajectory& t = r.trajectory;
  const double bound = 2.0 / t.fps;
  int checked = 0;
  for (std::size_t i = 1; i < t.frames.size(); ++i) checked += continuing(t.frames[i]);
  const test::SiteStep worst =
      test::largest_site_step(f, t, [&](std::size_t i) { return continuing(t.frames[i]); });
  EXPECT_GE(checked, 1) << "the end stage appended frames";
  EXPECT_LE(worst.distance, bound) << "an end-stage frame moves " << worst.site << " " << worst.distance
                                   << " m (frame " << worst.frame << "), more than " << bound << " m";
  std::printf("%s: the end stage's %d frames move a site at most %.4f m a frame (bound %.4f m)\n", what.c_str(),
              checked, worst.distance, bound);
  return worst.distance;
}

// `straight`: the largest angle from upright the figure may end with (rad).
void expect_avoided(const Outcome& r, const Outcome& off, const std::string& what, double straight) {
  SCOPED_TRACE(what);
  expect_continued(r, off);
  EXPECT_LT(r.final_angle, straight) << "as straight as the beam allows (arc b ended " << r.arc_end_angle << " rad)";
  EXPECT_EQ(r.penetrating, 0) << "no frame penetrates anything (min clearance " << r.min_clearance << " m)";
  EXPECT_EQ(r.blocked_moves, 0) << "no move between two frames passes through anything";
  EXPECT_GE(r.min_head_beam, -r.head_tolerance) << "the head never enters the beam";
  EXPECT_EQ(r.unbalanced, 0) << "every frame balanced";
  EXPECT_LT(r.foot_drift, 5e-3) << "the feet stay planted";
  // As straight as the beam allows: the head ends just under it (not ducked far below), the
  // pelvis ends within Stand's 1 cm of its height (the clearance ranks below the supports and the
  // pelvis height above the torso and head orientation, so the figure bends under the beam rather
  // than stay low and upright; a 2 cm bound before session 13), and the head top ends lower than
  // standing upright puts it (the head is 12.5 cm into the beam without avoidance).
  EXPECT_LT(r.final_head_beam, 0.02) << "the head ends just under the beam";
  EXPECT_LE(std::abs(r.final_pelvis_z - off.final_pelvis_z), 0.01)
      << "the pelvis ends within Stand's 1 cm of its height (arc b ended " << off.final_pelvis_z - r.arc_end_pelvis_z
      << " m low)";
  EXPECT_LT(r.final_head_top, off.final_head_top - 0.04) << "the beam keeps it from standing upright";
  std::printf("%s: final pelvis %.4f m (Stand %.4f m), head top %.4f m (upright %.4f m), %.4f rad from upright "
              "(arc b ended %.4f rad), %d frames appended\n",
              what.c_str(), r.final_pelvis_z, off.final_pelvis_z, r.final_head_top, off.final_head_top, r.final_angle,
              r.arc_end_angle, r.continued);
  // Under the beam Stand is met at best within its tolerances (0.05 rad, 1 cm): exit 1 with the
  // best result written and marked, or exit 0 if the end stage got the figure that straight.
  EXPECT_EQ(r.exit_code, r.goal_reached ? 0 : 1);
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
  // The per-frame avoidance alone ended 0.184 rad from upright (2026-12-14, 4305f39), 0.437 in
  // session 12's tree; the end stage with its dips 0.114 (0.108 from the 4305f39-like start).
  expect_avoided(run("--avoid full --distance analytic --seed 3", "full"), off, "full, analytic", 0.14);
}

TEST(AvoidTransit, Figs9to11FullSensorStandsAsStraightAsTheBeamAllows) {
  const Outcome off = run("--avoid off", "off3");
  // The per-frame avoidance alone ended 0.389 rad from upright (2026-12-14, 4305f39), 0.405 in
  // session 12's tree; the end stage with its dips 0.112 (0.117 from the lead's start).
  expect_avoided(run("--avoid full --distance sensor --seed 3", "sensor"), off, "full, sensor", 0.14);
}

// The end stage's end meets the rules the analytic one does, from an arc that ends bent-kneed:
// with sensors and seed 1 (cf6f690) arc b's last frame, a random walk's, has the pelvis 6.66 cm
// below Stand's height, and the stage, which held the pelvis where the last frame has it and
// counted an end within "1 cm, or no farther than the start", ended there (0.128 rad, 6.66 cm
// low). Now a start outside Stand's 1 cm has its held height raised into it, and only frames
// within it are ends: the figure ends within Stand's 1 cm of pelvis height and within the same
// 0.14 rad of upright as the other runs, every frame free, balanced, the feet planted.
TEST(AvoidTransit, Figs9to11FullSensorSeed1EndsWithinStandsPelvisHeight) {
  const Outcome off = run("--avoid off", "off6");
  const Outcome r = run("--avoid full --distance sensor --seed 1", "sensor_seed1");
  expect_avoided(r, off, "full, sensor, seed 1", 0.14);  // the pelvis within Stand's 1 cm among its checks
  std::printf("sensor, seed 1: arc b ended %.4f m below Stand's pelvis height, %.4f rad; the end %.4f m, %.4f rad\n",
              off.final_pelvis_z - r.arc_end_pelvis_z, r.arc_end_angle, off.final_pelvis_z - r.final_pelvis_z,
              r.final_angle);
  // Its frames within 2 m/s: on 3438687 a stalled solve's next frame turned the spine 0.2 rad,
  // a fingertip 9.3 cm in one frame; the stage now splits such a step (more frames, same end).
  expect_end_stage_within_speed(r, "full, sensor, seed 1");
}

// The end stage's frames of the analytic seed 1 run keep 2 m/s too (5.0 cm at most on 3438687),
// and it ends within the same bounds as the other runs.
TEST(AvoidTransit, Figs9to11FullAnalyticSeed1EndStageWithinTwoMetresPerSecond) {
  const Outcome off = run("--avoid off", "off7");
  const Outcome r = run("--avoid full --distance analytic --seed 1", "analytic_seed1");
  expect_avoided(r, off, "full, analytic, seed 1", 0.14);
  expect_end_stage_within_speed(r, "full, analytic, seed 1");
}

// The end stage is a deterministic continuation: the same seed gives the same frames, appended
// ones included.
TEST(AvoidTransit, Figs9to11EndStageSameSeedSameFrames) {
  const Outcome a = run("--avoid full --distance analytic --seed 3", "same_a");
  const Outcome b = run("--avoid full --distance analytic --seed 3", "same_b");
  ASSERT_GE(a.continued, 1);
  EXPECT_EQ(a.continued, b.continued);
  ASSERT_EQ(a.trajectory.frames.size(), b.trajectory.frames.size());
  for (std::size_t i = 0; i < a.trajectory.frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(a.trajectory.frames[i].motions, b.trajectory.frames[i].motions);
    EXPECT_EQ((a.trajectory.frames[i].q - b.trajectory.frames[i].q).lpNorm<Eigen::Infinity>(), 0.0);
  }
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
    EXPECT_EQ(r.continued_unbalanced, 0);
    EXPECT_LE(r.final_angle, r.arc_end_angle) << "the end stage never leaves the figure less straight";
    std::printf("%s: final pelvis %.4f m, final head-beam distance %.4f m, %.4f rad from upright (arc b %.4f), %d appended\n",
                k.what, r.final_pelvis_z, r.final_head_beam, r.final_angle, r.arc_end_angle, r.continued);
  }
}

// "As straight as it can": the end stage's answer is the straightest of its family's
// continuations it tries (the plain one and three dips, goal_continuation.hpp). A denser sweep of
// the same family from the same start (the arcs' last frame), each continuation run on its own
// and kept only if this file's own re-check passes it (nothing penetrating, no move through
// anything, balanced, feet planted, the pelvis within Stand's 1 cm), finds nothing straighter by
// more than 0.01 rad; nor do the shipped variants all run (the dips the stage skips when the
// plain continuations end within dip_above). Measured 2026-12-14 (session 12's tree, arc b at
// 0.437 rad): returned 0.1138, the sweep's straightest 0.1118 (a 3 cm dip, head to 0.45 rad);
// session 13 (cf6f690's arcs, 0.149 rad): returned 0.0937, straightest 0.0971.
TEST(AvoidTransit, Figs9to11EndStageIsTheStraightestOfADenserSweepOfItsFamily) {
  const Fig911 p;
  AvoidanceOptions o;
  o.walk.seed = 3;
  CollisionFilter filter(p.figure, &p.scene, o);
  std::vector<ArcReport> reports;
  const Trajectory arcs = run_arcs(p.library, p.arcs(), p.start(), {}, &filter, &reports);
  ASSERT_FALSE(reports.empty());
  ASSERT_FALSE(reports.back().check.ok()) << "the beam keeps arc b from Stand";
  const Outcome off = run("--avoid off", "off5");
  auto stage = [&](const GoalContinuationOptions& end) {
    Trajectory t = arcs;
    continue_toward_goal(p.figure, p.library.body(), p.library.seat(), p.library.goal(p.y), filter.body(), t, nullptr,
                         end);
    return recheck(t);
  };
  auto passes = [&](const Outcome& r) {
    return r.penetrating == 0 && r.blocked_moves == 0 && r.unbalanced == 0 && r.continued_unbalanced == 0 &&
           r.foot_drift < 5e-3 && std::abs(r.final_pelvis_z - off.final_pelvis_z) <= 0.011;
  };
  const Outcome returned = stage({});
  ASSERT_GE(returned.continued, 1);
  EXPECT_TRUE(passes(returned)) << "the returned end passes the re-check";
  std::vector<std::pair<std::string, GoalContinuationOptions>> sweep;
  {  // the shipped variants with every dip run (dip_above 0): the dips the stage skips lose nothing
    GoalContinuationOptions every;
    every.dip_above = 0.0;
    sweep.emplace_back("every shipped variant", every);
  }
  for (double step : {0.0035, 0.0075, 0.01, 0.04}) {  // the plain continuation at other steps
    GoalContinuationOptions end;
    end.variants = {ContinuationVariant{}};
    end.variants[0].step = step;
    sweep.emplace_back("step " + std::to_string(step), end);
  }
  for (double dip : {0.02, 0.03, 0.05, 0.07, 0.1})  // dips between and beyond the shipped 4, 6, 8 cm
    for (double head : {0.15, 0.25, 0.35, 0.45}) {
      GoalContinuationOptions end;
      end.variants = {ContinuationVariant::dipping(dip, head)};
      sweep.emplace_back("dip " + std::to_string(dip) + ", head " + std::to_string(head), end);
    }
  double straightest = 1e9;
  std::string which;
  int kept = 0;
  for (const auto& [what, end] : sweep) {
    const Outcome r = stage(end);
    if (!passes(r)) continue;
    ++kept;
    if (r.final_angle < straightest) {
      straightest = r.final_angle;
      which = what;
    }
  }
  EXPECT_GE(kept, int(sweep.size()) / 2) << "most of the sweep's continuations pass the re-check";
  EXPECT_GE(straightest, returned.final_angle - 0.01)
      << "a denser sweep of the family found " << straightest << " rad (" << which << ") against the returned "
      << returned.final_angle << " rad";
  std::printf("end stage: %.4f rad (arc b %.4f); denser sweep: %d of %zu kept, straightest %.4f rad (%s)\n",
              returned.final_angle, returned.arc_end_angle, kept, sweep.size(), straightest, which.c_str());
}

// The end stage reaches the straight stand from bent arc-b ends, wherever arc b happened to stop.
// Figs. 9-11's corrected motion is chaotic in its inputs (docs/avoidance.md, session 14): with the
// beam moved by k nm (the lead's protocol, /tmp/s15/perturb.sh), arc b (sensor, seed 3) ended
// 0.12-0.96 rad from upright at 0d2f56f and the end stage then 0.069-0.217 rad, 3 of 7 over 0.14;
// with it moved by k um (session 16, at d417b1a) the stage ended 0.32-0.38 rad at 4 of 19 heights.
// The starts (tests/planner/data/figs9to11_bent_arc_ends.json, joint vectors, so they do not move
// with the filter) are three of 0d2f56f's nm arc-b ends (k = 1, 2, -2: 0.601, 0.296, 0.957 rad;
// the arms left raised beside the beam, the head against a clavicle) and four of d417b1a's um
// ends (k = -2, -1, 4, 5: 0.494, 0.381, 0.453, 0.410 rad; the trunk leaning forward, the head
// upright or tilted back under the beam); the stage runs from each with a sensor filter's checker
// on the shipped scene. At 0d2f56f it ended 0.217 (a frame hitting the beam), 0.197 and 0.189 rad
// from the nm ones; at d417b1a (session 15's trust-region retries and arms brought down) 0.131,
// 0.133, 0.112 from those and 0.337, 0.337, 0.310, 0.378 from the um ones (stationary); session
// 16 (the variants held at the bottom of the pelvis band, the head bowed): the um ones 0.116,
// 0.107, 0.096, 0.113, the nm ones as before. Each end is re-checked like the transit runs' and
// must be within the same 0.14 rad.
TEST(AvoidTransit, Figs9to11EndStageStraightFromBentArcEnds) {
  const Outcome off = run("--avoid off", "off8");
  const Fig911 p;
  struct Start {
    std::string name;  // the beam's shift for the run this arc end comes from ("nm+1", "um-2")
    std::vector<double> q;
  };
  // POSTURE_DATA_DIR is the source tree's data/ (CMakeLists.txt); the test data sit beside it.
  const std::string path = POSTURE_DATA_DIR "/../tests/planner/data/figs9to11_bent_arc_ends.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path << ": cannot open (the bent arc-b ends)";
  const nlohmann::json file = nlohmann::json::parse(in);
  ASSERT_EQ(file.value("format", ""), "posture-test-arc-ends") << path << ": field 'format'";
  ASSERT_EQ(file.at("dofs").get<std::vector<std::string>>(), p.figure.dof_names())
      << path << ": field 'dofs' must list the figure's DOFs in its order";
  std::vector<Start> starts;
  for (const nlohmann::json& s : file.at("starts"))
    starts.push_back({s.at("name").get<std::string>(), s.at("q").get<std::vector<double>>()});
  ASSERT_EQ(starts.size(), 7u) << path << ": field 'starts'";
  for (const Start& start : starts) {
    SCOPED_TRACE("arc b's end with the beam moved by " + start.name);
    ASSERT_EQ(int(start.q.size()), p.figure.dof_count());
    AvoidanceOptions o;
    o.walk.seed = 3;
    o.body.distance = "sensor";
    CollisionFilter filter(p.figure, &p.scene, o);
    Trajectory t;
    t.figure = p.figure.source;
    t.dof_names = p.figure.dof_names();
    t.fps = 30.0;
    TrajectoryFrame f;
    f.t = 3.5;
    f.q = Eigen::Map<const Eigen::VectorXd>(start.q.data(), Eigen::Index(start.q.size()));
    f.motions = {"raise the body", "straighten the torso"};
    t.frames.push_back(f);
    const GoalContinuationResult g =
        continue_toward_goal(p.figure, p.library.body(), p.library.seat(), p.library.goal(p.y), filter.body(), t);
    const Outcome r = recheck(t, true);
    EXPECT_GT(r.arc_end_angle, 0.25) << "a bent start";
    EXPECT_GE(r.continued, 1);
    EXPECT_LE(r.continued, 60) << "within its 2 s at 30 fps";
    EXPECT_LT(r.final_angle, 0.14) << "as straight as the beam allows (arc b ended " << r.arc_end_angle << " rad)";
    EXPECT_EQ(r.penetrating, 0) << "min clearance " << r.min_clearance << " m";
    EXPECT_EQ(r.blocked_moves, 0);
    EXPECT_GE(r.min_head_beam, -r.head_tolerance);
    EXPECT_EQ(r.continued_unbalanced, 0);
    EXPECT_LT(r.foot_drift, 5e-3);
    EXPECT_LE(std::abs(r.final_pelvis_z - off.final_pelvis_z), 0.01) << "the pelvis within Stand's 1 cm";
    std::printf("arc b's end at %s: %.4f rad; the end stage %.4f rad (%d frames, continuation %d, %d run, %s, %d frames "
                "solved within a trust region, %ld checks)\n",
                start.name.c_str(), r.arc_end_angle, r.final_angle, r.continued, g.variant + 1, g.variants_run, g.stop.c_str(),
                g.shrunk, g.evaluations);
  }
}
