// `legipulate perceive --scenario`: the perception pipeline alone on a scenario's first frame.
#pragma once

#include <string>

#include "legi/perception/obstacle_detector.h"
#include "legi/scenario/scenario.h"

namespace legi::experiment {

// Builds trial 0's world, renders the first depth frame of the robot's D435 at stance and runs
// the scenario's perception on it; workspace ("xmin xmax ymin ymax zmin zmax", empty: the
// scenario's) overrides the crop; save_cloud_dir, when set, receives input.pcd (optical frame);
// repeat > 1 runs the detector that many times on the frame (perception::RepeatDetection).
// Throws legi::InputError before anything is written.
perception::Detection PerceiveScenario(const scenario::Scenario& s, const std::string& workspace,
                                       const std::string& save_cloud_dir, int repeat = 1);

}  // namespace legi::experiment
