// Where the project's data (models/, scenarios/) lives.
#pragma once

#include <string>

namespace legi {

// The project root: $LEGI_ROOT if set; else P/share/legipulate when the program is P/bin/legipulate
// of an installed tree (cmake --install); else the source tree this binary was built from.
std::string ProjectRoot();

// ProjectRoot() + "/" + relative
std::string ProjectPath(const std::string& relative);

// Version string of this build ("0.1.0").
const char* Version();

}  // namespace legi
