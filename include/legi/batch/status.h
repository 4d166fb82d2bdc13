// How far a batch, sweep or job array is: read from its folder while it runs (DIR/batch.json, the
// published trials and the live claims of shared_folder.h), by any process on any host that sees
// the folder.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace legi::batch {

// {kind, trials, done, running, outcomes, scenarios: [{name, trials, done, running, outcomes}],
//  trials_per_minute (over the last 10 minutes; null before two trials), eta_s (null when
//  unknown)}. Throws legi::InputError when DIR has no batch.json.
nlohmann::json BatchStatus(const std::string& dir);

// The same as a table on a few lines.
std::string StatusText(const std::string& dir, const nlohmann::json& status);

}  // namespace legi::batch
