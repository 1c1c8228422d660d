// Reading input files with limits: every reader of a user-supplied file (parameter files,
// ground truth, detect folders, run.json, gt_objects.json, scenarios) goes through here.
//
// Contract
// - The path must name a regular file (a symlink to one is fine): folders, devices (/dev/zero),
//   FIFOs and sockets are refused at once, without reading (a FIFO is opened non-blocking, so a
//   missing writer never blocks).
// - At most `max_bytes` are read: a larger file is refused with its size and the limit.
// - Errors: aw::Error(kInputError), one line "PATH: problem".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace aw {

// Size limits per kind of input file (bytes).
inline constexpr size_t kParamsFileMaxBytes = 1u << 20;      // parameter files (JSON)
inline constexpr size_t kJsonFileMaxBytes = 64u << 20;       // run.json, gt_objects.json, ...
inline constexpr size_t kTableFileMaxBytes = 1024u << 20;    // CSV tables (frames, detections, gt)
inline constexpr size_t kDefaultFileMaxBytes = 1024u << 20;  // any other input file

// The whole file. Throws aw::Error(kInputError) naming the path and the problem: missing, a
// folder, not a regular file, unreadable, larger than `max_bytes`, a read error.
std::string ReadInputFile(const std::string& path, size_t max_bytes = kDefaultFileMaxBytes);

// `text` for an error message: at most `max_bytes` of it, bytes outside printable ASCII as \xNN
// (a tab as \t), and "... (N bytes)" when it was longer.
std::string QuoteInput(std::string_view text, size_t max_bytes = 200);

// Throws aw::Error(kInputError) "SOURCE:LINE: NUL byte (text files hold none)" when `text`
// holds a NUL byte (a parser would stop there silently).
void RejectNulBytes(std::string_view text, const std::string& source);

// `text` without a leading UTF-8 byte order mark.
std::string_view StripUtf8Bom(std::string_view text);

}  // namespace aw
