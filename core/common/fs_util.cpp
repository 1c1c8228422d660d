#include "core/common/fs_util.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"

namespace aw {

std::string ReadFileText(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw Error(ExitCode::kInputError, path + ": no such file");
  if (std::filesystem::is_directory(status))
    throw Error(ExitCode::kInputError, path + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(ExitCode::kInputError, path + ": cannot read (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(ExitCode::kInputError, path + ": read error");
  return ss.str();
}

void WriteFileAtomic(const std::string& path, std::string_view data) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw Error(ExitCode::kOutputError, path + ": cannot write (" + std::strerror(errno) + ")");
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error(ExitCode::kOutputError, path + ": write failed (" + std::strerror(err) + ")");
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw Error(ExitCode::kOutputError, path + ": write failed (" + std::strerror(err) + ")");
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw Error(ExitCode::kOutputError, path + ": write failed (" + std::strerror(err) + ")");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw Error(ExitCode::kOutputError,
                path + ": cannot rename into place (" + std::strerror(err) + ")");
  }
}

void EnsureOutputDir(const std::string& dir) {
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
