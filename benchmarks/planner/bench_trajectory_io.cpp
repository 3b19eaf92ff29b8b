// Export speed: a 10 s motion (300 frames) of the shipped 102-DOF figure to BVH, CSV and JSON text,
// the JSON parsed and validated back, and BVH and CSV text read back into the figure's DOFs.
#include <benchmark/benchmark.h>

#include <cmath>

#include "posture/bvh_import.hpp"
#include "posture/csv_import.hpp"
#include "posture/figure.hpp"
#include "posture/trajectory_io.hpp"

namespace {

const posture::Figure& human() {
  static const posture::Figure f = posture::load_figure(std::string(POSTURE_DATA_DIR) + "/figures/human.json");
  return f;
}

posture::Trajectory motion(int frames) {
  const auto& fig = human();
  posture::Trajectory tr;
  tr.figure = fig.source;
  tr.dof_names = fig.dof_names();
  for (int f = 0; f < frames; ++f) {
    posture::TrajectoryFrame fr;
    fr.t = f / 30.0;
    fr.q = fig.neutral();
    for (int i = 6; i < fig.dof_count(); ++i)
      fr.q[i] = 0.5 * (fig.q_min()[i] + fig.q_max()[i]) + 0.4 * (fig.q_max()[i] - fig.q_min()[i]) * std::sin(0.1 * f + i);
    tr.frames.push_back(fr);
  }
  return tr;
}

void BM_Bvh300Frames(benchmark::State& state) {
  const auto tr = motion(300);
  for (auto _ : state) benchmark::DoNotOptimize(posture::trajectory_bvh(tr, human()));
  state.SetItemsProcessed(state.iterations() * 300);
}
BENCHMARK(BM_Bvh300Frames)->Unit(benchmark::kMillisecond);

void BM_Csv300Frames(benchmark::State& state) {
  const auto tr = motion(300);
  for (auto _ : state) benchmark::DoNotOptimize(posture::trajectory_csv(tr, human()));
  state.SetItemsProcessed(state.iterations() * 300);
}
BENCHMARK(BM_Csv300Frames)->Unit(benchmark::kMillisecond);

void BM_JsonRoundTrip300Frames(benchmark::State& state) {
  const auto tr = motion(300);
  for (auto _ : state) {
    const auto j = posture::trajectory_to_json(tr);
    benchmark::DoNotOptimize(posture::trajectory_from_json(nlohmann::json::parse(j.dump()), "bench.json"));
  }
  state.SetItemsProcessed(state.iterations() * 300);
}
BENCHMARK(BM_JsonRoundTrip300Frames)->Unit(benchmark::kMillisecond);

void BM_BvhRead300Frames(benchmark::State& state) {
  const std::string text = posture::trajectory_bvh(motion(300), human());
  for (auto _ : state) benchmark::DoNotOptimize(posture::trajectory_from_bvh(text, human(), "bench.bvh"));
  state.SetItemsProcessed(state.iterations() * 300);
}
BENCHMARK(BM_BvhRead300Frames)->Unit(benchmark::kMillisecond);

void BM_CsvRead300Frames(benchmark::State& state) {
  const std::string text = posture::trajectory_csv(motion(300), human());
  for (auto _ : state) benchmark::DoNotOptimize(posture::trajectory_from_csv(text, human(), "bench.csv"));
  state.SetItemsProcessed(state.iterations() * 300);
}
BENCHMARK(BM_CsvRead300Frames)->Unit(benchmark::kMillisecond);

}  // namespace
