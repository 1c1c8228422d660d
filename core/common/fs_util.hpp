// Small filesystem helpers with the project's error contract.
#pragma once

#include <string>
#include <string_view>

namespace aw {

// Reads a whole file. Throws aw::Error(kInputError) naming the path and the problem (missing,
// a directory, unreadable).
std::string ReadFileText(const std::string& path);

// Writes `data` to `path` atomically: a temporary file beside it, flushed and then renamed, so a
// failed or interrupted write never leaves a half-written file under the final name. Throws
// aw::Error(kOutputError) naming the path and the reason (e.g. "No space left on device").
void WriteFileAtomic(const std::string& path, std::string_view data);

// Creates `dir` and its parents if needed; throws aw::Error(kOutputError) when it cannot, or
// when it exists and is not a writable directory.
void EnsureOutputDir(const std::string& dir);

}  // namespace aw
