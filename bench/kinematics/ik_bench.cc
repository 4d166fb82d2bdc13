// One IK solve of the front right leg (target: under 20 us).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "legi/kinematics/leg_chain.h"

namespace {

using legi::kinematics::IkResult;
using legi::kinematics::LegChain;
using legi::kinematics::LegVector;
using legi::kinematics::RobotKinematics;

const RobotKinematics& Weaver() {
  static const RobotKinematics kin =
      RobotKinematics::FromUrdf(std::string(LEGI_SOURCE_DIR) + "/models/weaver/weaver.urdf");
  return kin;
}

// AR at stance (models/weaver/weaver.xml keyframe "stance")
LegVector Stance() {
  return (LegVector() << 0, -0.636508, 0.778886, -1.99955, -0.350128).finished();
}

struct Target {
  Eigen::Vector3d position, direction;
};

// targets the way a trajectory asks for them: near the previous tip (one 100 Hz step) ...
std::vector<Target> TrackingTargets(const LegChain& chain) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 0.003);  // metre
  std::vector<Target> t;
  Eigen::Isometry3d tip = chain.TipPose(Stance());
  for (int k = 0; k < 256; ++k) {
    t.push_back({tip.translation() + Eigen::Vector3d(n(rng), n(rng), n(rng)),
                 -Eigen::Vector3d::UnitZ()});
  }
  return t;
}

// ... and anywhere in the workspace (random configurations through FK)
std::vector<Target> WorkspaceTargets(const LegChain& chain) {
  std::mt19937 rng(2);
  std::vector<Target> t;
  for (int k = 0; k < 256; ++k) {
    LegVector q;
    for (int i = 0; i < legi::kinematics::kLegJoints; ++i) {
      q[i] = std::uniform_real_distribution<double>(chain.joints()[i].lower,
                                                    chain.joints()[i].upper)(rng);
    }
    Eigen::Isometry3d tip = chain.TipPose(q);
    t.push_back({tip.translation(), tip.linear().col(0)});
  }
  return t;
}

void Run(benchmark::State& state, const std::vector<Target>& targets, bool with_direction) {
  const LegChain& chain = Weaver().leg(0);
  size_t k = 0;
  double iterations = 0, solves = 0;
  for (auto _ : state) {
    const Target& t = targets[k++ % targets.size()];
    IkResult r = legi::kinematics::SolveIk(chain, t.position,
                                           with_direction ? &t.direction : nullptr, Stance());
    benchmark::DoNotOptimize(r);
    iterations += r.iterations;
    solves += 1;
  }
  state.counters["iterations"] = iterations / solves;
}

void BM_IkTrackingStep(benchmark::State& state) {
  static const std::vector<Target> t = TrackingTargets(Weaver().leg(0));
  Run(state, t, true);
}

void BM_IkTrackingStepPositionOnly(benchmark::State& state) {
  static const std::vector<Target> t = TrackingTargets(Weaver().leg(0));
  Run(state, t, false);
}

void BM_IkWorkspaceFromStance(benchmark::State& state) {
  static const std::vector<Target> t = WorkspaceTargets(Weaver().leg(0));
  Run(state, t, true);
}

void BM_IkWorkspaceFromStancePositionOnly(benchmark::State& state) {
  static const std::vector<Target> t = WorkspaceTargets(Weaver().leg(0));
  Run(state, t, false);
}

}  // namespace

BENCHMARK(BM_IkTrackingStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkTrackingStepPositionOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkWorkspaceFromStance)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkWorkspaceFromStancePositionOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
