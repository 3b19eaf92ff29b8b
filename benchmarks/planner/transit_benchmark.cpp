// The motion system without collision checks: Stand -> Prone (arcs a e k m o, the longest path of
// the paper's graph, 9 s of motion) at 30 frames per second, and one arc (Stand -> Squat), with the
// library's defaults (the regularised per-frame IK and measured landings since 2026-12-14 session
// 12); Stand -> Prone with the unregularised IK and timed landings (the defaults before); and
// Stand -> Prone with the IK's speed limit (TimelineOptions::max_site_speed).
// Reported counter: frames per second of computation (aim: >= 2000 on one core).
#include <benchmark/benchmark.h>

#include "posture/graph_file.hpp"
#include "posture/motion_library.hpp"
#include "posture/timeline.hpp"
#include "posture/transition_matrix.hpp"

namespace {

struct Setup {
  posture::Figure figure = posture::load_figure(POSTURE_DATA_DIR "/figures/human.json");
  posture::PostureGraph graph = posture::load_posture_graph(POSTURE_DATA_DIR "/graphs/paper.json");
  posture::MotionLibrary library{figure, posture::load_body_map(figure, POSTURE_DATA_DIR "/postures/body.json"), graph,
                                 posture::Seat{}, POSTURE_DATA_DIR};
};
Setup& setup() {
  static Setup s;
  return s;
}

void run(benchmark::State& state, const char* from, const char* to, bool old_defaults = false, double speed = 0.0) {
  auto& s = setup();
  const auto arcs = posture::transit(posture::TransitionMatrix(s.graph), s.graph.resolve(from, ""), s.graph.resolve(to, ""));
  const Eigen::VectorXd q0 = s.library.reference_pose(s.graph.resolve(from, ""));
  posture::TimelineOptions options;
  if (old_defaults) {
    options.ik = posture::TimelineOptions::default_ik();
    options.landing.measured = false;
  }
  options.max_site_speed = speed;
  std::size_t frames = 0;
  for (auto _ : state) {
    posture::Trajectory t = posture::run_arcs(s.library, arcs, q0, options);
    frames += t.frames.size();
    benchmark::DoNotOptimize(t.frames.back().q.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
}

void BM_TransitStandToProne30fps(benchmark::State& state) { run(state, "Stand", "Prone"); }
void BM_TransitStandToSquat30fps(benchmark::State& state) { run(state, "Stand", "Squat"); }
// The same with TimelineOptions::default_ik() (no regularisation) and landings by time.
void BM_TransitStandToProne30fpsDefaultIk(benchmark::State& state) { run(state, "Stand", "Prone", true); }
// The same as the first with the per-frame IK's trust region at a person's speed
// (TimelineOptions::max_site_speed = 1.8 m/s; off by default): the frames it holds back wait.
void BM_TransitStandToProne30fpsSpeedLimit(benchmark::State& state) { run(state, "Stand", "Prone", false, 1.8); }

}  // namespace

BENCHMARK(BM_TransitStandToProne30fps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TransitStandToSquat30fps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TransitStandToProne30fpsDefaultIk)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TransitStandToProne30fpsSpeedLimit)->Unit(benchmark::kMillisecond);
