#include "legi/common/paths.h"

#include <cstdlib>
#include <filesystem>

namespace legi {

namespace {

// P/share/legipulate when this program is P/bin/<program> of an installed tree (it holds the
// robot's model), else ""
std::string InstalledRoot() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const std::filesystem::path share = exe.parent_path().parent_path() / "share" / "legipulate";
  return std::filesystem::is_regular_file(share / "models" / "weaver" / "weaver.xml", ec)
             ? share.string()
             : "";
}

}  // namespace

std::string ProjectRoot() {
  const char* env = std::getenv("LEGI_ROOT");
  if (env && *env) return env;
  static const std::string installed = InstalledRoot();
  return installed.empty() ? LEGI_DEFAULT_ROOT : installed;
}

std::string ProjectPath(const std::string& relative) { return ProjectRoot() + "/" + relative; }

const char* Version() { return LEGI_VERSION; }

}  // namespace legi
