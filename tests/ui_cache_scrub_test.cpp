// The GUI's decoded-frame cache under random scrubbing (issue 8), headless: the tool's
// FrameProcessor (ui/frame_source.hpp) and Session (ui/session.hpp) driven by a seeded script
// of seeks (far jumps, single steps both ways, repeats) instead of a window. The cache must
// never hold more than its video.* bound (cache_frames, cache_mb), whichever binds, and every
// seek must give the frame asked for. A count of seeks, not a time.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "core/params/params.hpp"
#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"
#include "ui/frame_source.hpp"
#include "ui/session.hpp"

namespace aw {
namespace {

constexpr int kW = 160, kH = 120, kFrames = 150;

// A panning textured clip with a keyframe every 15 frames (so seeks decode forward from one).
std::string MakeClip(const test::TempDir& dir) {
  cv::Mat noise(kH * 2, kW * 4, CV_8UC1);
  cv::RNG rng(4);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  VideoWriterOptions o;
  o.gop_frames = 15;
  const std::string path = dir / "scrub.mkv";
  VideoWriter w(path, kW, kH, o);
  for (int k = 0; k < kFrames; ++k) {
    cv::Mat bgr;
    cv::cvtColor(noise(cv::Rect(2 * k, k / 3, kW, kH)), bgr, cv::COLOR_GRAY2BGR);
    w.Write(bgr);
  }
  w.Close();
  return path;
}

// The seek script: far jumps, steps back and forth, repeats.
int NextSeek(std::mt19937* rng, int prev) {
  std::uniform_int_distribution<int> any(0, kFrames - 1), mode(0, 5);
  switch (mode(*rng)) {
    case 0:
      return std::max(0, prev - 1);
    case 1:
      return std::min(kFrames - 1, prev + 1);
    case 2:
      return prev;
    default:
      return any(*rng);
  }
}

struct Bound {
  int cache_frames;
  int cache_mb;
};

TEST(UiCacheScrub, RandomSeeksNeverExceedTheVideoCacheBound) {
  test::TempDir dir("ui_cache");
  const std::string clip = MakeClip(dir);
  const int64_t frame_bytes = int64_t{kW} * kH * 4;  // gray + BGR: the viewport shows colour
  // Frames bind; bytes bind (1 MiB = 13 frames of 160x120); both loose (the clip fits).
  for (const Bound b : {Bound{6, 64}, Bound{1000, 1}, Bound{1000, 64}}) {
    SCOPED_TRACE("cache_frames=" + std::to_string(b.cache_frames) +
                 " cache_mb=" + std::to_string(b.cache_mb));
    Params params;
    params.video.cache_frames = b.cache_frames;
    params.video.cache_mb = b.cache_mb;
    auto processor = ui::OpenClip(clip, params);
    ASSERT_EQ(processor->Info().frame_count, kFrames);
    const int64_t max_frames =
        std::min<int64_t>(b.cache_frames, (int64_t{b.cache_mb} << 20) / frame_bytes);
    std::mt19937 rng(99);
    int k = 0;
    int64_t most_frames = 0, most_bytes = 0;
    for (int seek = 0; seek < 250; ++seek) {
      k = NextSeek(&rng, k);
      const FrameResultPtr r = processor->Compute(k, params);
      ASSERT_TRUE(r);
      ASSERT_EQ(r->frame_index, k);
      const auto [frames, bytes] = processor->DecodedCacheUse();
      ASSERT_LE(frames, b.cache_frames) << "seek " << seek << " to " << k;
      ASSERT_LE(bytes, int64_t{b.cache_mb} << 20) << "seek " << seek << " to " << k;
      ASSERT_EQ(bytes, frames * frame_bytes);
      most_frames = std::max(most_frames, frames);
      most_bytes = std::max(most_bytes, bytes);
    }
    // The scrub filled the cache up to its bound: the bound was tested. With a bound looser
    // than the clip, nothing needed evicting: most of the clip stays cached.
    if (max_frames < kFrames)
      EXPECT_EQ(most_frames, max_frames);
    else
      EXPECT_GT(most_frames, kFrames * 3 / 4);
    std::printf("[ cache    ] bound %d frames / %d MiB: at most %lld frames, %lld KiB\n",
                b.cache_frames, b.cache_mb, static_cast<long long>(most_frames),
                static_cast<long long>(most_bytes >> 10));
  }
}

TEST(UiCacheScrub, SessionServesEveryRandomSeek) {
  test::TempDir dir("ui_cache");
  const std::string clip = MakeClip(dir);
  Params params;
  params.video.cache_frames = 8;
  ui::Session session(ui::OpenClip(clip, params));
  std::mt19937 rng(7);
  int k = 0;
  for (int seek = 0; seek < 40; ++seek) {
    k = NextSeek(&rng, k);
    session.Request(k, params, 1, seek % 3 == 0 ? 1 : 0);
    ASSERT_TRUE(session.WaitIdle(60.0)) << "seek " << seek;
    const ui::ShownFramePtr shown = session.Latest();
    ASSERT_TRUE(shown);
    EXPECT_EQ(shown->result->frame_index, k) << "seek " << seek;
    EXPECT_EQ(session.LastError(), "");
  }
}

// Playing the clip (the next frame requested 20 ms after the last is shown, the parameters
// unchanged) does not
// hold back the whole-clip tracking pass: only parameter changes do. Before, every request
// restarted a 250 ms quiet period, so the pass never advanced while a clip played and no track
// was drawn until playback stopped.
TEST(UiCacheScrub, TrackingPassAdvancesWhileTheClipPlays) {
  test::TempDir dir("ui_play");
  const std::string clip = MakeClip(dir);
  Params params;
  ui::Session session(ui::OpenClip(clip, params));
  for (int k = 0; k < kFrames; ++k) {
    session.Request(k, params, 1, 1);
    ASSERT_TRUE(session.WaitIdle(60.0)) << "frame " << k;
    // A gap far shorter than the 250 ms quiet period, so the test does not depend on speed.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::shared_ptr<const ui::ClipHistory> history = session.History();
  ASSERT_TRUE(history);
  EXPECT_GT(history->frames_done, kFrames / 4);
}

}  // namespace
}  // namespace aw
