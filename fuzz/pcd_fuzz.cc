// libFuzzer target: the .pcd reading path (legi::perception::LoadPcd, as `legipulate perceive
// --cloud` reads a cloud) on arbitrary bytes, written to a temporary file first because LoadPcd
// reads (maps) files. See tests/fuzz/README.md.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_check.h"
#include "legi/common/error.h"
#include "legi/perception/cloud.h"

namespace legi::fuzz {
namespace {

// one file per process, removed at exit
class TempFile {
 public:
  TempFile() {
    std::error_code ec;
    std::filesystem::path dir = std::filesystem::is_directory("/dev/shm", ec)
                                    ? std::filesystem::path("/dev/shm")
                                    : std::filesystem::temp_directory_path();
    path_ = (dir / ("legi_pcd_fuzz_" + std::to_string(::getpid()) + ".pcd")).string();
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  const std::string& Write(const uint8_t* data, size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path_);
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace

Verdict Check(const uint8_t* data, size_t size) {
  static TempFile temp;
  const std::string& file = temp.Write(data, size);
  perception::Cloud c;
  try {
    c = perception::LoadPcd(file);
  } catch (const InputError& e) {
    CheckRejection(e, file);
    return Verdict::kRejected;
  }

  // a cloud that loads is consistent: width x height points, organized or one row
  if (c.points.empty() || c.width < 1 || c.height < 1 ||
      static_cast<size_t>(c.width) * static_cast<size_t>(c.height) != c.points.size()) {
    throw Finding("a loaded cloud of " + std::to_string(c.points.size()) + " points is " +
                  std::to_string(c.width) + " x " + std::to_string(c.height));
  }
  return Verdict::kAccepted;
}

}  // namespace legi::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  legi::fuzz::Check(data, size);
  return 0;
}
