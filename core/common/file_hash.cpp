#include "core/common/file_hash.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

extern "C" {
#include <libavutil/mem.h>
#include <libavutil/sha.h>
}

#include "core/common/error.hpp"

namespace aw {

namespace {

struct ShaDeleter {
  void operator()(AVSHA* s) const { av_free(s); }
};

class Sha256 {
 public:
  Sha256() : ctx_(av_sha_alloc()) {
    if (!ctx_ || av_sha_init(ctx_.get(), 256) < 0)
      throw Error(ExitCode::kFailure, "SHA-256: libavutil could not start a hash");
  }
  void Update(const void* data, size_t n) {
    av_sha_update(ctx_.get(), static_cast<const uint8_t*>(data), n);
  }
  std::string HexDigest() {
    uint8_t digest[32];
    av_sha_final(ctx_.get(), digest);
    static const char kHex[] = "0123456789abcdef";
    std::string out(64, '0');
    for (size_t i = 0; i < 32; ++i) {
      out[2 * i] = kHex[digest[i] >> 4];
      out[2 * i + 1] = kHex[digest[i] & 15];
    }
    return out;
  }

 private:
  std::unique_ptr<AVSHA, ShaDeleter> ctx_;
};

}  // namespace

std::string Sha256FileHex(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(ExitCode::kInputError, path + ": cannot open (" + std::strerror(errno) + ")");
  Sha256 sha;
  std::vector<unsigned char> buf(1 << 16);
  for (;;) {
    const size_t n = std::fread(buf.data(), 1, buf.size(), f.get());
    if (n > 0) sha.Update(buf.data(), n);
    if (n < buf.size()) {
      if (std::ferror(f.get()))
        throw Error(ExitCode::kInputError, path + ": read error while hashing");
      break;
    }
  }
  return sha.HexDigest();
}

std::string Sha256Hex(const std::string& data) {
  Sha256 sha;
  sha.Update(data.data(), data.size());
  return sha.HexDigest();
}

}  // namespace aw
