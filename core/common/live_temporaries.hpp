// Temporary files this process has open (AtomicFileWriter's `<path>.tmp.<pid>`), so that a fatal
// signal can remove them, and the removal of such files left by processes that have died.
#pragma once

#include <string>

namespace aw {

// Notes / forgets a temporary file of this process (paths up to 4095 bytes; at most 64 at once,
// more are not noted). Thread-safe.
void RegisterLiveTemporary(const std::string& path);
void UnregisterLiveTemporary(const std::string& path);

// Unlinks every noted temporary file. Async-signal-safe (for a signal handler).
void RemoveLiveTemporaries();

// Removes the files `NAME.tmp.PID` in `dir` (not recursive) whose process PID no longer exists
// (left by a run that was killed). Returns how many were removed; errors are ignored.
int RemoveStaleTemporaries(const std::string& dir);

}  // namespace aw
