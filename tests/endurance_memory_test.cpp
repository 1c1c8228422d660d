// Endurance in CI (issue 8): memory of `aerowatch track` stays flat with clip length. The real
// binary runs over a 300-frame and a 3000-frame clip (160x120, the same panning scene looped).
// What is measured is the child's private anonymous memory (RssAnon from /proc, sampled every
// 20 ms while it runs: heap, stacks, image buffers), because that is where kept rows or leaked
// frames would land. Total RSS also counts the pages of OpenCV's and FFmpeg's code that the run
// happens to touch, and a longer clip reaches more rarely used code: CI measured the total peak
// (wait4's ru_maxrss) 1.74 MiB higher for the long clip while heaptrack put the heap's peak only
// 0.45 MiB higher, so the total peak gets only a loose bound here.
// - the highest RssAnon sample of the two runs must agree within 1.5 MiB;
// - the long run's RssAnon must not grow between 10-25 % and 75-95 % of its frames (medians) by
//   more than 0.75 MiB: the rows stream into the files, nothing per frame is kept.
// The full 20-minute 1280x720 run is scripts/endurance.sh (too long for CI).
//
// Under AddressSanitizer RSS says nothing (quarantine, shadow memory), so the asan preset runs
// only the short clip and asserts the run is clean: exit 0 and no ASan/LSan report (LeakSanitizer
// checks at exit). The flatness comparison runs in the release build.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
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
  long max_rss_kib = 0;  // total peak (wait4), KiB
  std::string output;
  // RssAnon while it ran: the highest sample, and the medians of the samples taken with 10-25 %
  // and with 75-95 % of the frames done (medians, so one transient allocation of a loaded
  // machine does not decide): what the run itself adds, past the start-up peak.
  long anon_max_kib = 0, anon_early_kib = 0, anon_late_kib = 0;
};

// Frames done according to the last progress line "(N/TOTAL)" in the child's log.
long FramesDone(const std::string& log) {
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t slash = text.rfind('/');
  if (slash == std::string::npos) return 0;
  const size_t open = text.rfind('(', slash);
  if (open == std::string::npos) return 0;
  return std::atol(text.c_str() + open + 1);
}

// Private anonymous resident memory of `pid` (RssAnon), KiB; 0 once it has exited.
long RssAnonKib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("RssAnon:", 0) == 0) return std::atol(line.c_str() + 8);
  return 0;
}

// Runs `aerowatch track CLIP --out OUT` as a direct child, samples its RssAnon while it runs and
// takes its total peak RSS at the end.
ChildRun TrackChild(const std::string& clip, const std::string& out, const std::string& log,
                    int frames) {
  ChildRun r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f == nullptr || ::dup2(::fileno(stdout), 2) < 0) ::_exit(126);
    ::execl(AW_BINARY, AW_BINARY, "track", clip.c_str(), "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  if (pid < 0) return r;
  int status = 0;
  struct rusage usage {};
  std::vector<long> early, late;
  for (;;) {
    const pid_t w = ::wait4(pid, &status, WNOHANG, &usage);
    if (w == pid) break;
    if (w < 0) return r;
    const long done = FramesDone(log);
    const long anon = RssAnonKib(pid);
    r.anon_max_kib = std::max(r.anon_max_kib, anon);
    if (anon > 0 && done >= frames / 10 && done < frames / 4) early.push_back(anon);
    if (anon > 0 && done >= frames * 3 / 4 && done < frames * 95 / 100) late.push_back(anon);
    ::usleep(20000);
  }
  auto median = [](std::vector<long>& v) {
    if (v.empty()) return 0L;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  r.anon_early_kib = median(early);
  r.anon_late_kib = median(late);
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
  const ChildRun a = TrackChild(MakeClip(dir / "short.mkv", short_n), dir / "out_short",
                                dir / "short.log", short_n);
  EXPECT_EQ(a.exit_code, 0) << a.output;
  EXPECT_EQ(a.output.find("Sanitizer"), std::string::npos) << a.output;
  EXPECT_EQ(DataRows(dir / "out_short/frames.csv"), short_n);
  if (AW_UNDER_ASAN) {
    std::printf("[ asan     ] %d frames clean (no ASan/LSan report); RSS comparison skipped\n",
                short_n);
    return;
  }
  const ChildRun b =
      TrackChild(MakeClip(dir / "long.mkv", long_n), dir / "out_long", dir / "long.log", long_n);
  EXPECT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(DataRows(dir / "out_long/frames.csv"), long_n);
  ASSERT_GT(a.anon_max_kib, 0);
  ASSERT_GT(b.anon_max_kib, 0);
  const double anon_growth_mib = (b.anon_max_kib - a.anon_max_kib) / 1024.0;
  const double total_growth_mib = (b.max_rss_kib - a.max_rss_kib) / 1024.0;
  std::printf(
      "[ memory   ] RssAnon peak: %d frames %.2f MiB, %d frames %.2f MiB (%+.2f MiB); total "
      "RSS peak %.1f / %.1f MiB (%+.2f MiB)\n",
      short_n, a.anon_max_kib / 1024.0, long_n, b.anon_max_kib / 1024.0, anon_growth_mib,
      a.max_rss_kib / 1024.0, b.max_rss_kib / 1024.0, total_growth_mib);
  // Every output row streams into its file: nothing per frame is kept but what opening the
  // longer file costs (the packet index and the demuxer's cues; measured +0.72 MiB, already all
  // there at 10 % of the frames). Keeping the rows (as before: ~0.9 KiB per frame) would add
  // 2.4 MiB; one leaked 160x120 frame per frame 50 MiB.
  EXPECT_LT(anon_growth_mib, 1.5);
  // The total also holds the touched code pages (see the top); a leak of frames still shows.
  EXPECT_LT(total_growth_mib, 8.0);
  // Between 10-25 % and 75-95 % of the long run's frames its RssAnon stays put (kept rows would
  // add about 3000 * 0.68 * 0.9 KiB = 1.8 MiB between the two medians).
  ASSERT_GT(b.anon_early_kib, 0) << "no RssAnon sample at 10-25 %";
  ASSERT_GT(b.anon_late_kib, 0) << "no RssAnon sample at 75-95 %";
  const double in_run_mib = (b.anon_late_kib - b.anon_early_kib) / 1024.0;
  std::printf(
      "[ memory   ] %d frames: RssAnon %.2f MiB at 10-25 %%, %.2f MiB at 75-95 %% (%+.2f MiB)\n",
      long_n, b.anon_early_kib / 1024.0, b.anon_late_kib / 1024.0, in_run_mib);
  EXPECT_LT(in_run_mib, 0.75);
}

}  // namespace
}  // namespace aw
