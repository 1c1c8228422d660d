// Small filesystem helpers with the project's error contract.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

namespace aw {

// Reads a whole file: ReadInputFile (core/common/read_file.hpp) with its default limit, so only a
// regular file is read. Throws aw::Error(kInputError) naming the path and the problem.
std::string ReadFileText(const std::string& path);

// Writes `data` to `path` atomically: a temporary file beside it, flushed and then renamed, so a
// failed or interrupted write never leaves a half-written file under the final name. The
// temporary `<path>.tmp.<pid>` is created with O_EXCL|O_NOFOLLOW: a symlink planted there is
// removed, never followed. Throws
// aw::Error(kOutputError) naming the path and the reason (e.g. "No space left on device").
void WriteFileAtomic(const std::string& path, std::string_view data);

// A file written in pieces (streamed) with WriteFileAtomic's guarantees: the text goes to a
// temporary file beside `path` (same name pattern), Commit() flushes, fsyncs and renames it over
// `path`; destroyed without Commit() (an error, an abort) it removes the temporary file and
// leaves any previous file at `path` untouched. Append() buffers up to kBufferBytes, so memory
// does not grow with the file. Every failure throws aw::Error(kOutputError) naming `path` (not
// the temporary) and the reason, e.g. "PATH: write failed (No space left on device)"; after a
// failure the temporary file is already gone.
//
// When `path` itself (not through a symlink) is a character device or a FIFO (/dev/null,
// /dev/full, a pipe), the text is written straight into it and nothing is renamed: a full
// /dev/full fails with "PATH: write failed (No space left on device)". A symlink at `path` is
// replaced by the new file, never followed; a block device or a socket there is refused.
class AtomicFileWriter {
 public:
  static constexpr size_t kBufferBytes = 64 * 1024;

  explicit AtomicFileWriter(std::string path);  // creates the temporary file
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void Append(std::string_view data);
  // Writes what is buffered, fsyncs and closes the temporary file (the first half of Commit).
  void Finish();
  // Finish() if not yet done, then renames the temporary file to `path`.
  void Commit();
  // Removes the temporary file (also done by the destructor when not committed).
  void Abort();

  const std::string& path() const { return path_; }
  long long bytes() const { return bytes_; }  // appended so far
  bool aborted() const { return aborted_; }   // failed or aborted: nothing more can be written

 private:
  void WriteBuffer();
  [[noreturn]] void Fail(const std::string& what, int err);

  std::string path_, tmp_;
  std::string buffer_;
  int fd_ = -1;
  bool finished_ = false, done_ = false, aborted_ = false;
  long long bytes_ = 0;
};

// Commits several streamed files so that a failure while flushing any of them renames none:
// every file is finished (flushed, fsynced) first, then each is renamed into place.
void CommitAll(std::initializer_list<AtomicFileWriter*> files);

// Creates `dir` and its parents if needed; throws aw::Error(kOutputError) when it cannot, or
// when it exists and is not a writable directory, and aw::Error(kUsage) for an empty name.
void EnsureOutputDir(const std::string& dir);

}  // namespace aw
