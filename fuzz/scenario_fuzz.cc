// libFuzzer target: the scenario parser (legi::scenario::ParseScenario) on arbitrary bytes, as
// `legipulate run/batch` reads a scenario file. See tests/fuzz/README.md.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "legi/common/error.h"
#include "legi/scenario/scenario.h"

namespace legi::fuzz {

Verdict Check(const uint8_t* data, size_t size) {
  const std::string file = "fuzz.yaml";
  const std::string text(reinterpret_cast<const char*>(data), size);
  scenario::Scenario s;
  try {
    s = scenario::ParseScenario(text, file);
  } catch (const InputError& e) {
    CheckRejection(e, file);
    return Verdict::kRejected;
  }

  // a scenario that parses is usable: the world builder and the scorer read these
  if (s.file != file || s.name.empty() || s.trials < 1 || s.attempts < 1) {
    throw Finding("a parsed scenario has no name, trials or attempts");
  }
  for (char c : s.name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == ' ' || c == '/') {
      throw Finding("a parsed scenario's name is not one word: " + OneLine(s.name));
    }
  }
  for (const scenario::Object& o : s.objects) {
    if (!(o.HalfX() > 0 && o.HalfY() > 0 && o.Height() > 0) || !(o.mass_kg > 0)) {
      throw Finding("object '" + o.name + "' parsed with a size or mass that is not positive");
    }
  }
  return Verdict::kAccepted;
}

}  // namespace legi::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  legi::fuzz::Check(data, size);
  return 0;
}
