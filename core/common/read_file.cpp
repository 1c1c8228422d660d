#include "core/common/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/common/error.hpp"

namespace aw {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw Error(ExitCode::kInputError, path + ": " + what);
}

std::string Bytes(long long n) {
  if (n >= (1LL << 20)) return std::to_string(n >> 20) + " MiB";
  if (n >= (1LL << 10)) return std::to_string(n >> 10) + " KiB";
  return std::to_string(n) + " bytes";
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string ReadInputFile(const std::string& path, size_t max_bytes) {
  if (path.empty()) Fail("''", "empty file name");
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (f.fd < 0) {
    if (errno == ENOENT || errno == ENOTDIR) Fail(path, "no such file");
    Fail(path, std::string("cannot read (") + std::strerror(errno) + ")");
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0)
    Fail(path, std::string("cannot read (") + std::strerror(errno) + ")");
  if (S_ISDIR(st.st_mode)) Fail(path, "is a directory, expected a file");
  if (!S_ISREG(st.st_mode))
    Fail(path, std::string("is not a regular file (") +
                   (S_ISFIFO(st.st_mode)   ? "a FIFO"
                    : S_ISCHR(st.st_mode)  ? "a character device"
                    : S_ISBLK(st.st_mode)  ? "a block device"
                    : S_ISSOCK(st.st_mode) ? "a socket"
                                           : "not a file") +
                   ")");
  if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    Fail(path, "file is " + Bytes(st.st_size) + ", larger than the " +
                   Bytes(static_cast<long long>(max_bytes)) + " limit for this input");
  const int flags = ::fcntl(f.fd, F_GETFL);
  if (flags >= 0) ::fcntl(f.fd, F_SETFL, flags & ~O_NONBLOCK);
  std::string text;
  text.resize(static_cast<size_t>(st.st_size));
  size_t done = 0;
  for (;;) {
    if (done == text.size()) {
      // The file may have grown since fstat: read on, up to the limit.
      if (text.size() > max_bytes)
        Fail(path, "file is larger than the " + Bytes(static_cast<long long>(max_bytes)) +
                       " limit for this input");
      text.resize(std::min(max_bytes + 1, std::max<size_t>(4096, text.size() * 2)));
    }
    const ssize_t n = ::read(f.fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail(path, std::string("read error (") + std::strerror(errno) + ")");
    }
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  text.resize(done);
  if (text.size() > max_bytes)
    Fail(path, "file is larger than the " + Bytes(static_cast<long long>(max_bytes)) +
                   " limit for this input");
  return text;
}

std::string QuoteInput(std::string_view text, size_t max_bytes) {
  std::string out;
  const size_t n = std::min(text.size(), max_bytes);
  out.reserve(n + 16);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c >= 0x7f || c == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (text.size() > max_bytes) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

void RejectNulBytes(std::string_view text, const std::string& source) {
  const size_t at = text.find('\0');
  if (at == std::string_view::npos) return;
  const long long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  throw Error(ExitCode::kInputError,
              source + ":" + std::to_string(line) + ": NUL byte (text files hold none)");
}

std::string_view StripUtf8Bom(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

}  // namespace aw
