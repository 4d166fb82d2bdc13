// One IK solve of the front right leg (target: under 20 us).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "ik_seed.h"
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

// how often a solve still needs the restart seeds: the stance seed's try, then the analytic
// guess's try (what SolveIk does before its restarts), on the workspace targets
void RestartCounts(const char* what, const std::vector<Target>& targets, bool with_direction) {
  const LegChain& chain = Weaver().leg(0);
  int seed_ok = 0, guess_ok = 0, guess_alone_ok = 0, restarts = 0, converged = 0;
  for (const Target& t : targets) {
    const Eigen::Vector3d* d = with_direction ? &t.direction : nullptr;
    Eigen::Vector3d dir = t.direction.normalized();
    const Eigen::Vector3d* dn = with_direction ? &dir : nullptr;
    LegVector guess;
    bool have = legi::kinematics::internal::AnalyticIkSeed(chain, t.position, dn, &guess);
    bool g = have && legi::kinematics::internal::SolveIkFrom(chain, t.position, dn, guess,
                                                            legi::kinematics::IkOptions())
                         .converged;
    bool s = legi::kinematics::internal::SolveIkFrom(chain, t.position, dn, Stance(),
                                                    legi::kinematics::IkOptions())
                 .converged;
    seed_ok += s;
    guess_alone_ok += g;
    guess_ok += !s && g;
    restarts += !s && !g;
    converged += legi::kinematics::SolveIk(chain, t.position, d, Stance()).converged;
  }
  std::printf("%-34s %zu targets: stance seed converges %d, analytic guess alone %d; "
              "guess rescues %d, restarts still needed %d (%.1f%%); SolveIk converged %d\n",
              what, targets.size(), seed_ok, guess_alone_ok, guess_ok, restarts,
              100.0 * restarts / targets.size(), converged);
}

}  // namespace

int main(int argc, char** argv) {
  RestartCounts("workspace, with direction", WorkspaceTargets(Weaver().leg(0)), true);
  RestartCounts("workspace, position only", WorkspaceTargets(Weaver().leg(0)), false);
  RestartCounts("tracking, with direction", TrackingTargets(Weaver().leg(0)), true);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

BENCHMARK(BM_IkTrackingStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkTrackingStepPositionOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkWorkspaceFromStance)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkWorkspaceFromStancePositionOnly)->Unit(benchmark::kMicrosecond);
