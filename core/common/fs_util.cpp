#include "core/common/fs_util.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "core/common/error.hpp"
#include "core/common/live_temporaries.hpp"
#include "core/common/read_file.hpp"

namespace aw {

std::string ReadFileText(const std::string& path) {
  return ReadInputFile(path, kDefaultFileMaxBytes);
}

namespace {

// A character device (/dev/null, /dev/full, a terminal) or a FIFO named as the output is written
// into directly, as a shell redirection would: renaming a file over it would replace the device
// node (as root, even /dev/full). Block devices and sockets are refused. Returns the descriptor.
int OpenInPlace(const std::string& path, const struct stat& st) {
  if (!S_ISCHR(st.st_mode) && !S_ISFIFO(st.st_mode))
    throw Error(ExitCode::kOutputError, path + ": cannot write (" +
                                            (S_ISBLK(st.st_mode) ? "a block device" : "a socket") +
                                            ", not a file)");
  // Non-blocking open: a FIFO nobody reads fails at once (ENXIO) instead of waiting forever.
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
    throw Error(ExitCode::kOutputError, path + ": cannot write (" + std::strerror(errno) + ")");
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

}  // namespace

void WriteFileAtomic(const std::string& path, std::string_view data) {
  AtomicFileWriter w(path);
  w.Append(data);
  w.Commit();
}

AtomicFileWriter::AtomicFileWriter(std::string path)
    : path_(std::move(path)), tmp_(path_ + ".tmp." + std::to_string(::getpid())) {
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode) &&
      !S_ISDIR(st.st_mode)) {
    fd_ = OpenInPlace(path_, st);
    tmp_.clear();  // written in place: no temporary, nothing to rename
    buffer_.reserve(kBufferBytes);
    return;
  }
  // Created fresh, never through an existing name: a symlink or file already at the temporary
  // name (planted in a shared folder, or left by a dead process with this pid) is removed
  // (unlink removes a symlink itself, never its target) and creation retried once.
  constexpr int kFlags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  fd_ = ::open(tmp_.c_str(), kFlags, 0644);
  if (fd_ < 0 && errno == EEXIST && ::unlink(tmp_.c_str()) == 0)
    fd_ = ::open(tmp_.c_str(), kFlags, 0644);
  if (fd_ < 0)
    throw Error(ExitCode::kOutputError, path_ + ": cannot write (" + std::strerror(errno) + ")");
  RegisterLiveTemporary(tmp_);
  buffer_.reserve(kBufferBytes);
}

AtomicFileWriter::~AtomicFileWriter() {
  Abort();
}

void AtomicFileWriter::Abort() {
  if (done_) return;
  done_ = true;
  aborted_ = true;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) {  // empty: written in place
    ::unlink(tmp_.c_str());
    UnregisterLiveTemporary(tmp_);
  }
  buffer_.clear();
  buffer_.shrink_to_fit();
}

void AtomicFileWriter::Fail(const std::string& what, int err) {
  Abort();
  throw Error(ExitCode::kOutputError, path_ + ": " + what + " (" + std::strerror(err) + ")");
}

void AtomicFileWriter::WriteBuffer() {
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail("write failed", errno);
    }
    done += static_cast<size_t>(n);
  }
  buffer_.clear();
}

void AtomicFileWriter::Append(std::string_view data) {
  if (done_ || finished_)
    throw Error(ExitCode::kFailure, path_ + ": append after the file was finished");
  bytes_ += static_cast<long long>(data.size());
  if (buffer_.size() + data.size() > kBufferBytes) {
    WriteBuffer();
    if (data.size() > kBufferBytes) {  // too big to buffer: straight through
      buffer_.assign(data);
      WriteBuffer();
      return;
    }
  }
  buffer_.append(data);
}

void AtomicFileWriter::Finish() {
  if (finished_) return;
  if (done_) throw Error(ExitCode::kFailure, path_ + ": finish after the file was aborted");
  WriteBuffer();
  if (::fsync(fd_) != 0 && errno != EINVAL) Fail("write failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) Fail("write failed", errno);
  finished_ = true;
  buffer_.shrink_to_fit();
}

void AtomicFileWriter::Commit() {
  Finish();
  if (done_) return;
  if (!tmp_.empty()) {  // empty: written in place
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) Fail("cannot rename into place", errno);
    UnregisterLiveTemporary(tmp_);
  }
  done_ = true;
}

void CommitAll(std::initializer_list<AtomicFileWriter*> files) {
  for (AtomicFileWriter* f : files)
    if (f) f->Finish();
  for (AtomicFileWriter* f : files)
    if (f) f->Commit();
}

void EnsureOutputDir(const std::string& dir) {
  if (dir.empty()) throw Error(ExitCode::kUsage, "--out: empty folder name");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw Error(ExitCode::kOutputError,
                dir + ": cannot create output folder (" + ec.message() + ")");
  if (!std::filesystem::is_directory(dir))
    throw Error(ExitCode::kOutputError, dir + ": exists and is not a folder");
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error(ExitCode::kOutputError, dir + ": output folder is not writable");
}

}  // namespace aw
