// A scenario's `model:` block: figures of the model's files set for this scenario alone, by
// dotted key into the file (docs/scenario.md#model): `servo.*` into models/weaver/servos.yaml,
// `controller.*` into models/weaver/controller.yaml, `surfaces.*` and `contacts.*` into models/surfaces.yaml, `behaviours.*` into
// models/behaviours.yaml. The files' own readers validate the result, so a model figure is
// checked as strictly from a scenario as from its file.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace legi::scenario {

struct ModelOverrides {
  std::string file;  // the scenario that set them (named in errors)
  // (dotted key, the value as YAML text), in the scenario's order
  std::vector<std::pair<std::string, std::string>> values;
  bool empty() const { return values.empty(); }
};

// the file a key's first part names: "servo" -> servos.yaml, "controller" -> controller.yaml,
// "surfaces" and "contacts" ->
// surfaces.yaml, "behaviours" -> behaviours.yaml; "" for another
const char* ModelFileOf(const std::string& key);

}  // namespace legi::scenario
