// LZF (lzf.h): liblzf's format, written and read without liblzf.
#include "lzf.h"

#include <algorithm>
#include <cstring>
#include <vector>

namespace legi::perception::internal {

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

}  // namespace legi::perception::internal
