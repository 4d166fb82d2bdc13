// Physics steps per second of the standing robot: the testbed's own stepping loop (servos in
// the loop, 100 Hz bus, no rendering) side by side with MuJoCo's testspeed sample on the same
// world model, in the same run. tools/bench_sim.sh prints the ratio.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "legi/sim/world.h"

namespace {

constexpr int kSteps = 20000;  // 20 s of simulated time at 1 ms

legi::sim::WorldSpec World() {
  legi::scenario::Scenario s =
      legi::scenario::LoadScenario(std::string(LEGI_SOURCE_DIR) + "/scenarios/paper/object2_carpet.yaml");
  legi::Rng rng(1);
  return legi::sim::BuildWorld(s, legi::sim::ModelFiles::Default(), rng);
}

// the testbed: ServoBank torques every step, a bus cycle every 10 steps
void BM_TestbedStandingStep(benchmark::State& state) {
  legi::sim::WorldSpec w = World();
  legi::sim::Simulation sim(w, legi::scenario::LoadServoConfig(legi::sim::ModelFiles::Default().servos));
  double contacts = 0;
  for (auto _ : state) {
    sim.Reset(1);
    for (int i = 0; i < kSteps; ++i) {
      if (i % 10 == 0) sim.servos().BusCycle();
      sim.Step();
      contacts += sim.data()->ncon;
    }
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(kSteps) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["contacts_per_step"] = contacts / (static_cast<double>(kSteps) * state.iterations());
}
BENCHMARK(BM_TestbedStandingStep)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// mujoco-testspeed on the same world XML (passive dynamics from the model's first keyframe is
// not what it does: it starts from qpos0, so the comparison is of the engine loop, not of the
// same trajectory; contacts per step are reported by both)
void BM_MujocoTestspeed(benchmark::State& state) {
  std::string path = "/tmp/legi_bench_world_" + std::to_string(::getpid()) + ".xml";
  std::ofstream(path) << World().xml;
  double rate = 0, contacts = 0;
  int runs = 0;
  for (auto _ : state) {
    std::string cmd = "mujoco-testspeed " + path + " " + std::to_string(kSteps) + " 1 0 2>&1";
    std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
    if (!p) {
      state.SkipWithError("cannot run mujoco-testspeed (Debian package libmujoco-samples)");
      break;
    }
    char line[512];
    while (fgets(line, sizeof(line), p.get())) {
      double v;
      if (std::sscanf(line, " Steps per second : %lf", &v) == 1) rate += v;
      if (std::sscanf(line, " Contacts per step : %lf", &v) == 1) contacts += v;
    }
    ++runs;
  }
  std::remove(path.c_str());
  if (runs && rate == 0) state.SkipWithError("mujoco-testspeed printed no rate");
  state.counters["steps_per_s"] = runs ? rate / runs : 0;
  state.counters["contacts_per_step"] = runs ? contacts / runs : 0;
}
BENCHMARK(BM_MujocoTestspeed)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
