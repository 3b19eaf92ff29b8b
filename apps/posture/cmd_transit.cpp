// posture transit: run the shortest path of motion sequences between two postures and write the frames.
#include <chrono>
#include <cmath>
#include <optional>
#include <iostream>

#include "command.hpp"
#include "posture/collision_filter.hpp"
#include "posture/error.hpp"
#include "posture/graph_file.hpp"
#include "posture/motion_library.hpp"
#include "posture/timeline.hpp"
#include "posture/trajectory_io.hpp"
#include "posture/transit_run.hpp"
#include "posture/transition_matrix.hpp"

namespace {

struct TransitOptions {
  std::string from, to, out, scene;
  std::string graph = "graphs/paper.json";
  std::string figure = "figures/human.json";
  std::string body = "postures/body.json";
  double fps = 30.0;
  std::string avoid = "off", distance = "analytic";  // collision avoidance (issue 5)
  std::uint64_t seed = 1;
  std::string reference_cache;  // directory of solved reference poses ("" = memory only)
  bool stepping = false;        // automatic stepping (stepping.hpp)
  std::string ik = "regularized";  // per-frame IK: regularized or default (TimelineOptions)
  std::string landing = "measured";  // how landing contacts take weight: measured or timed (LandingOptions)
  double speed_limit = 0.0;     // m/s: the filter's per-frame site speed limit (AvoidanceOptions::max_site_speed)
  double ik_speed_limit = 0.0;  // m/s: the per-frame IK's trust region (TimelineOptions::max_site_speed)
};

std::function<int()> setup_transit(CLI::App& sub) {
  auto o = std::make_shared<TransitOptions>();
  sub.add_option("--from", o->from, "Initial posture: name, alias or number")->required();
  sub.add_option("--to", o->to, "Final posture: name, alias or number")->required();
  sub.add_option("--out", o->out, "Output trajectory (.json, .bvh or .csv)")->required();
  sub.add_option("--scene", o->scene, "Scene file; its \"seat\" (or box obstacle named \"seat\") is the chair");
  sub.add_option("--fps", o->fps, "Frames per second (default 30)");
  sub.add_option("--graph", o->graph, "Posture-graph file (default graphs/paper.json)");
  sub.add_option("--figure", o->figure, "Figure file (default figures/human.json)");
  sub.add_option("--body", o->body, "Body map: contact groups and behaviour bindings (default postures/body.json)");
  sub.add_option("--avoid", o->avoid, "Collision avoidance: off, reactive (descent) or full (descent, random walk, search)");
  sub.add_option("--distance", o->distance, "Collision measure for --avoid: analytic or sensor");
  sub.add_option("--seed", o->seed, "Seed of the random-walk escape (same seed, same result)");
  sub.add_option("--reference-cache", o->reference_cache,
                 "Directory keeping solved reference poses between runs (each checked against its posture when loaded)");
  sub.add_flag("--stepping", o->stepping,
               "Automatic stepping: a foot steps when balance cannot keep the centre of mass over the feet");
  sub.add_option("--ik", o->ik,
                 "Per-frame IK: regularized (the default: a pull toward the previous frame; continuous in its "
                 "inputs), or default (the unregularised solve used before 2026-12-14)");
  sub.add_option("--landing", o->landing,
                 "How a landing contact takes weight: measured (the default: it counts for balance once measured "
                 "within 1 cm of its surface, then loads; the old support keeps the weight until then), or timed "
                 "(over the last 10% of its travel)");
  sub.add_option("--speed-limit", o->speed_limit,
                 "With --avoid: no answer of the filter moves a body site faster than this (m/s; e.g. 2; "
                 "default 0, off); a faster correction is taken as far as the limit allows and finished later");
  sub.add_option("--ik-speed-limit", o->ik_speed_limit,
                 "A trust region for the per-frame IK: no solve moves a body site faster than this (m/s; e.g. 1.8; "
                 "default 0, off; experimental: about 1.1x the work per frame; an arc it holds back lasts up to 3 s longer: 2 s held, 1 s settling)");
  return [o] {
    using namespace posture;
    AvoidanceOptions avoid_options;
    try {
      avoid_options.mode = parse_avoid_mode(o->avoid);
    } catch (const std::invalid_argument&) {
      throw InputError("", "--avoid", "must be off, reactive or full");
    }
    if (o->distance != "analytic" && o->distance != "sensor")
      throw InputError("", "--distance", "must be analytic or sensor");
    avoid_options.body.distance = o->distance;
    // The chair and seat are obstacles; their planted supports are allowed touches (collision_filter.hpp).
    avoid_options.walk.seed = o->seed;
    if (!(o->fps > 0) || o->fps > 1000) throw InputError("", "--fps", "must be in (0, 1000]");
    if (o->ik != "default" && o->ik != "regularized") throw InputError("", "--ik", "must be default or regularized");
    if (o->landing != "timed" && o->landing != "measured")
      throw InputError("", "--landing", "must be timed or measured");
    if (!std::isfinite(o->speed_limit) || o->speed_limit < 0)
      throw InputError("", "--speed-limit", "must be a speed in m/s >= 0 (0 = off)");
    if (o->speed_limit > 0 && avoid_options.mode == AvoidMode::Off)
      throw InputError("", "--speed-limit", "limits the collision filter: add --avoid reactive or full");
    if (!std::isfinite(o->ik_speed_limit) || o->ik_speed_limit < 0)
      throw InputError("", "--ik-speed-limit", "must be a speed in m/s >= 0 (0 = off)");
    avoid_options.max_site_speed = o->speed_limit;
    const Figure figure = load_figure(cli::data_path(o->figure));
    BodyMap body = load_body_map(figure, cli::data_path(o->body));
    const PostureGraph graph = load_posture_graph(cli::data_path(o->graph));
    const std::size_t x = graph.resolve(o->from, "--from");
    const std::size_t y = graph.resolve(o->to, "--to");
    const TransitionMatrix matrix(graph);
    const std::vector<std::size_t> arcs = transit(matrix, x, y);
    Seat seat = seat_from_scene(o->scene.empty() ? "" : cli::data_path(o->scene));
    MotionLibrary library(figure, std::move(body), graph, seat, cli::data_dir());
    if (!o->reference_cache.empty()) library.set_reference_cache(o->reference_cache);
    std::optional<Scene> scene;
    if (!o->scene.empty()) scene = load_scene(cli::data_path(o->scene));
    const Eigen::VectorXd q_start = library.start_pose(x, scene ? scene->figure_root : std::nullopt);  // scene "figure"
    trajectory_format_from_path(o->out);  // reject a bad extension before the work

    TimelineOptions options;
    options.fps = o->fps;
    options.stepping.enabled = o->stepping;
    options.ik = o->ik == "regularized" ? TimelineOptions::regularized_ik() : TimelineOptions::default_ik();
    options.landing.measured = o->landing == "measured";
    options.max_site_speed = o->ik_speed_limit;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<ArcReport> reports;
    Trajectory traj;
    if (arcs.empty()) {
      traj.figure = figure.source;
      traj.dof_names = figure.dof_names();
      traj.fps = o->fps;
      TrajectoryFrame f;
      f.q = q_start;
      traj.frames.push_back(f);
    } else {
      // With a scene, frames always record their clearance: with --avoid off the filter only
      // measures (so a viewer can show what penetrates), otherwise it avoids.
      std::unique_ptr<CollisionFilter> avoid;
      if (scene || avoid_options.mode != AvoidMode::Off)
        avoid = std::make_unique<CollisionFilter>(figure, scene ? &*scene : nullptr, avoid_options);
      // A posture collision kept the last arc from meeting is continued toward as far as the
      // filter's checks allow (goal_continuation.hpp); the first frame records the start's clearance.
      TransitRun run = run_arcs_avoiding(library, arcs, q_start, options, avoid.get());
      traj = std::move(run.trajectory);
      reports = std::move(run.reports);
      const std::optional<GoalContinuationResult>& end_stage = run.end_stage;
      if (avoid && !cli::global_options().quiet) {
        const AvoidanceStats& s = avoid->stats();
        // Over the written frames (the end stage's too); a pose is free down to -tolerance, so the
        // frames measuring below 0 are counted apart from those deeper (issue 5's "penetrates").
        const ClearanceSummary& c = *run.clearance;
        const double avoid_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cout << "avoidance " << o->avoid << " (" << o->distance << "): " << traj.frames.size() << " frames, "
                  << s.frames_corrected << " corrected, min clearance " << c.min_clearance * 100 << " cm ("
                  << (c.pair.empty() ? "nothing within 5 cm" : c.pair + ", frame " + std::to_string(c.frame)) << "; "
                  << c.frames_below_zero << " frames below 0, " << c.frames_beyond_tolerance << " deeper than the "
                  << c.tolerance * 100 << " cm penetration tolerance), escapes: " << s.random_walks
                  << " random walks, " << s.searches << " searches (" << s.cells_searched << " cells searched), "
                  << s.goal_escapes << " motion goals escaped (" << s.goal_escapes_succeeded << " reached, their path followed for "
                  << s.frames_following << " frames), " << s.frames_goal_held << " frames with a goal held back by collision, "
                  << s.answers_swept << " corrected answers whose motion hit something corrected again ("
                  << s.answers_cut_back << " cut back to its last free pose), ";
        if (avoid_options.max_site_speed > 0)
          std::cout << s.frames_held_back << " frames held back by the speed limit of " << avoid_options.max_site_speed
                    << " m/s (" << s.frames_held_waiting << " waiting; the largest site step wanted "
                    << s.largest_step_wanted * 100 << " cm; " << s.frames_limit_yielded
                    << " faster frames left to new supports), ";
        std::cout << s.frames_colliding << " frames still colliding, "
                  << avoid_seconds << " s\n";
        for (const GoalEscapeRecord& g : s.goal_escape_log)
          std::cout << "  goal escape at frame " << g.frame << ": '" << g.goal << "' aimed at "
                    << (g.final_target ? "its motion's end" : "the frame's target") << ", "
                    << (g.success ? "reached" : "not reached") << " by the " << g.which << " (" << g.cells_checked
                    << " cells, " << g.checks << " checks), " << g.start_error * 100 << " -> " << g.goal_error * 100
                    << " cm from the target, path " << g.path_poses << " poses\n";
        if (end_stage)
          std::cout << "continued toward " << graph.postures()[y].name << ": " << end_stage->frames_added
                    << " frames added (continuation " << end_stage->variant + 1 << " of " << end_stage->variants_run << ", "
                    << end_stage->steps << " solved, stopped: " << end_stage->stop << "), "
                    << end_stage->before.angle_error << " -> " << end_stage->after.angle_error << " rad from its orientation, "
                    << end_stage->before.pelvis_error * 100 << " -> " << end_stage->after.pelvis_error * 100
                    << " cm from its pelvis height, min clearance " << end_stage->min_clearance * 100 << " cm\n";
        const AvoidanceTimes& w = s.times;
        std::cout << "avoidance time: " << w.total() << " s in the filter (checks " << w.checks << ", motion checks "
                  << w.motion_checks << " (" << s.motion_evaluations << " samples), descent " << w.descent
                  << ", re-solve " << w.resolve << ", walks " << w.walks << ", searches " << w.searches
                  << ", answer sweeps " << w.sweeps << " (" << s.sweep_evaluations << " samples), cut-backs "
                  << w.cut_backs << ", goal escapes " << w.goal_escapes << ", following " << w.following << ", held back "
                  << w.held_back << "), "
                  << s.evaluations << " collision checks, " << s.iterations << " iterations, " << s.resolves
                  << " re-solves (" << s.resolve_iterations << " IK iterations), " << s.frames_repeated
                  << " frames repeating the frame before (answer reused, nothing measured)\n";
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    traj.scene = o->scene;
    write_trajectory(traj, figure, o->out);

    if (!cli::global_options().quiet) {
      int unbalanced = 0;
      for (const auto& f : traj.frames) unbalanced += f.balanced ? 0 : 1;
      std::cout << graph.postures()[x].name << " -> " << graph.postures()[y].name << ": arcs";
      for (std::size_t a : arcs) std::cout << " " << graph.arcs()[a].letter;
      std::cout << ", " << traj.frames.size() << " frames at " << o->fps << " fps ("
                << (traj.frames.empty() ? 0.0 : traj.frames.back().t) << " s), " << unbalanced
                << " frames with the COM outside the support, computed in " << seconds << " s\n";
      for (const ArcReport& r : reports)
        std::cout << "  arc " << r.arc << ": ends " << r.check.contact_error * 100 << " cm from its contacts, "
                  << r.check.pelvis_error * 100 << " cm from its pelvis height, " << r.check.angle_error
                  << " rad from its orientation" << (r.check.ok() ? "" : "  (goal not met)")
                  << (o->stepping ? ", " + std::to_string(r.steps) + " automatic steps" : std::string()) << "\n";
      std::cout << "seat: " << seat.source << "; wrote " << o->out << "\n";
      if (!traj.goal_reached) std::cout << "goal not reached: " << traj.note << "\n";
    }
    return traj.goal_reached ? int(cli::kOk) : int(cli::kGoalNotReached);
  };
}

posture::cli::CommandRegistrar reg{
    "transit",
    "Move the figure from one posture to another along the shortest path of the posture graph and write the frames.\n"
    "Example: posture transit --from Stand --to Squat --out stand_to_squat.json",
    setup_transit};

}  // namespace
