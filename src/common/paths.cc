#include "legi/common/paths.h"

#include <cstdlib>

namespace legi {

std::string ProjectRoot() {
  const char* env = std::getenv("LEGI_ROOT");
  if (env && *env) return env;
  return LEGI_DEFAULT_ROOT;
}

std::string ProjectPath(const std::string& relative) { return ProjectRoot() + "/" + relative; }

const char* Version() { return LEGI_VERSION; }

}  // namespace legi
