// The obstacle identification pipeline against the same stages written the obvious way with PCL
// (ReferenceDetectObstacle), on the same frames in the same run, per stage, on one core.
//
// Frames: "rendered_object2": the frame, an 848 x 480 depth frame of
// scenarios/paper/object2_carpet.yaml rendered by the simulated D435 (legi::sensor::DepthCamera,
// OSMesa) with its noise model on (flying pixels, dead band, minimum depth, axial noise; trial 0,
// fixed seed); "raycast_object2": an 848 x 480 depth frame ray-cast through the D435 intrinsics
// (fovy 58 deg) from Weaver's d435 pose of the paper's Object 2 (300 x 224 x 115 mm at
// (0.36, -0.03)) on the floor; "real_milk_pcd": the real 640 x 480 capture
// tests/data/real/milk_cartoon_all_small_clorox.pcd, cloud path, camera pose from its floor.
#include <benchmark/benchmark.h>
#include <sched.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "legi/perception/obstacle_detector.h"
#include "legi/perception/perceive.h"
#include "legi/perception/synthetic_scene.h"
#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "legi/sensor/depth_camera.h"

namespace legi::perception {
namespace {

struct Frame {
  std::string name;
  std::string what;
  bool is_depth = true;
  DepthImage depth;
  Cloud cloud;
  Eigen::Isometry3d body_from_optical = Eigen::Isometry3d::Identity();
  PerceptionParams params;
};

struct Tally {
  std::map<std::string, double> stage_ms;  // summed over runs
  std::vector<std::string> order;
  double wall_ms = 0;
  double cpu_ms = 0;  // this thread's CPU time: what the run cost when the machine is shared
  int runs = 0;
  Detection last;

  void Add(const Detection& d, double ms, double cpu) {
    cpu_ms += cpu;
    for (const Stage& s : d.stages) {
      if (!stage_ms.count(s.name)) order.push_back(s.name);
      stage_ms[s.name] += s.ms;
    }
    wall_ms += ms;
    ++runs;
    last = d;
  }
};

std::vector<Frame>& Frames() {
  static std::vector<Frame> frames = [] {
    std::vector<Frame> f(3);

    // Object 2 on carpet rendered by the simulated D435, noise on, trial 0's seed
    f[0].name = "rendered_object2";
    f[0].what = "rendered 848x480 D435 frame, noise on";
    {
      scenario::Scenario s = scenario::LoadScenario(std::string(LEGI_SOURCE_DIR) +
                                                    "/scenarios/paper/object2_carpet.yaml");
      Rng rng(s.seed);
      sim::WorldSpec world = sim::BuildWorld(s, sim::ModelFiles::Default(), rng);
      sim::Simulation sim(world, scenario::LoadServoConfig(sim::ModelFiles::Default().servos));
      mj_forward(sim.model(), sim.mutable_data());
      sensor::DepthCamera camera(sim, scenario::CameraParams{}, s.seed);
      f[0].depth = camera.Capture(sim.model(), sim.mutable_data());
    }

    // ray-cast Object 2 seen by Weaver's D435
    f[1].name = "raycast_object2";
    f[1].what = "ray-cast 848x480 depth frame, synthetic geometry";
    SyntheticScene scene;
    scene.boxes.push_back(BoxOnFloor(0.36, -0.03, 0.224, 0.300, 0.115, 0, scene.floor_z_m));
    f[1].depth = RayCast(scene, PinholeIntrinsics(848, 480, 58), WeaverBodyFromOptical());

    // the real capture, camera 0.467 m above its floor pitched 34.9 deg down (tests/data/real)
    f[2].name = "real_milk_pcd";
    f[2].what = "real 640x480 .pcd cloud";
    f[2].is_depth = false;
    f[2].cloud = LoadPcd(std::string(LEGI_SOURCE_DIR) +
                         "/tests/data/real/milk_cartoon_all_small_clorox.pcd");
    f[2].body_from_optical = BodyFromOptical(ParseCameraPose("0 0 0.467 -0.35 34.9 0"));
    f[2].params.workspace = ParseWorkspace("0.4 0.9 -0.45 0.45 -0.1 0.4");
    return f;
  }();
  return frames;
}

std::map<std::string, Tally>& Tallies() {
  static std::map<std::string, Tally> t;
  return t;
}

double ThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

// one detection of the frame by ours or by the reference
Detection RunLegi(ObstacleDetector& detector, const Frame& f) {
  return f.is_depth ? detector.Detect(f.depth) : detector.Detect(f.cloud, f.body_from_optical);
}

Detection RunReference(const Frame& f) {
  return f.is_depth ? ReferenceDetectObstacle(f.depth, f.params)
                    : ReferenceDetectObstacle(f.cloud, f.body_from_optical, f.params);
}

// runs `run` once, adding its wall and this thread's CPU time (ms) to *wall_ms and *cpu_ms
template <typename Run>
Detection Timed(Run&& run, double* wall_ms, double* cpu_ms) {
  double c0 = ThreadCpuMs();
  auto t0 = std::chrono::steady_clock::now();
  Detection d = run();
  *wall_ms +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  *cpu_ms += ThreadCpuMs() - c0;
  benchmark::DoNotOptimize(d.key_points_m);
  return d;
}

// variant: 0 legi, 1 legi with every other pixel (pixel_stride 2), 2 reference, 3 legi without the
// depth-edge filter and the fringe rejection (what they cost)
void BM_Pipeline(benchmark::State& state, int frame, int variant) {
  const Frame& f = Frames()[frame];
  bool reference = variant == 2;
  PerceptionParams params = f.params;
  if (variant == 1) params.pixel_stride = 2;
  if (variant == 3) {
    params.edge_filter = false;
    params.cluster_fringe_fraction = 0;
  }
  ObstacleDetector detector(params);
  const char* names[4] = {"/legi", "/legi_stride2", "/reference", "/legi_unfiltered"};
  Tally& tally = Tallies()[f.name + names[variant]];
  for (auto _ : state) {
    double ms = 0, cpu = 0;
    Detection d = Timed([&] { return reference ? RunReference(f) : RunLegi(detector, f); }, &ms,
                        &cpu);
    if (!d.detected) state.SkipWithError(("not detected: " + d.failure).c_str());
    tally.Add(d, ms, cpu);
  }
  for (const auto& [name, ms] : tally.stage_ms) state.counters[name + "_ms"] = ms / tally.runs;
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                            benchmark::Counter::kIsRate);
}

// Ours and the reference one after the other in each iteration: a ratio that machine-speed drift
// between benchmarks (a shared or throttled machine) does not bias
struct Paired {
  double legi_cpu_ms = 0, ref_cpu_ms = 0, legi_wall_ms = 0, ref_wall_ms = 0;
  int runs = 0;
};

std::map<std::string, Paired>& PairedTallies() {
  static std::map<std::string, Paired> t;
  return t;
}

void BM_Paired(benchmark::State& state, int frame) {
  const Frame& f = Frames()[frame];
  ObstacleDetector detector(f.params);
  Paired& tally = PairedTallies()[f.name];
  for (auto _ : state) {
    bool ok = Timed([&] { return RunLegi(detector, f); }, &tally.legi_wall_ms, &tally.legi_cpu_ms)
                  .detected;
    ok &= Timed([&] { return RunReference(f); }, &tally.ref_wall_ms, &tally.ref_cpu_ms).detected;
    if (!ok) state.SkipWithError("not detected");
    ++tally.runs;
  }
  state.counters["legi_cpu_ms"] = tally.legi_cpu_ms / tally.runs;
  state.counters["reference_cpu_ms"] = tally.ref_cpu_ms / tally.runs;
  state.counters["speedup_cpu"] = tally.ref_cpu_ms / tally.legi_cpu_ms;
  state.counters["speedup_wall"] = tally.ref_wall_ms / tally.legi_wall_ms;
}

void Summary() {
  for (const Frame& f : Frames()) {
    auto legi = Tallies().find(f.name + "/legi");
    auto ref = Tallies().find(f.name + "/reference");
    if (legi == Tallies().end() || ref == Tallies().end()) continue;
    const Tally& a = legi->second;
    const Tally& b = ref->second;
    std::printf("\n%s (%s): per stage, mean ms (legi | reference | ratio)\n", f.name.c_str(),
                f.what.c_str());
    for (const std::string& s : b.order) {
      double ma = a.stage_ms.count(s) ? a.stage_ms.at(s) / a.runs : 0;
      double mb = b.stage_ms.at(s) / b.runs;
      std::printf("  %-20s %9.3f | %9.3f | %7.1fx\n", s.c_str(), ma, mb, ma > 0 ? mb / ma : 0);
    }
    auto line = [&](const char* what, const Tally& x) {
      double wall = x.wall_ms / x.runs, cpu = x.cpu_ms / x.runs;
      double kp = 0;
      for (int k = 0; k < kNumKeyPoints; ++k) {
        kp = std::max(kp, (x.last.key_points_m[k] - b.last.key_points_m[k]).norm());
      }
      std::printf("  %-13s wall %8.3f ms (%6.1f Hz, %5.1fx)  cpu %8.3f ms (%6.1f Hz, %5.1fx)"
                  "  key points vs reference <= %.2f mm\n",
                  what, wall, 1000 / wall, (b.wall_ms / b.runs) / wall, cpu, 1000 / cpu,
                  (b.cpu_ms / b.runs) / cpu, kp * 1000);
    };
    std::printf("  whole frame, one core:\n");
    line("legi", a);
    auto s2 = Tallies().find(f.name + "/legi_stride2");
    if (s2 != Tallies().end()) line("legi stride 2", s2->second);
    auto raw = Tallies().find(f.name + "/legi_unfiltered");
    if (raw != Tallies().end()) line("legi no filter", raw->second);
    line("reference", b);
    auto paired = PairedTallies().find(f.name);
    if (paired != PairedTallies().end() && paired->second.runs > 0) {
      const Paired& q = paired->second;
      std::printf("  alternating in the same iterations (%d pairs): legi %.3f ms, reference %.3f ms"
                  " cpu: %.1fx cpu, %.1fx wall\n",
                  q.runs, q.legi_cpu_ms / q.runs, q.ref_cpu_ms / q.runs,
                  q.ref_cpu_ms / q.legi_cpu_ms, q.ref_wall_ms / q.legi_wall_ms);
    }
  }
}

}  // namespace
}  // namespace legi::perception

int main(int argc, char** argv) {
  using namespace legi::perception;

  // one core, as the target says
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(0, &one);
  bool pinned = sched_setaffinity(0, sizeof(one), &one) == 0;
  std::printf("perception_bench: %s\n", pinned ? "pinned to CPU 0" : "not pinned (affinity failed)");

  for (int f = 0; f < static_cast<int>(Frames().size()); ++f) {
    for (int variant : {0, 1, 2, 3}) {
      const char* names[4] = {"Legi/", "LegiStride2/", "Reference/", "LegiUnfiltered/"};
      std::string name = names[variant] + Frames()[f].name;
      benchmark::RegisterBenchmark(name.c_str(), BM_Pipeline, f, variant)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  for (int f = 0; f < static_cast<int>(Frames().size()); ++f) {
    benchmark::RegisterBenchmark(("Paired/" + Frames()[f].name).c_str(), BM_Paired, f)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  Summary();
  return 0;
}
