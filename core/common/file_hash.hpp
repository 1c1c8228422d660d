// Content hashes of input files, for reports that must name exactly which clip they describe.
#pragma once

#include <string>

namespace aw {

// SHA-256 of the file's bytes as 64 lowercase hex digits (libavutil's av_sha). Reads in
// chunks, so any file size works in bounded memory. Throws aw::Error(kInputError) naming the
// path when it cannot be opened or read.
std::string Sha256FileHex(const std::string& path);

// SHA-256 of `data` (same digest format).
std::string Sha256Hex(const std::string& data);

}  // namespace aw
