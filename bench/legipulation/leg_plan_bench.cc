// One full leg plan as the controller makes it at the start of a motion (issue 4's target: under
// 1 ms per full leg sequence): the behaviour's control points from the paper's Object 2 key
// points, each brought within the leg's reach (kinematics::NearestReachable, as
// control::ManipulationController does), then the fitted and timed Bezier sequence. Beside it,
// the same plan with every point taken as reachable (the curves and timing alone), in the same
// run.
#include <benchmark/benchmark.h>

#include "legi/kinematics/leg_chain.h"
#include "legi/legipulation/sequence.h"
#include "legi/scenario/behaviour_spec.h"

namespace {

using namespace legi;

struct Setup {
  kinematics::RobotKinematics kin =
      kinematics::RobotKinematics::FromUrdf(LEGI_SOURCE_DIR "/models/weaver/weaver.urdf");
  scenario::BehaviourSpec push =
      scenario::LoadBehaviours(LEGI_SOURCE_DIR "/models/behaviours.yaml").at("push_aside");
  legipulation::ObstacleView box;
  trajectory::MotionLimits limits{0.15, 1.0, 1.5, 6.0};  // control::ManipulationParams' defaults
  Eigen::Vector3d start{0.30, 0.29, -0.19};              // the AL tip at stance, about
  Setup() {
    // Object 2 (300 x 224 x 115 mm at (0.36, -0.03)), floor 0.2 m below the body: Figure 4's points
    const double x0 = 0.36 - 0.112, x1 = 0.36 + 0.112, y0 = -0.03 - 0.15, y1 = -0.03 + 0.15;
    const double g = -0.2, h = 0.115;
    box.ground_z_m = g;
    box.center_m = Eigen::Vector3d(0.36, -0.03, g + h / 2);
    box.key_points_m = {Eigen::Vector3d(x0, -0.03, g + h), Eigen::Vector3d(x0, -0.03, g + h / 2),
                        Eigen::Vector3d(0.36, y0, g + h / 2), Eigen::Vector3d(0.36, y1, g + h / 2),
                        Eigen::Vector3d(x1, y1, g + h / 2)};
  }
};

void BM_LegPlanWithReach(benchmark::State& state) {
  static Setup s;
  const int al = 5;
  const kinematics::LegChain& chain = s.kin.leg(al);
  auto reach = [&chain](const Eigen::Vector3d& p) {
    kinematics::ReachOptions options;
    options.limit_margin_rad = 0.06;
    options.tolerance_m = 1e-3;
    return kinematics::NearestReachable(chain, p, nullptr, options).point;
  };
  for (auto _ : state) {
    auto plan = legipulation::BuildLegPlan(s.push, al, s.box, s.start, s.limits, reach);
    benchmark::DoNotOptimize(plan.trajectory.duration());
  }
}

void BM_LegPlanCurvesOnly(benchmark::State& state) {
  static Setup s;
  auto as_is = [](const Eigen::Vector3d& p) { return p; };
  for (auto _ : state) {
    auto plan = legipulation::BuildLegPlan(s.push, 5, s.box, s.start, s.limits, as_is);
    benchmark::DoNotOptimize(plan.trajectory.duration());
  }
}

BENCHMARK(BM_LegPlanWithReach)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LegPlanCurvesOnly)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
