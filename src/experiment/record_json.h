// The trial record's JSON pieces (private to the experiment module): those the trial fills in as
// it runs (a scenario's `model:` values, the plant spread, the controller's belief) and the
// record's blocks.
#pragma once

#include <nlohmann/json.hpp>
#include <array>
#include <string>
#include <vector>

#include "legi/experiment/trial.h"
#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"

namespace legi::experiment::internal {

// a `model:` value as the record shows it: a number when it reads as one, else its text; a
// flow list of values, a list
nlohmann::json ScalarJson(const std::string& yaml_text);

// the scenario's randomize.plant, as the record's plant.spread
nlohmann::json PlantSpreadJson(const scenario::PlantSpread& p);

// the servo figures the controller works with, per joint of a leg: the configuration's
nlohmann::json BeliefJson(const scenario::ServoConfig& c);

// the record's blocks (record_fields.cc declares which field holds which)
nlohmann::json Vec(const std::array<double, 3>& p);
// each object by name: x and y in metres, yaw in radians
nlohmann::json NamedPoses(const std::vector<std::string>& names,
                          const std::vector<std::array<double, 3>>& poses);
nlohmann::json WalkJson(const TrialRecord::Walk& w);
// each object's own course in a walking trial; null when there is none (no walk, no object)
nlohmann::json ObstaclesJson(const std::vector<TrialRecord::Obstacle>& obstacles);
nlohmann::json GuardJson(const std::vector<TrialRecord::GuardEvent>& events);
nlohmann::json FaultsJson(const TrialRecord& r);  // VisitRecordFaults' fields

}  // namespace legi::experiment::internal
