// Depth render + readback of the d435 at 848 x 480 in the object2_carpet world: our settings
// (no multisampling, no shadows) against MuJoCo's default offscreen settings (4x multisampling,
// 4096 shadow map, the light casting shadows) of the same scene, in the same run. Prints the
// ratio at the end. Target (issue 3): at most 5 ms per frame for ours.
#include <benchmark/benchmark.h>
#include <tinyxml2.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "legi/sensor/d435_noise.h"
#include "legi/sensor/depth_camera.h"

namespace {

using legi::sensor::DepthRenderer;
using legi::sensor::RenderOptions;

std::string ScenarioPath() {
  return std::string(LEGI_SOURCE_DIR) + "/scenarios/paper/object2_carpet.yaml";
}

// the world's MJCF with MuJoCo's default offscreen settings instead of ours
std::string WithMujocoDefaults(const std::string& xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str()) != tinyxml2::XML_SUCCESS) throw std::runtime_error("bad world XML");
  tinyxml2::XMLElement* root = doc.RootElement();
  tinyxml2::XMLElement* visual = root->FirstChildElement("visual");
  tinyxml2::XMLElement* quality = visual->FirstChildElement("quality");
  // mujoco's defaults: offsamples 4, shadowsize 4096
  quality->SetAttribute("offsamples", 4);
  quality->SetAttribute("shadowsize", 4096);
  // every light casts shadows (mujoco's default castshadow="true")
  std::vector<tinyxml2::XMLElement*> stack = {root};
  while (!stack.empty()) {
    tinyxml2::XMLElement* e = stack.back();
    stack.pop_back();
    if (std::string(e->Name()) == "light") e->SetAttribute("castshadow", "true");
    for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) stack.push_back(c);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

// one compiled world per variant, its data at the stance keyframe, and a renderer
struct Variant {
  std::unique_ptr<mjModel, legi::sim::ModelDeleter> model;
  std::unique_ptr<mjData, legi::sim::DataDeleter> data;
  std::unique_ptr<DepthRenderer> renderer;
  std::vector<float> depth;
};

Variant& Get(const std::string& name) {
  static std::map<std::string, Variant> variants;
  auto it = variants.find(name);
  if (it != variants.end()) return it->second;
  auto s = legi::scenario::LoadScenario(ScenarioPath());
  legi::Rng rng(s.seed);
  auto w = legi::sim::BuildWorld(s, legi::sim::ModelFiles::Default(), rng);
  Variant v;
  const bool ours = name == "ours";
  v.model = legi::sim::CompileMjcf(ours ? w.xml : WithMujocoDefaults(w.xml));
  v.data.reset(mj_makeData(v.model.get()));
  int key = mj_name2id(v.model.get(), mjOBJ_KEY, "stance");
  mj_resetDataKeyframe(v.model.get(), v.data.get(), key);
  mj_forward(v.model.get(), v.data.get());
  int cam = mj_name2id(v.model.get(), mjOBJ_CAMERA, "d435");
  v.renderer = std::make_unique<DepthRenderer>(v.model.get(), cam, 848, 480,
                                               RenderOptions{/*sensor_settings=*/ours});
  return variants.emplace(name, std::move(v)).first->second;
}

void BM_DepthRender(benchmark::State& state, const std::string& name) {
  Variant& v = Get(name);
  for (auto _ : state) {
    v.renderer->Render(v.model.get(), v.data.get(), &v.depth);
    benchmark::DoNotOptimize(v.depth.data());
  }
  state.SetLabel(v.renderer->gl_info().renderer + ", offsamples " +
                 std::to_string(v.model->vis.quality.offsamples) + ", shadowsize " +
                 std::to_string(v.model->vis.quality.shadowsize));
}
BENCHMARK_CAPTURE(BM_DepthRender, ours, std::string("ours"))->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_DepthRender, mujoco_default, std::string("mujoco_default"))
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// the noise model alone on one frame: every artefact on, or only one of them
void BM_D435Noise(benchmark::State& state, const std::string& part) {
  Variant& v = Get("ours");
  v.renderer->Render(v.model.get(), v.data.get(), &v.depth);
  legi::DepthImage ideal;
  ideal.intrinsics = v.renderer->intrinsics();
  ideal.depth_m = v.depth;
  legi::scenario::DepthNoiseParams p;
  if (part != "all") {
    p.axial = part == "axial";
    p.flying_pixels = part == "flying_pixels";
    p.dead_band = part == "dead_band";
    p.depth_unit_m = part == "quantisation" ? 0.001 : 0;
  }
  uint64_t k = 0;
  for (auto _ : state) {
    legi::DepthImage im = ideal;
    legi::Rng rng(++k);
    legi::sensor::ApplyD435Noise(p, rng, &im);
    benchmark::DoNotOptimize(im.depth_m.data());
  }
}
BENCHMARK_CAPTURE(BM_D435Noise, all, std::string("all"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_D435Noise, axial, std::string("axial"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_D435Noise, flying_pixels, std::string("flying_pixels"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_D435Noise, dead_band, std::string("dead_band"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_D435Noise, quantisation, std::string("quantisation"))
    ->Unit(benchmark::kMillisecond);

// remembers each benchmark's real time per iteration to print the ratio
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // the median over repetitions when there are any, else the single run; unit: ms
    for (const auto& r : runs) {
      if (r.error_occurred) continue;
      const std::string key = r.run_name.str();
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        ms_[key] = r.GetAdjustedRealTime();
        median_[key] = true;
      } else if (r.run_type == Run::RT_Iteration && !median_[key]) {
        ms_[key] = r.GetAdjustedRealTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    auto a = ms_.find("BM_DepthRender/ours/real_time");
    auto b = ms_.find("BM_DepthRender/mujoco_default/real_time");
    if (a == ms_.end() || b == ms_.end()) return;
    std::printf("848x480 depth render + readback: ours %.2f ms, MuJoCo defaults %.2f ms, "
                "ratio %.2fx faster; target <= 5 ms: %s\n",
                a->second, b->second, b->second / a->second, a->second <= 5 ? "met" : "MISSED");
  }

 private:
  std::map<std::string, double> ms_;
  std::map<std::string, bool> median_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const char* threads = std::getenv("LP_NUM_THREADS");
  std::printf("LP_NUM_THREADS=%s\n", threads ? threads : "(unset: llvmpipe uses every core)");
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
