// Writes the d435's depth frame of a scenario's world as PNG, for a person to look at:
//   sensor_depth_snapshot SCENARIO.yaml OUT.png [--noise] [--rgb RGB.png]
// near is bright, far dark (0.2 .. 1.2 m), invalid pixels red.
#include <cstdio>
#include <cstring>
#include <string>

#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "legi/sensor/depth_camera.h"
#include "legi/sensor/image_io.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SCENARIO.yaml OUT.png [--noise] [--rgb RGB.png]\n", argv[0]);
    return 2;
  }
  legi::scenario::CameraParams params;
  params.noise.enabled = false;
  std::string rgb_path;
  for (int i = 3; i < argc; ++i) {
    if (std::strcmp(argv[i], "--noise") == 0) params.noise.enabled = true;
    if (std::strcmp(argv[i], "--rgb") == 0 && i + 1 < argc) rgb_path = argv[++i];
  }
  params.rgb = !rgb_path.empty();
  try {
    // the scenario's world at stance, trial 0
    auto s = legi::scenario::LoadScenario(argv[1]);
    const legi::TrialSeeds seeds{s.seed};
    legi::Rng rng(seeds.world());
    auto files = legi::sim::ModelFiles::Default();
    legi::sim::Simulation sim(legi::sim::BuildWorld(s, files, rng),
                              legi::scenario::LoadServoConfig(files.servos));
    sim.Reset(seeds.servos());
    legi::sensor::DepthCamera cam(sim, params, seeds.camera());
    legi::DepthImage im = cam.Capture(sim.model(), sim.mutable_data());
    legi::sensor::WritePng(argv[2], im.intrinsics.width, im.intrinsics.height, 3,
                           legi::sensor::DepthToRgb(im, 0.2, 1.2));
    if (params.rgb) {
      legi::sensor::WritePng(rgb_path, im.intrinsics.width, im.intrinsics.height, 3, cam.rgb());
    }
    const auto& k = im.intrinsics;
    std::printf("%s: %dx%d fx %.2f fy %.2f cx %.1f cy %.1f, centre depth %.4f m, GL %s\n",
                argv[2], k.width, k.height, k.fx, k.fy, k.cx, k.cy,
                im.at(k.width / 2, k.height / 2), cam.gl_info().renderer.c_str());
    auto t = im.body_from_optical.translation();
    std::printf("camera optical frame in base_link: (%.3f %.3f %.3f), z axis (%.3f %.3f %.3f)\n",
                t.x(), t.y(), t.z(), im.body_from_optical.linear()(0, 2),
                im.body_from_optical.linear()(1, 2), im.body_from_optical.linear()(2, 2));
    const mjData* d = sim.data();
    const int c = sim.robot().camera;
    std::printf("base_link world z %.4f, camera world (%.3f %.3f %.3f)\n",
                d->xpos[3 * sim.robot().root_body + 2], d->cam_xpos[3 * c],
                d->cam_xpos[3 * c + 1], d->cam_xpos[3 * c + 2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
