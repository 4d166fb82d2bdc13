// `optimize` in a build without pagmo2 (src/optimize/CMakeLists.txt): bad input saying what to
// install.
#include "legi/common/error.h"
#include "legi/optimize/optimize.h"

namespace legi::optimize {

int RunOptimize(const OptimizeOptions&) {
  throw InputError("optimize", "", "this legipulate was built without pagmo2: install libpagmo-dev "
                                   "(tools/setup.sh) and build again");
}

}  // namespace legi::optimize
