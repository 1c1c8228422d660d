// Endurance in CI (issue 8): memory of `aerowatch track` stays flat with clip length. The real
// binary runs over a 300-frame and a 3000-frame clip (160x120, the same panning scene looped)
// and the peak RSS of each child process (wait4) must agree within a tolerance far below what
// keeping one decoded frame per frame would add. The full 20-minute 1280x720 run is
// scripts/endurance.sh (too long for CI).
//
// Under AddressSanitizer RSS says nothing (quarantine, shadow memory), so the asan preset runs
// only the short clip and asserts the run is clean: exit 0 and no ASan/LSan report (LeakSanitizer
// checks at exit). The flatness comparison runs in the release build.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/common/fs_util.hpp"
#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define AW_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AW_UNDER_ASAN 1
#endif
#endif
#ifndef AW_UNDER_ASAN
#define AW_UNDER_ASAN 0
#endif

namespace aw {
namespace {

constexpr int kW = 160, kH = 120;

// `frames` frames of a 300-frame panning loop (so a long clip is the short one repeated).
std::string MakeClip(const std::string& path, int frames) {
  cv::Mat noise(kH * 2, kW * 5, CV_8UC1);
  cv::RNG rng(12);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  VideoWriterOptions o;
  o.preset = "ultrafast";
  o.gop_frames = 60;
  VideoWriter w(path, kW, kH, o);
  cv::Mat bgr;
  for (int k = 0; k < frames; ++k) {
    const int t = k % 300;
    cv::cvtColor(noise(cv::Rect(2 * t, (t / 5) % kH, kW, kH)), bgr, cv::COLOR_GRAY2BGR);
    w.Write(bgr);
  }
  w.Close();
  return path;
}

struct ChildRun {
  int exit_code = -1;
  long max_rss_kib = 0;
  std::string output;
};

// Runs `aerowatch track CLIP --out OUT` as a direct child and takes its own peak RSS.
ChildRun TrackChild(const std::string& clip, const std::string& out, const std::string& log) {
  ChildRun r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f == nullptr || ::dup2(::fileno(stdout), 2) < 0) ::_exit(126);
    ::execl(AW_BINARY, AW_BINARY, "track", clip.c_str(), "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  struct rusage usage {};
  if (pid < 0 || ::wait4(pid, &status, 0, &usage) != pid) return r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.max_rss_kib = usage.ru_maxrss;
  r.output = ReadFileText(log);
  return r;
}

int DataRows(const std::string& csv) {
  std::ifstream in(csv);
  int n = -1;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(Endurance, PeakMemoryDoesNotGrowWithClipLength) {
  test::TempDir dir("endurance");
  const int short_n = 300, long_n = AW_UNDER_ASAN ? 0 : 3000;
  const ChildRun a =
      TrackChild(MakeClip(dir / "short.mkv", short_n), dir / "out_short", dir / "short.log");
  EXPECT_EQ(a.exit_code, 0) << a.output;
  EXPECT_EQ(a.output.find("Sanitizer"), std::string::npos) << a.output;
  EXPECT_EQ(DataRows(dir / "out_short/frames.csv"), short_n);
  if (AW_UNDER_ASAN) {
    std::printf("[ asan     ] %d frames clean (no ASan/LSan report); RSS comparison skipped\n",
                short_n);
    return;
  }
  const ChildRun b =
      TrackChild(MakeClip(dir / "long.mkv", long_n), dir / "out_long", dir / "long.log");
  EXPECT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(DataRows(dir / "out_long/frames.csv"), long_n);
  const double growth_mib = (b.max_rss_kib - a.max_rss_kib) / 1024.0;
  std::printf("[ memory   ] peak RSS: %d frames %.1f MiB, %d frames %.1f MiB (+%.1f MiB)\n",
              short_n, a.max_rss_kib / 1024.0, long_n, b.max_rss_kib / 1024.0, growth_mib);
  ASSERT_GT(a.max_rss_kib, 0);
  // The per-frame rows kept for the files are ~1 KiB per frame with their CSV text; one leaked
  // 160x120 frame per frame would add 19 KiB per frame (50 MiB here).
  EXPECT_LT(growth_mib, 8.0);
  EXPECT_LT(static_cast<double>(b.max_rss_kib), 1.15 * a.max_rss_kib + 8 * 1024);
}

}  // namespace
}  // namespace aw
