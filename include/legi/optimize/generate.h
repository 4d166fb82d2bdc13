// A benchmark of generated obstacles (docs/benchmark.md): scenario files drawn from one documented
// distribution, each a walk-proven manipulation that expects safe success.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace legi::optimize {

struct GenerateOptions {
  int count = 0;            // scenarios to write
  uint64_t seed = 1;        // the same seed writes the same files, byte for byte
  std::string out;          // DIR: DIR/<name>.yaml, or DIR/train/ and DIR/test/ with a split
  std::string split;        // "" or "train=F" (0 < F < 1): the first round(F * count) go to train/
};

// Scenario `index` (0-based) of the benchmark drawn with `seed`: its file name (no folder) and its
// YAML text. Deterministic: its own random stream from (seed, index), integer arithmetic only.
struct GeneratedScenario {
  std::string name;  // gen_S<seed>_<index>, a valid scenario name
  std::string text;
};
GeneratedScenario Generate(uint64_t seed, int index);

// "train=F" -> F. Throws legi::InputError naming --split.
double ParseSplit(const std::string& text);

// Writes the benchmark. Every file is drawn and parsed by the scenario reader before the first is
// written; an `out` that already holds scenario files is refused. Throws legi::InputError (bad
// option, `out` not empty) before anything is written. Returns the files written.
std::vector<std::string> WriteBenchmark(const GenerateOptions& options);

}  // namespace legi::optimize
