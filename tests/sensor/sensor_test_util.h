// Small inline worlds for the depth camera tests.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "legi/sim/world.h"
#include "test_util.h"

namespace legi::sensor::test {

// a floor plane and a camera `down` at height_m looking straight down (MuJoCo cameras look
// along -z); `extra` goes into the worldbody. The statistic extent is set to 3 on purpose so
// that the clip planes are not the raw znear / zfar.
inline std::string DownWorld(double height_m, const std::string& extra = "",
                             bool floor = true) {
  return "<mujoco><visual><map znear=\"0.01\" zfar=\"50\"/></visual>"
         "<statistic extent=\"3\" center=\"0 0 0\"/><worldbody>"
         "<light pos=\"0 0 3\" dir=\"0 0 -1\" directional=\"true\"/>" +
         std::string(floor ? "<geom name=\"floor\" type=\"plane\" size=\"10 10 0.1\"/>" : "") +
         "<camera name=\"down\" pos=\"0 0 " + std::to_string(height_m) + "\" fovy=\"58\"/>" +
         extra + "</worldbody></mujoco>";
}

struct World {
  std::unique_ptr<mjModel, sim::ModelDeleter> model;
  std::unique_ptr<mjData, sim::DataDeleter> data;
  int camera = -1;
  explicit World(const std::string& xml) : model(sim::CompileMjcf(xml)) {
    data.reset(mj_makeData(model.get()));
    mj_forward(model.get(), data.get());
    camera = mj_name2id(model.get(), mjOBJ_CAMERA, "down");
  }
};

// the robot in a scenario's world (seeded with the scenario's seed)
struct RobotWorld {
  scenario::Scenario s;
  std::unique_ptr<sim::Simulation> sim;
  explicit RobotWorld(const std::string& file)
      : s(scenario::LoadScenario(legi::test::Source(file))) {
    Rng rng(s.seed);
    auto w = sim::BuildWorld(s, sim::ModelFiles::Default(), rng);
    sim = std::make_unique<sim::Simulation>(
        w, scenario::LoadServoConfig(sim::ModelFiles::Default().servos));
  }
};

}  // namespace legi::sensor::test
