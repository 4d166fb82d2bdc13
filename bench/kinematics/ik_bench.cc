// One IK solve of the front right leg (target: under 20 us), with the closed-form solutions and,
// as the baseline in the same run, without them (the solver as it was).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <set>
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
    for (int i = 0; i < legi::kJointsPerLeg; ++i) {
      q[i] = std::uniform_real_distribution<double>(chain.joints()[i].lower,
                                                    chain.joints()[i].upper)(rng);
    }
    Eigen::Isometry3d tip = chain.TipPose(q);
    t.push_back({tip.translation(), tip.linear().col(0)});
  }
  return t;
}

// one SolveIk per iteration, over the targets in turn, from the stance; state.range(0): with the
// closed-form solutions (1) or the descents and restarts alone, the solver as it was (0)
void Run(benchmark::State& state, const std::vector<Target>& targets, bool with_direction) {
  const LegChain& chain = Weaver().leg(0);
  legi::kinematics::IkOptions options;
  options.analytic_seed = state.range(0) != 0;
  size_t k = 0;
  double iterations = 0, solves = 0;
  for (auto _ : state) {
    const Target& t = targets[k++ % targets.size()];
    IkResult r = legi::kinematics::SolveIk(chain, t.position,
                                           with_direction ? &t.direction : nullptr, Stance(),
                                           options);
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

// what the solves end with, with and without the closed-form solutions: how many converge, how
// many need no descent step at all (the seed or a closed-form solution was exact), how many
// run the restarts (no closed-form solution converged)
void Outcomes(const char* what, const std::vector<Target>& targets, bool with_direction) {
  const LegChain& chain = Weaver().leg(0);
  for (bool closed_form : {true, false}) {
    legi::kinematics::IkOptions options;
    options.analytic_seed = closed_form;
    int converged = 0, no_step = 0, iterations = 0;
    for (const Target& t : targets) {
      IkResult r = legi::kinematics::SolveIk(chain, t.position,
                                             with_direction ? &t.direction : nullptr, Stance(),
                                             options);
      converged += r.converged;
      no_step += r.iterations == 0;
      iterations += r.iterations;
    }
    std::printf("%-26s %-17s %zu targets: converged %d, without a descent step %d, "
                "%.1f iterations per solve\n",
                what, closed_form ? "closed form:" : "descents alone:", targets.size(), converged,
                no_step, double(iterations) / targets.size());
  }
}

// the console's table, then each benchmark's time with the closed form against without it
// (the median of the repetitions when there are several)
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      std::string name = r.run_name.str();
      Time t{r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
      if (r.run_type == Run::RT_Iteration && !medians_.count(name)) times_[name].push_back(t);
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        medians_.insert(name);
        times_[name] = {t};
      }
      if (std::find(order_.begin(), order_.end(), name) == order_.end()) order_.push_back(name);
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    const std::string with = "/closed_form:1", without = "/closed_form:0";
    for (const std::string& name : order_) {
      if (name.size() < with.size() || name.compare(name.size() - with.size(), with.size(), with))
        continue;
      std::string base = name.substr(0, name.size() - with.size());
      auto other = times_.find(base + without);
      if (other == times_.end()) continue;
      Time a = Median(times_[name]), b = Median(other->second);
      std::printf("%-38s closed form %8.2f us (CPU %8.2f), descents alone %8.2f us (CPU %8.2f): "
                  "%.1fx faster\n",
                  base.c_str(), a.real, a.cpu, b.real, b.cpu, b.cpu / a.cpu);
    }
  }

 private:
  struct Time {
    double real, cpu;  // microsecond per solve
  };
  static Time Median(std::vector<Time> v) {
    std::sort(v.begin(), v.end(), [](const Time& x, const Time& y) { return x.cpu < y.cpu; });
    return v[v.size() / 2];
  }
  std::map<std::string, std::vector<Time>> times_;
  std::set<std::string> medians_;  // names whose median the library reported
  std::vector<std::string> order_;
};

}  // namespace

int main(int argc, char** argv) {
  Outcomes("workspace, with direction", WorkspaceTargets(Weaver().leg(0)), true);
  Outcomes("workspace, position only", WorkspaceTargets(Weaver().leg(0)), false);
  Outcomes("tracking, with direction", TrackingTargets(Weaver().leg(0)), true);
  Outcomes("tracking, position only", TrackingTargets(Weaver().leg(0)), false);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

BENCHMARK(BM_IkTrackingStep)->ArgName("closed_form")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkTrackingStepPositionOnly)
    ->ArgName("closed_form")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkWorkspaceFromStance)
    ->ArgName("closed_form")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkWorkspaceFromStancePositionOnly)
    ->ArgName("closed_form")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
