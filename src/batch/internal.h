// Pieces of the batch module shared by its files (private to src/batch).
#pragma once

#include <istream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "legi/batch/batch.h"
#include "legi/scenario/scenario.h"

namespace legi::batch::internal {

// sorted records -> results.json, trials.csv and JUnit, with expectations and the baseline;
// the exit code (report.cc)
int FinishBatch(const std::vector<scenario::Scenario>& scenarios, std::vector<nlohmann::json> records,
                const nlohmann::json& baseline, const std::string& out, const std::string& junit,
                double wall_time_s, int resumed, const std::vector<std::string>& missing);

// a baseline's results.json, checked: its scenarios with their counts; null for "" (report.cc)
nlohmann::json LoadBaseline(const std::string& path);

// the batch folder's manifest: what the batch was asked to run, so that --resume with other
// scenarios or options is refused (manifest.cc)
void WriteManifest(const std::vector<scenario::Scenario>& scenarios, const BatchOptions& o);
void CheckManifest(const std::vector<scenario::Scenario>& scenarios, const BatchOptions& o);

// The scenarios a resumed batch runs, each with its trial count in `trials`: those given when
// the folder's batch.json lists the same (or there is none). Other scenarios or trial counts
// are an InputError saying what differs, unless o.add: then every scenario of the folder (read
// again from the file its batch.json names) and every one given, each with the larger count, so
// that nothing the folder holds leaves its reports (manifest.cc).
std::vector<scenario::Scenario> ResumedScenarios(std::vector<scenario::Scenario> given,
                                                 const BatchOptions& o);

// a results.json or batch.json read from `in`: JSON with a list of scenarios, or an
// InputError naming `path` (status.cc)
nlohmann::json ParseListing(std::istream& in, const std::string& path);

// a file's text, or an InputError naming it (sweep_variants.cc)
std::string ReadText(const std::string& path);

}  // namespace legi::batch::internal
