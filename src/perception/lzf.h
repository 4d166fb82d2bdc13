// LZF, the compression of .pcd files' binary_compressed data (private to the perception module).
#pragma once

#include <cstddef>
#include <cstdint>

namespace legi::perception::internal {

// LZF (liblzf's format, which PCL's binary_compressed uses): a control byte c below 32 is a run
// of c + 1 literal bytes; otherwise c's top 3 bits L (7: plus the next byte) and its low 5 bits
// with the next byte B say "copy L + 2 bytes from ((c & 31) << 8) + B + 1 bytes back".
// Decompresses `in` into exactly out_n bytes; false on anything else. `out` holds out_n +
// kLzfSlack bytes: copies run in whole blocks of 16 or 32 bytes, up to 31 past what they copy
// (what comes next overwrites it), so that most take no call and no loop.
constexpr size_t kLzfSlack = 32;

bool LzfDecompress(const uint8_t* in, size_t in_n, uint8_t* out, size_t out_n);

// Compresses `in` into `out`, which holds at least LzfBound(in_n) bytes; returns the bytes used.
size_t LzfBound(size_t in_n);
size_t LzfCompress(const uint8_t* in, size_t in_n, uint8_t* out);

}  // namespace legi::perception::internal
