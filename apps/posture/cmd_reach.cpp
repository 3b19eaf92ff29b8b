// `posture reach`: offline planning of one hard reach (paper Fig. 8) by the lazy C-space search:
// from the command line (--scene --figure --site --goal --dofs ...) or from a task file (--task).
#include <cstdio>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "posture/error.hpp"
#include "posture/figure.hpp"
#include "posture/reach.hpp"
#include "posture/scene.hpp"
#include "posture/trajectory_io.hpp"

namespace {

struct ReachOptions {
  std::string task, scene, figure = "figures/human.json", site, start, out, order, weights, distance;
  std::vector<double> goal;
  std::string dofs;
  int grid = 0;
  bool json = false;
};

std::function<int()> setup_reach(CLI::App& sub) {
  auto o = std::make_shared<ReachOptions>();
  sub.add_option("--task", o->task, "Reach task file (JSON, posture-reach-task); other options override it");
  sub.add_option("--scene", o->scene, "Scene file (JSON)");
  sub.add_option("--figure", o->figure, "Figure file (JSON)")->capture_default_str();
  sub.add_option("--site", o->site, "Site that must reach the goal, e.g. right_palm");
  sub.add_option("--goal", o->goal, "Goal point X Y Z (m, world)")->expected(3);
  sub.add_option("--dofs", o->dofs,
                 "Searched DOFs, comma-separated: name[:min:max[:preference]] (rad), e.g. "
                 "right_shoulder_flex:-0.3:1.8:1,right_elbow_flex:0:2.4:0.4");
  sub.add_option("--start", o->start, "Start pose file (default: the task's start, else neutral)");
  sub.add_option("--grid", o->grid, "Cells per DOF (default 10)");
  sub.add_option("--order", o->order, "Search order: greedy (the paper's: on from the cell just expanded), best-first (promising-index) or astar");
  sub.add_option("--weights", o->weights, "Promising-index weights f1,f2,f3 (comfort, closeness, free space), sum 1");
  sub.add_option("--distance", o->distance, "Collision measure: analytic or sensor");
  sub.add_option("--out", o->out, "Output trajectory (.json keeps the searched cells; .bvh, .csv)")->required();
  sub.add_flag("--json", o->json, "Print the summary as JSON");
  return [o]() {
    using posture::InputError;
    posture::ReachTask task;
    if (!o->task.empty()) {
      task = posture::load_reach_task(posture::cli::data_path(o->task));
    } else {
      if (o->scene.empty()) throw InputError("", "--scene", "give a scene file or --task FILE");
      if (o->site.empty()) throw InputError("", "--site", "give the site that must reach the goal, e.g. right_palm");
      if (o->goal.size() != 3) throw InputError("", "--goal", "give the goal as three numbers X Y Z (m)");
      if (o->dofs.empty()) throw InputError("", "--dofs", "give the DOFs to search, e.g. right_shoulder_flex,right_elbow_flex");
    }
    if (!o->scene.empty()) task.scene = o->scene;
    if (!o->task.empty() && o->figure != "figures/human.json") task.figure = o->figure;
    if (o->task.empty()) task.figure = o->figure;
    if (!o->site.empty()) task.site = o->site;
    if (o->goal.size() == 3) {
      task.goal = Eigen::Vector3d(o->goal[0], o->goal[1], o->goal[2]);
      if (!task.goal.allFinite()) throw InputError("", "--goal", "coordinates must be finite numbers");
    }
    if (!o->dofs.empty()) {
      task.dofs = posture::parse_reach_dofs(o->dofs);
      if (task.source.empty()) {
      }
    }
    if (o->grid != 0) {
      if (o->grid < 2 || o->grid > 1000) throw InputError("", "--grid", "must be between 2 and 1000 cells per DOF");
      task.grid = o->grid;
    }
    if (!o->order.empty()) {
      try {
        task.order = posture::parse_search_order(o->order);
      } catch (const std::invalid_argument&) {
        throw InputError("", "--order", "must be greedy, best-first or astar");
      }
    }
    if (!o->weights.empty()) {
      try {
        task.weights = posture::PromiseWeights::parse(o->weights);
      } catch (const std::invalid_argument& e) {
        throw InputError("", "--weights", e.what());
      }
    }
    if (!o->distance.empty()) {
      if (o->distance != "analytic" && o->distance != "sensor")
        throw InputError("", "--distance", "must be analytic or sensor");
      task.distance = o->distance;
    }
    posture::trajectory_format_from_path(o->out);  // bad extension: fail before any work

    const posture::Figure figure = posture::load_figure(posture::cli::data_path(task.figure));
    const posture::Scene scene = posture::load_scene(posture::cli::data_path(task.scene));
    Eigen::VectorXd pose = figure.neutral();
    if (!o->start.empty()) pose = posture::load_pose(figure, posture::cli::data_path(o->start));
    else if (!task.start_file.empty()) pose = posture::load_pose(figure, posture::cli::data_path(task.start_file));
    else if (!task.start.empty()) pose = posture::pose_from_json(figure, task.start, task.source);
    const Eigen::VectorXd q0 = posture::reach_start_pose(figure, &scene, pose);

    posture::ReachResult r = posture::plan_reach(figure, scene, task, q0);
    posture::write_trajectory(r.trajectory, figure, o->out);

    const auto& s = r.search;
    if (o->json) {
      nlohmann::json j = r.trajectory.extra;
      j.erase("cells");
      j["goal_reached"] = r.goal_reached;
      j["path_length"] = s.path.size();
      j["out"] = o->out;
      std::cout << j.dump(1) << "\n";
    } else if (!posture::cli::global_options().quiet) {
      double min_clear = 1e9;
      for (double c : s.path_clearance) min_clear = std::min(min_clear, c);
      std::printf("reach %s -> goal (%.3f, %.3f, %.3f): %s (%s)\n", task.site.c_str(), task.goal.x(), task.goal.y(),
                  task.goal.z(), r.goal_reached ? "reached" : "NOT reached", s.message.c_str());
      std::printf("  order %s, grid %d^%zu = %ld cells: visited %ld, checked %ld (+%ld steps checked), %.1f ms\n",
                  posture::to_string(task.order).c_str(), task.grid, task.dofs.size(), s.grid_cells, s.cells_visited,
                  s.cells_checked, s.edge_checks, s.seconds * 1e3);
      std::printf("  path %zu poses, final distance %.3f m, min clearance %.4f m -> %s\n", s.path.size(),
                  r.final_distance, min_clear, o->out.c_str());
    }
    return r.goal_reached ? static_cast<int>(posture::cli::kOk) : static_cast<int>(posture::cli::kGoalNotReached);
  };
}

posture::cli::CommandRegistrar reg{
    "reach",
    "Plan one hard reach offline (paper Fig. 8): a lazy greedy, best-first or A* search over a few DOFs' discretised "
    "C-space, collision-checking a cell only when reached; writes the path and the searched cells.\n"
    "Example: posture reach --task tasks/fig8_reach.json --out fig8.json",
    setup_reach};

}  // namespace
