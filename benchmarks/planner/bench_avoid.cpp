// Figs. 9-11 end to end with collision avoidance (Sit on Chair -> Stand under the low beam), and
// the Fig. 8 reach. Counters: frames per second of output motion (the end stage's frames
// included, as `posture transit` writes them), cells visited/checked.
#include <benchmark/benchmark.h>

#include "posture/collision_filter.hpp"
#include "posture/graph_file.hpp"
#include "posture/motion_library.hpp"
#include "posture/reach.hpp"
#include "posture/timeline.hpp"
#include "posture/transit_run.hpp"
#include "posture/transition_matrix.hpp"

using namespace posture;

static void BM_Figs9to11Transit(benchmark::State& state, AvoidMode mode) {
  const Figure figure = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  const PostureGraph graph = load_posture_graph(POSTURE_DATA_DIR "/graphs/paper.json");
  const std::string scene_path = POSTURE_DATA_DIR "/scenes/chair_low_beam.json";
  const Scene scene = load_scene(scene_path);
  MotionLibrary library(figure, load_body_map(figure, POSTURE_DATA_DIR "/postures/body.json"), graph,
                        seat_from_scene(scene_path), POSTURE_DATA_DIR);
  const TransitionMatrix matrix(graph);
  const std::size_t x = graph.resolve("Sit on Chair", "from"), y = graph.resolve("Stand", "to");
  const auto arcs = transit(matrix, x, y);
  AvoidanceOptions o;  // as `posture transit` runs it: the chair an obstacle, its supports allowed touches
  o.mode = mode;
  o.walk.seed = 3;
  const Eigen::VectorXd q0 = library.start_pose(x, scene.figure_root);
  std::size_t frames = 0;
  for (auto _ : state) {
    // Mode off only measures (as the CLI does with a scene), so both pay for the checks.
    CollisionFilter filter(figure, &scene, o);
    // As `posture transit` runs it: the posture the beam kept the last arc from is continued
    // toward (goal_continuation.hpp), and its frames count.
    const Trajectory t = run_arcs_avoiding(library, arcs, q0, {}, &filter).trajectory;
    frames += t.frames.size();
    benchmark::DoNotOptimize(t.frames.back().q.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Figs9to11Transit, off, AvoidMode::Off)->Unit(benchmark::kMillisecond);
// Descent only (no random walk, no search, no goal escape), the end stage as in full.
BENCHMARK_CAPTURE(BM_Figs9to11Transit, reactive, AvoidMode::Reactive)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Figs9to11Transit, full, AvoidMode::Full)->Unit(benchmark::kMillisecond);

static void BM_Fig8Reach(benchmark::State& state, SearchOrder order) {
  ReachTask task = load_reach_task(POSTURE_DATA_DIR "/tasks/fig8_reach.json");
  task.order = order;
  const Figure figure = load_figure(POSTURE_DATA_DIR "/" + task.figure);
  const Scene scene = load_scene(POSTURE_DATA_DIR "/" + task.scene);
  const Eigen::VectorXd q0 = reach_start_pose(figure, &scene, pose_from_json(figure, task.start, task.source));
  ReachResult r;
  for (auto _ : state) {
    r = plan_reach(figure, scene, task, q0);
    benchmark::DoNotOptimize(r.final_distance);
  }
  state.counters["cells_visited"] = double(r.search.cells_visited);
  state.counters["cells_checked"] = double(r.search.cells_checked);
  state.counters["reached"] = r.goal_reached ? 1 : 0;
}
BENCHMARK_CAPTURE(BM_Fig8Reach, best_first, SearchOrder::BestFirst)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fig8Reach, astar, SearchOrder::AStar)->Unit(benchmark::kMillisecond);
