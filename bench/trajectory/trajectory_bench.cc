// One full leg sequence (target: under 1 ms): a quadratic to the safe pose and a cubic through
// the object, fitted through their desired points and timed within the motion limits.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "legi/trajectory/trajectory.h"

namespace {

using legi::trajectory::Segment;
using legi::trajectory::Trajectory;

Eigen::Quaterniond Down() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
}

// metre, front right leg
const Eigen::Vector3d kStart(0.28, -0.30, -0.20);

std::vector<Segment> Sequence(const Eigen::Vector3d& key_point) {
  Segment to_safe;
  to_safe.order = 2;
  to_safe.end = Eigen::Vector3d(0.30, -0.22, -0.06);
  to_safe.desired_points = {Eigen::Vector3d(0.30, -0.28, -0.10)};
  to_safe.desired_t = {0.5};
  to_safe.end_orientation = Down();
  Segment push;
  push.order = 3;
  push.end = key_point + Eigen::Vector3d(-0.04, 0.36, 0.05);
  push.desired_points = {key_point, key_point + Eigen::Vector3d(0, 0.24, 0)};
  push.desired_t = {1.0 / 3, 2.0 / 3};
  push.end_orientation = Down();
  return {to_safe, push};
}

void BM_LegSequenceGeneration(benchmark::State& state) {
  const Eigen::Vector3d key_point(0.38, -0.24, -0.17);  // metre
  for (auto _ : state) {
    // the segments from the key point, then the fitted and timed trajectory
    Trajectory traj = Trajectory::Build(kStart, Down(), Sequence(key_point));
    benchmark::DoNotOptimize(traj.duration());
  }
}

void BM_TrajectorySample(benchmark::State& state) {
  const Eigen::Vector3d key_point(0.38, -0.24, -0.17);  // metre
  Trajectory traj = Trajectory::Build(kStart, Down(), Sequence(key_point));
  double t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(traj.Sample(t));
    t += 0.01;  // second: the 100 Hz controller
    if (t > traj.duration()) t = 0;
  }
}

}  // namespace

BENCHMARK(BM_LegSequenceGeneration)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrajectorySample)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
