// Helpers shared by the tests.
#pragma once

#include <string>

namespace legi::test {

// a file of the project (models/, scenarios/, tests/data/)
inline std::string Source(const std::string& relative) {
  return std::string(LEGI_SOURCE_DIR) + "/" + relative;
}

// a real RGB-D capture (tests/data/real/, copied from PCL's test data, BSD licence)
inline std::string RealCapture(const std::string& name) {
  return std::string(LEGI_SOURCE_DIR) + "/tests/data/real/" + name;
}

}  // namespace legi::test
