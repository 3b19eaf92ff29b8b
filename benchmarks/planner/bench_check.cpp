// One collision check (BodyProximity::evaluate) of the shipped figure, the fast path against the
// straightforward one (ProximityOptions::full_recompute), on seeded random poses:
//   trap:  the trap scene (data/scenes/trap_box.json), the escape suite's 4 moving DOFs (right
//          shoulder flex/abduct/rotate, elbow flex), the rest of the body frozen as obstacles;
//   whole: the whole figure in the same scene, every DOF moving (as the collision filter checks),
//          arms, spine and neck perturbed about the standing pose.
// Counters: narrow-phase calls per check (the same for both paths).
#include <benchmark/benchmark.h>

#include <random>

#include "posture/avoidance_model.hpp"

using namespace posture;

namespace {

struct CheckCase {
  Figure figure = load_figure(POSTURE_DATA_DIR "/figures/human.json");
  Scene scene;
  std::vector<int> dofs;  // empty: the whole figure moves
  std::vector<Eigen::VectorXd> poses;
};

CheckCase make_case(bool trap) {
  CheckCase c;
  c.scene = load_scene(POSTURE_DATA_DIR "/scenes/trap_box.json");
  const Figure& f = c.figure;
  std::mt19937_64 rng(trap ? 7 : 8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (trap)
    for (const char* n : {"right_shoulder_flex", "right_shoulder_abduct", "right_shoulder_rotate", "right_elbow_flex"})
      c.dofs.push_back(f.dof_id(n));
  for (int k = 0; k < 512; ++k) {
    Eigen::VectorXd q = f.neutral();
    if (trap) {
      for (int d : c.dofs) q[d] = f.q_min()[d] + u(rng) * (f.q_max()[d] - f.q_min()[d]);
    } else {
      for (const char* n : {"left_shoulder_flex", "left_shoulder_abduct", "left_elbow_flex", "right_shoulder_flex",
                            "right_shoulder_abduct", "right_elbow_flex", "lumbar_lower_flex", "neck_flex"})
        if (f.dof_index(n) >= 0) q[f.dof_id(n)] += 0.6 * (u(rng) - 0.5);
      q = f.clamp(q);
    }
    c.poses.push_back(q);
  }
  return c;
}

void BM_Check(benchmark::State& state) {
  static const CheckCase trap = make_case(true), whole = make_case(false);
  const CheckCase& c = state.range(0) ? trap : whole;
  BodyProximityOptions o;
  o.proximity.full_recompute = state.range(1) != 0;
  o.moving_dofs = c.dofs;
  const std::vector<bool> moving = moving_segments(c.figure, c.dofs);
  const Eigen::VectorXd q0 = c.figure.neutral();
  BodyProximity body(c.figure, &c.scene, o, c.dofs.empty() ? nullptr : &moving, c.dofs.empty() ? nullptr : &q0);
  std::size_t k = 0, calls = 0, checks = 0;
  for (auto _ : state) {
    const BodyEvaluation e = body.evaluate(c.poses[k]);
    benchmark::DoNotOptimize(e.clearance);
    calls += body.report().narrow_phase_calls;
    ++checks;
    k = (k + 1) % c.poses.size();
  }
  state.counters["narrow_calls"] = double(calls) / double(checks);
  state.SetLabel(std::string(state.range(0) ? "trap, 4 DOFs" : "trap, whole figure") +
                 (state.range(1) ? ", full recompute" : ", fast"));
}
BENCHMARK(BM_Check)->ArgsProduct({{1, 0}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace
