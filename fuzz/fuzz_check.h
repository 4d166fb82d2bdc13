// What a fuzz target's check of one input concluded (fuzz/*_fuzz.cc, tests/fuzz/).
//
// A check returns kAccepted when the input parsed into a usable value and kRejected when it was
// turned down with a well-formed legi::InputError (naming the file, one line). Anything else is
// a finding: a Finding thrown for a broken contract, any other exception escaping, or a
// sanitizer report, abort or hang inside the parser. libFuzzer reports an escaping exception as
// a crash; the corpus regression test (tests/fuzz/corpus_test.cc) as a failure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "legi/common/error.h"

namespace legi::fuzz {

enum class Verdict { kAccepted, kRejected };

// A contract the parser broke on an input (not a rejection of bad input).
class Finding : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Checks one input; defined by each fuzz target (one per executable).
Verdict Check(const uint8_t* data, size_t size);

// A rejection must name `file` and fit on one line (docs/scenario.md "Errors").
inline void CheckRejection(const InputError& e, const std::string& file) {
  const std::string what = e.what();
  if (e.file() != file || what.compare(0, file.size(), file) != 0) {
    throw Finding("the error does not name the file: " + what);
  }
  if (what.find_first_of("\n\r") != std::string::npos) {
    throw Finding("the error is not one line: " + what);
  }
}

}  // namespace legi::fuzz
