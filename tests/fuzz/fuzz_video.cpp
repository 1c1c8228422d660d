// Fuzzes the video opener and decoder: the bytes are written to a file in memory (memfd) and
// opened and read like any clip. Either aw::Error(kInputError) or frames come back; never a
// crash, a hang or another exception.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/common/error.hpp"
#include "core/video/video_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const int fd = ::memfd_create("fuzz-video", 0);
  if (fd < 0) return 0;
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  try {
    aw::VideoSourceOptions opts;
    opts.cache_frames = 4;
    aw::VideoSource source(path, opts);
    const int64_t n = source.info().frame_count;
    if (n <= 0 || source.info().width_px <= 0) std::abort();
    // Sequential read of a few frames, then a backward random access.
    aw::Frame frame;
    for (int i = 0; i < 8 && source.Next(&frame); ++i) {
      if (frame.gray.empty()) std::abort();
    }
    if (n > 1) source.Read(n / 2);
    source.Read(0);
  } catch (const aw::Error& e) {
    if (e.code() != aw::ExitCode::kInputError && e.code() != aw::ExitCode::kPartial) std::abort();
  }
  ::close(fd);
  return 0;
}
