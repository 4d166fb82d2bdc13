// The .pcd header reader: every line up to DATA checked before any data is read (pcd_header.h).
#include "pcd_header.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <locale>
#include <set>
#include <sstream>

namespace legi::perception::internal {
namespace {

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

}  // namespace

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

}  // namespace legi::perception::internal
