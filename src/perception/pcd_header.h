// The header of a .pcd file, read and checked (private to the perception module; pcd_io.cc
// reads the data it describes).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "legi/common/error.h"

namespace legi::perception::internal {

// The header of a .pcd file (PCL's "PCD file format"), checked before any data is read. PCL
// 1.13's reader trusts its header: on malformed ones (found by fuzz/pcd_fuzz.cc) it wrote outside
// its buffers, read past the data, or allocated the memory a header claims before reading any
// data. What passes here is consistent, and its data fits in the file.
struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<uint64_t> sizes;   // byte, per value
  std::vector<char> types;       // I, U or F
  std::vector<uint64_t> counts;  // values per field
  uint64_t width = 0, height = 0, points = 0;
  std::string data;              // ascii | binary | binary_compressed
  size_t data_at = 0;            // byte of the file where the data starts
};

// a .pcd file's error: the file, the header key or line it is about, and what is wrong
[[noreturn]] inline void Fail(const std::string& path, const std::string& key,
                              const std::string& what) {
  throw InputError(path, key, what);
}

// The header of `file` (the whole file's bytes; `path` names it in errors), checked: its keys,
// its layout, and that the data it announces fits in the file. An InputError otherwise.
PcdHeader ReadPcdHeader(const std::string& path, std::string_view file);

}  // namespace legi::perception::internal
