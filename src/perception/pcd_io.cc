// .pcd reading and writing (PCL's "PCD file format", v0.6 and v0.7), without PCL: PCL's io
// module alone costs a program most of its start (its shared libraries pull in VTK, Boost and
// OpenNI), and its reader trusts the header. The header is read and checked by pcd_header.cc,
// the compressed data unpacked by lzf.cc.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string_view>
#include <vector>

#include "legi/common/error.h"
#include "legi/perception/cloud.h"
#include "lzf.h"
#include "pcd_header.h"

namespace legi::perception {
namespace {

using internal::Fail;
using internal::kLzfSlack;
using internal::LzfBound;
using internal::LzfCompress;
using internal::LzfDecompress;
using internal::PcdHeader;
using internal::ReadPcdHeader;

// a file's bytes, mapped read-only
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st;
    if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      if (fd >= 0) ::close(fd);
      Fail(path, "", "cannot be opened");
    }
    size_ = static_cast<size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p == MAP_FAILED) {
        ::close(fd);
        Fail(path, "", "cannot be read");
      }
      data_ = static_cast<const char*>(p);
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::string_view bytes() const { return {data_ ? data_ : "", size_}; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
};

// where x, y and z are: byte offset in a point (ascii: value index) and float64 or float32. Each
// must be one float (float64 is narrowed).
struct Axes {
  size_t offset[3] = {0, 0, 0};  // byte in a point
  size_t value[3] = {0, 0, 0};   // value in a point (ascii)
  bool f64[3] = {false, false, false};
};

Axes FindAxes(const std::string& path, const PcdHeader& h) {
  Axes a;
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    size_t offset = 0, value = 0, i = 0;
    for (; i < h.fields.size() && h.fields[i] != names[k]; ++i) {
      offset += h.sizes[i] * h.counts[i];
      value += h.counts[i];
    }
    if (i == h.fields.size()) Fail(path, names[k], "the .pcd file has no such field");
    if (h.types[i] != 'F' || h.counts[i] != 1) {
      Fail(path, names[k], "must be one float (TYPE F, SIZE 4 or 8, COUNT 1)");
    }
    a.offset[k] = offset;
    a.value[k] = value;
    a.f64[k] = h.sizes[i] == 8;
  }
  return a;
}

float ReadFloat(const uint8_t* p, bool f64) {
  if (f64) {
    double v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<float>(v);
  }
  float v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// binary: point after point
void ReadBinary(std::string_view data, const PcdHeader& h, const Axes& a, Cloud* cloud) {
  size_t step = 0;
  for (size_t i = 0; i < h.fields.size(); ++i) step += h.sizes[i] * h.counts[i];
  const uint8_t* base = reinterpret_cast<const uint8_t*>(data.data());
  for (size_t i = 0; i < cloud->points.size(); ++i) {
    const uint8_t* point = base + i * step;
    for (int k = 0; k < 3; ++k) cloud->points[i][k] = ReadFloat(point + a.offset[k], a.f64[k]);
  }
}

// binary_compressed: the LZF block unpacks to each field's values for every point, field after
// field
void ReadCompressed(const std::string& path, std::string_view data, const PcdHeader& h,
                    const Axes& a, Cloud* cloud) {
  uint32_t sizes[2];
  std::memcpy(sizes, data.data(), sizeof sizes);  // CheckDataFits: both there, and consistent
  const uint8_t* packed = reinterpret_cast<const uint8_t*>(data.data()) + sizeof sizes;
  std::unique_ptr<uint8_t[]> unpacked(new uint8_t[sizes[1] + kLzfSlack]);
  if (!LzfDecompress(packed, sizes[0], unpacked.get(), sizes[1])) {
    Fail(path, "DATA", "the compressed data is corrupt (it does not unpack to " +
                           std::to_string(sizes[1]) + " bytes)");
  }
  const size_t n = cloud->points.size();
  const uint8_t* values[3];
  for (int k = 0; k < 3; ++k) values[k] = unpacked.get() + n * a.offset[k];
  if (!a.f64[0] && !a.f64[1] && !a.f64[2]) {
    // float32, the usual: one pass
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) std::memcpy(&cloud->points[i][k], values[k] + 4 * i, 4);
    }
    return;
  }
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      cloud->points[i][k] = ReadFloat(values[k] + (a.f64[k] ? 8 : 4) * i, a.f64[k]);
    }
  }
}

// ascii: a point a line, its values separated by blanks (blank lines skipped)
void ReadAscii(const std::string& path, std::string_view data, const PcdHeader& h, const Axes& a,
               Cloud* cloud) {
  size_t per_point = 0;
  for (uint64_t c : h.counts) per_point += c;
  const size_t n = cloud->points.size();
  size_t at = 0, point = 0;
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (point < n && at < data.size()) {
    size_t end = data.find('\n', at);
    if (end == std::string_view::npos) end = data.size();
    std::string_view line = data.substr(at, end - at);
    at = end + 1;
    size_t values = 0;
    for (size_t i = 0; i < line.size();) {
      while (i < line.size() && blank(line[i])) ++i;
      if (i == line.size()) break;
      size_t j = i;
      while (j < line.size() && !blank(line[j])) ++j;
      for (int k = 0; k < 3; ++k) {
        if (values != a.value[k]) continue;
        double v = 0;
        auto [end_of_number, ec] = std::from_chars(line.data() + i, line.data() + j, v);
        if (ec != std::errc() || end_of_number != line.data() + j) {
          Fail(path, "DATA", "point " + std::to_string(point + 1) + ": '" +
                                 std::string(line.substr(i, std::min<size_t>(j - i, 20))) +
                                 "' is not a number");
        }
        cloud->points[point][k] = static_cast<float>(v);
      }
      ++values;
      i = j;
    }
    if (values == 0) continue;
    if (values != per_point) {
      Fail(path, "DATA", "point " + std::to_string(point + 1) + " has " + std::to_string(values) +
                             " values, not " + std::to_string(per_point));
    }
    ++point;
  }
  if (point < n) {
    Fail(path, "DATA", "ascii data of " + std::to_string(point) + " points, not " +
                           std::to_string(n));
  }
}

}  // namespace

Cloud LoadPcd(const std::string& path) {
  // the file must exist, and its header be consistent with its size
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "no such file");
  MappedFile file(path);
  const PcdHeader h = ReadPcdHeader(path, file.bytes());
  const Axes axes = FindAxes(path, h);
  if (h.width > static_cast<uint64_t>(std::numeric_limits<int>::max()) ||
      h.height > static_cast<uint64_t>(std::numeric_limits<int>::max())) {
    Fail(path, "WIDTH", "more than 2^31 - 1 points a row or rows");
  }

  // x, y and z of every point, organization and holes kept
  Cloud cloud;
  cloud.width = static_cast<int>(h.width);
  cloud.height = static_cast<int>(h.height);
  cloud.points.resize(static_cast<size_t>(h.points));  // Eigen leaves them uninitialised
  const std::string_view data = file.bytes().substr(h.data_at);
  if (h.data == "binary") {
    ReadBinary(data, h, axes, &cloud);
  } else if (h.data == "binary_compressed") {
    ReadCompressed(path, data, h, axes, &cloud);
  } else {
    ReadAscii(path, data, h, axes, &cloud);
  }
  return cloud;
}

void SavePcd(const Cloud& cloud, const std::string& path) {
  if (cloud.points.empty()) throw RunError(path + ": cannot write an empty cloud");
  const size_t n = cloud.points.size();
  if (n > std::numeric_limits<uint32_t>::max() / 12) {
    throw RunError(path + ": cannot write more than 357913941 points compressed");
  }
  const bool organized =
      cloud.height > 1 && static_cast<size_t>(cloud.width) * cloud.height == n;

  // x of every point, then y, then z, compressed
  std::vector<float> fields(3 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) fields[k * n + i] = cloud.points[i][k];
  }
  const size_t raw = fields.size() * sizeof(float);
  std::vector<uint8_t> packed(LzfBound(raw));
  const uint32_t sizes[2] = {
      static_cast<uint32_t>(LzfCompress(reinterpret_cast<const uint8_t*>(fields.data()), raw,
                                        packed.data())),
      static_cast<uint32_t>(raw)};

  // the header as PCL writes it, then the block
  char header[512];
  std::snprintf(header, sizeof header,
                "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\n"
                "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %zu\nHEIGHT %d\n"
                "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %zu\nDATA binary_compressed\n",
                organized ? static_cast<size_t>(cloud.width) : n, organized ? cloud.height : 1,
                n);
  std::FILE* out = std::fopen(path.c_str(), "wb");
  bool ok = out != nullptr;
  ok = ok && std::fputs(header, out) >= 0;
  ok = ok && std::fwrite(sizes, sizeof sizes, 1, out) == 1;
  ok = ok && std::fwrite(packed.data(), 1, sizes[0], out) == sizes[0];
  if (out && std::fclose(out) != 0) ok = false;
  if (!ok) throw RunError(path + ": cannot write the .pcd file");
}

}  // namespace legi::perception
