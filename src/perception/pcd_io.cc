// .pcd reading and writing (PCL's "PCD file format", v0.6 and v0.7), without PCL: PCL's io
// module alone costs a program most of its start (its shared libraries pull in VTK, Boost and
// OpenNI), and its reader trusts the header.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "legi/common/error.h"
#include "legi/perception/cloud.h"

namespace legi::perception {
namespace {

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

constexpr uint64_t kMaxCount = 1u << 20;         // values in one field (PCL's are below 1000)
constexpr uint64_t kMaxPointBytes = 1u << 24;    // byte, one point
constexpr uint64_t kMaxLzfRatio = 100;           // LZF expands at most 264 bytes from 3
constexpr size_t kMaxHeaderBytes = 1u << 20;     // byte, before the DATA line

// a whole token as a non-negative integer no larger than `max`
bool ParseCount(const std::string& token, uint64_t max, uint64_t* out) {
  if (token.empty() || token.size() > 20) return false;
  uint64_t v = 0;
  for (char c : token) {
    if (c < '0' || c > '9') return false;
    uint64_t digit = static_cast<uint64_t>(c - '0');
    if (v > (max - digit) / 10) return false;
    v = v * 10 + digit;
  }
  *out = v;
  return true;
}

// the words of a line, split as PCL's reader splits them with operator>>
std::vector<std::string> Words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream words(line);
  words.imbue(std::locale::classic());
  for (std::string w; words >> w;) out.push_back(w);
  return out;
}

[[noreturn]] void Fail(const std::string& path, const std::string& key, const std::string& what) {
  throw InputError(path, key, what);
}

// which of the optional keys the header gave
struct Given {
  bool width = false, height = false, points = false, data = false;
};

// one header line's keyword `key` and its values, into h; `where` names the line in errors
void ReadHeaderValues(const std::string& path, const std::string& where, const std::string& key,
                      const std::vector<std::string>& values, PcdHeader* h, Given* given) {
  auto fail = [&](const std::string& what) { Fail(path, where, what); };
  // FIELDS, then SIZE, TYPE and COUNT with one value per field
  auto per_field = [&]() {
    if (h->fields.empty()) fail("comes before FIELDS");
    if (values.size() != h->fields.size()) {
      fail(std::to_string(values.size()) + " values for " + std::to_string(h->fields.size()) +
           " FIELDS");
    }
  };
  if (key == "FIELDS") {
    if (values.empty()) fail("names no field");
    h->fields = values;
  } else if (key == "SIZE") {
    per_field();
    for (const std::string& v : values) {
      uint64_t size = 0;
      if (!ParseCount(v, 8, &size) || (size != 1 && size != 2 && size != 4 && size != 8)) {
        fail("a size is 1, 2, 4 or 8 bytes, got '" + v.substr(0, 20) + "'");
      }
      h->sizes.push_back(size);
    }
  } else if (key == "TYPE") {
    per_field();
    if (h->sizes.empty()) fail("comes before SIZE");
    for (size_t i = 0; i < values.size(); ++i) {
      char t = values[i].size() == 1 ? values[i][0] : '?';
      uint64_t size = h->sizes[i];
      // what PCL 1.13 reads: I and U of 1, 2 or 4 bytes, F of 4 or 8
      bool ok = ((t == 'I' || t == 'U') && size <= 4) || (t == 'F' && size >= 4);
      if (!ok) {
        fail("field " + h->fields[i].substr(0, 20) + ": no type '" + values[i].substr(0, 20) +
             "' of " + std::to_string(size) + " bytes (I or U of 1, 2, 4; F of 4, 8)");
      }
      h->types.push_back(t);
    }
  } else if (key == "COUNT") {
    per_field();
    if (h->types.empty()) fail("comes before TYPE");
    for (const std::string& v : values) {
      uint64_t count = 0;
      if (!ParseCount(v, kMaxCount, &count) || count == 0) {
        fail("a count is a whole number from 1 to " + std::to_string(kMaxCount) + ", got '" +
             v.substr(0, 20) + "'");
      }
      h->counts.push_back(count);
    }
  } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
    uint64_t v = 0;
    if (values.size() != 1 || !ParseCount(values[0], std::numeric_limits<int32_t>::max(), &v)) {
      fail("expected one whole number below 2^31");
    }
    (key == "WIDTH" ? h->width : key == "HEIGHT" ? h->height : h->points) = v;
    (key == "WIDTH" ? given->width : key == "HEIGHT" ? given->height : given->points) = true;
  } else if (key == "VIEWPOINT") {
    bool numbers = values.size() == 7;
    for (const std::string& v : values) {
      char* end = nullptr;
      double d = std::strtod(v.c_str(), &end);
      numbers = numbers && end == v.c_str() + v.size() && std::isfinite(d);
    }
    if (!numbers) fail("expected 7 numbers (tx ty tz qw qx qy qz)");
  } else if (key == "DATA") {
    if (values.size() != 1 ||
        (values[0] != "ascii" && values[0] != "binary" && values[0] != "binary_compressed")) {
      fail("expected ascii, binary or binary_compressed");
    }
    h->data = values[0];
    given->data = true;
  }
}

// the header's lines up to DATA, from head (the file's first bytes); returns where the data
// starts
size_t ReadHeaderLines(const std::string& path, std::string_view head, PcdHeader* h,
                       Given* given) {
  std::set<std::string> seen;
  size_t at = 0;  // where the next line starts
  int line_no = 0;
  while (!given->data) {
    if (at >= head.size() || at > kMaxHeaderBytes) {
      Fail(path, "", at > kMaxHeaderBytes ? "not a .pcd file (no DATA line in its first MiB)"
                                          : "not a .pcd file (no DATA line)");
    }
    size_t end = head.find('\n', at);
    if (end == std::string::npos) end = head.size();
    std::string line(head.substr(at, end - at));
    at = std::min(end + 1, head.size());
    ++line_no;
    const std::string line_key = "line " + std::to_string(line_no);

    // a keyword and its values; empty lines and comments are skipped (as PCL does; a line of
    // only spaces ends PCL's header), other lines are plain text (PCL splits them two ways)
    if (line.empty()) continue;
    std::vector<std::string> tokens = Words(line);
    if (tokens.empty()) Fail(path, line_key, "a line of only spaces");
    if (tokens[0][0] == '#') continue;
    if (std::any_of(line.begin(), line.end(), [](char c) {
          return !(c == ' ' || c == '\t' || c == '\r' || (c >= 0x21 && c <= 0x7e));
        })) {
      Fail(path, line_key, "control or non-ASCII characters in the header");
    }
    std::string key = tokens[0] == "COLUMNS" ? "FIELDS" : tokens[0];
    static const std::set<std::string> kKeys = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT",
                                                "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (!kKeys.count(key)) {
      Fail(path, line_key,
           "not a .pcd header line ('" + (key.size() <= 20 ? key : key.substr(0, 17) + "...") +
               "')");
    }
    const std::string where = line_key + " " + key;
    if (!seen.insert(key).second) Fail(path, where, "given twice");
    ReadHeaderValues(path, where, key, std::vector<std::string>(tokens.begin() + 1, tokens.end()),
                     h, given);
  }
  if (at > kMaxHeaderBytes) Fail(path, "DATA", "not a .pcd file (a header longer than 1 MiB)");
  return at;
}

// PCL reads on after DATA while lines look like header lines: the data must not
void CheckNoHeaderAfterData(const std::string& path, std::string_view head, size_t at) {
  for (size_t next = at; next < head.size();) {
    size_t end = std::min(head.find('\n', next), head.size());
    std::string line(head.substr(next, end - next));
    next = end + 1;
    if (line.empty()) continue;
    std::vector<std::string> tokens = Words(line);
    const std::string first = tokens.empty() ? "" : tokens[0];
    if (first.rfind('#', 0) == 0) continue;
    static const char* kPrefixes[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT",
                                      "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    for (const char* prefix : kPrefixes) {
      if (first.rfind(prefix, 0) == 0) {
        Fail(path, "DATA", "the data starts with more header lines ('" + first.substr(0, 20) + "')");
      }
    }
    break;
  }
}

// the required keys, x y z among the fields, and width x height points (PCL's rules for old
// headers: no HEIGHT is one row, nor WIDTH either)
void CheckLayout(const std::string& path, const Given& given, PcdHeader* h) {
  if (h->sizes.empty()) Fail(path, "SIZE", "missing (required)");
  if (h->types.empty()) Fail(path, "TYPE", "missing (required)");
  if (h->counts.empty()) h->counts.assign(h->fields.size(), 1);
  for (const char* axis : {"x", "y", "z"}) {
    if (std::find(h->fields.begin(), h->fields.end(), axis) == h->fields.end()) {
      Fail(path, axis, "the .pcd file has no such field");
    }
  }
  if (!given.points) Fail(path, "POINTS", "missing (required)");
  if (!given.height) h->height = 1;
  if (!given.width) {
    if (given.height) Fail(path, "WIDTH", "missing, with HEIGHT given");
    h->width = h->points;
  }
  if (h->points == 0) Fail(path, "POINTS", "the .pcd file holds no points");
  if (h->width * h->height != h->points) {
    Fail(path, "POINTS", std::to_string(h->points) + " points, but WIDTH x HEIGHT is " +
                             std::to_string(h->width) + " x " + std::to_string(h->height));
  }
}

// the data fits in the file: `rest` bytes after the header, which ends at head[at]
void CheckDataFits(const std::string& path, const PcdHeader& h, std::string_view head,
                   size_t at, uint64_t rest) {
  uint64_t point_bytes = 0;
  for (size_t i = 0; i < h.fields.size(); ++i) point_bytes += h.sizes[i] * h.counts[i];
  if (point_bytes > kMaxPointBytes) Fail(path, "COUNT", "a point of more than 16 MiB");
  if (h.data == "binary") {
    if (h.points > rest / point_bytes) {
      Fail(path, "DATA", "binary data of " + std::to_string(rest) + " bytes is shorter than " +
                             std::to_string(h.points) + " points of " +
                             std::to_string(point_bytes) + " bytes");
    }
  } else if (h.data == "binary_compressed") {
    // the compressed block: its size and the size it decompresses to, then the LZF bytes
    uint32_t sizes[2] = {0, 0};
    if (rest < sizeof sizes) Fail(path, "DATA", "binary_compressed data without its sizes");
    std::memcpy(sizes, head.data() + at, sizeof sizes);  // head holds 8 bytes past the header
    const uint64_t packed = sizes[0], unpacked = sizes[1];
    if (packed > rest - sizeof sizes) {
      Fail(path, "DATA", "compressed data of " + std::to_string(packed) + " bytes, but only " +
                             std::to_string(rest - sizeof sizes) + " in the file");
    }
    if (h.points > std::numeric_limits<uint32_t>::max() / point_bytes ||
        unpacked != h.points * point_bytes) {
      Fail(path, "DATA", "compressed data unpacks to " + std::to_string(unpacked) +
                             " bytes, not " + std::to_string(h.points) + " points of " +
                             std::to_string(point_bytes) + " bytes");
    }
    if (unpacked / kMaxLzfRatio > packed) {
      Fail(path, "DATA", "compressed data of " + std::to_string(packed) +
                             " bytes cannot unpack to " + std::to_string(unpacked));
    }
  } else {
    // ascii: every value takes a character and a separator at least
    uint64_t per_point = 0;
    for (uint64_t c : h.counts) per_point += c;
    if (h.points > (rest + 1) / 2 / per_point) {
      Fail(path, "DATA", "ascii data of " + std::to_string(rest) + " bytes cannot hold " +
                             std::to_string(h.points) + " points of " +
                             std::to_string(per_point) + " values");
    }
  }
}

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

PcdHeader ReadPcdHeader(const std::string& path, std::string_view file) {
  // the header must be in the file's first MiB (and 8 bytes: a compressed block's sizes)
  std::string_view head = file.substr(0, kMaxHeaderBytes + 8);
  PcdHeader h;
  Given given;
  h.data_at = ReadHeaderLines(path, head, &h, &given);
  CheckNoHeaderAfterData(path, head, h.data_at);
  CheckLayout(path, given, &h);
  CheckDataFits(path, h, head, h.data_at, file.size() - h.data_at);
  return h;
}

// LZF (liblzf's format, which PCL's binary_compressed uses): a control byte c below 32 is a run
// of c + 1 literal bytes; otherwise c's top 3 bits L (7: plus the next byte) and its low 5 bits
// with the next byte B say "copy L + 2 bytes from ((c & 31) << 8) + B + 1 bytes back".
// Decompresses `in` into exactly out_n bytes; false on anything else. `out` holds out_n +
// kLzfSlack bytes: copies run in whole blocks of 16 or 32 bytes, up to 31 past what they copy
// (what comes next overwrites it), so that most take no call and no loop.
constexpr size_t kLzfSlack = 32;

bool LzfDecompress(const uint8_t* in, size_t in_n, uint8_t* out, size_t out_n) {
  size_t ip = 0, op = 0;
  while (ip < in_n) {
    const unsigned c = in[ip++];
    if (c < 32) {
      // literals: at most 32
      const size_t len = c + 1;
      if (len > in_n - ip || len > out_n - op) return false;
      std::memcpy(out + op, in + ip, in_n - ip >= 32 ? 32 : len);
      ip += len;
      op += len;
      continue;
    }

    // a copy of what came before
    size_t len = c >> 5;
    if (len == 7) {
      if (ip >= in_n) return false;
      len += in[ip++];
    }
    if (ip >= in_n) return false;
    size_t back = ((c & 31u) << 8) + in[ip++] + 1;
    len += 2;
    if (back > op || len > out_n - op) return false;
    uint8_t* to = out + op;
    const uint8_t* from = to - back;
    op += len;
    // closer than 16 bytes: a repeated pattern, doubled until it spans 16 (from stays put)
    while (back < 16 && len > 0) {
      const size_t k = std::min(back, len);
      std::memcpy(to, from, k);
      to += k;
      len -= k;
      back += back;
    }
    // then 16 bytes at a time, each already written
    for (; len > 0; len = len > 16 ? len - 16 : 0) {
      std::memcpy(to, from, 16);
      to += 16;
      from += 16;
    }
  }
  return op == out_n;
}

// Compresses `in` into `out`, which holds at least LzfBound(in_n) bytes; returns the bytes used.
size_t LzfBound(size_t in_n) { return in_n + in_n / 32 + 16; }

size_t LzfCompress(const uint8_t* in, size_t in_n, uint8_t* out) {
  // the last position of each 3-byte sequence's hash, + 1 (0: none yet)
  constexpr int kHashBits = 14;
  std::vector<uint32_t> last(size_t{1} << kHashBits, 0);
  auto hash = [&](size_t i) {
    const uint32_t v = (uint32_t{in[i]} << 16) | (uint32_t{in[i + 1]} << 8) | in[i + 2];
    return (v * 2654435761u) >> (32 - kHashBits);
  };
  constexpr size_t kMaxBack = 8192, kMaxMatch = 264, kMaxLiterals = 32;
  size_t ip = 0, op = 0;
  size_t control = op++;  // the open literal run's control byte
  size_t literals = 0;
  auto close_literals = [&] {
    if (literals > 0) {
      out[control] = static_cast<uint8_t>(literals - 1);
    } else {
      --op;  // no literal since the last match: drop the control byte
    }
  };
  while (ip < in_n) {
    // a match of 3 bytes or more, at most kMaxBack back
    if (ip + 2 < in_n) {
      const uint32_t h = hash(ip);
      const size_t seen = last[h];
      last[h] = static_cast<uint32_t>(ip + 1);
      if (seen > 0 && ip - (seen - 1) <= kMaxBack) {
        const size_t ref = seen - 1;
        const size_t max_len = std::min(kMaxMatch, in_n - ip);
        size_t len = 0;
        while (len < max_len && in[ref + len] == in[ip + len]) ++len;
        if (len >= 3) {
          close_literals();
          const size_t back = ip - ref - 1, l = len - 2;
          if (l < 7) {
            out[op++] = static_cast<uint8_t>((back >> 8) + (l << 5));
          } else {
            out[op++] = static_cast<uint8_t>((back >> 8) + (7 << 5));
            out[op++] = static_cast<uint8_t>(l - 7);
          }
          out[op++] = static_cast<uint8_t>(back & 0xff);
          ip += len;
          control = op++;
          literals = 0;
          continue;
        }
      }
    }

    // a literal byte
    out[op++] = in[ip++];
    if (++literals == kMaxLiterals) {
      out[control] = static_cast<uint8_t>(kMaxLiterals - 1);
      control = op++;
      literals = 0;
    }
  }
  close_literals();
  return op;
}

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
