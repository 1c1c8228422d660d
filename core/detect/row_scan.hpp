// Scans of one row of a CV_8UC1 mask for its set (non-zero) bytes, 8 bytes at a time.
#pragma once

#include <cstdint>
#include <cstring>

namespace aw {

// The first x in [from, n) with v[x] != 0 (n when none).
inline int FirstNonZero(const unsigned char* v, int from, int n) {
  int x = from;
  for (; x + 8 <= n; x += 8) {
    std::uint64_t word;
    std::memcpy(&word, v + x, 8);
    if (word) break;
  }
  while (x < n && !v[x]) ++x;
  return x;
}

// One past the last x in [from, n) with v[x] != 0 (from when none).
inline int EndOfNonZero(const unsigned char* v, int from, int n) {
  int x = n;
  for (; x - 8 >= from; x -= 8) {
    std::uint64_t word;
    std::memcpy(&word, v + x - 8, 8);
    if (word) break;
  }
  while (x > from && !v[x - 1]) --x;
  return x;
}

}  // namespace aw
