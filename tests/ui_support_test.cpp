// The temporal-support stage in the GUI's FrameProcessor (ui/frame_source.hpp), headless: the
// background pass replays it with the tracker over its kept raw detections and homographies,
// and the result of a frame carries the pass's confirmed flags. The numbers must equal those of
// the batch path (`aerowatch track`: RunTrackOnVideo), and a support.* change must be replayed
// without decoding again.
#include <gtest/gtest.h>

#include <string>

#include <opencv2/imgproc.hpp>

#include "core/params/params.hpp"
#include "core/run/track_run.hpp"
#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"
#include "ui/frame_source.hpp"

namespace aw {
namespace {

constexpr int kW = 160, kH = 120, kFrames = 60;

// A panning textured clip with a bright square crossing it (a target seen every frame) and a
// bright square flashing at a new place every 7th frame (one-frame detections).
std::string MakeClip(const test::TempDir& dir) {
  cv::Mat noise(kH * 2, kW * 3, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  VideoWriterOptions o;
  o.gop_frames = 15;
  const std::string path = dir / "support.mkv";
  VideoWriter w(path, kW, kH, o);
  for (int k = 0; k < kFrames; ++k) {
    cv::Mat gray = noise(cv::Rect(2 * k, k / 3, kW, kH)).clone();
    cv::rectangle(gray, cv::Rect(20 + k, 60, 7, 7), cv::Scalar(255), cv::FILLED);
    if (k % 7 == 3)
      cv::rectangle(gray, cv::Rect(30 + (k * 37) % 100, 15 + (k * 13) % 30, 7, 7), cv::Scalar(0),
                    cv::FILLED);
    cv::Mat bgr;
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    w.Write(bgr);
  }
  w.Close();
  return path;
}

void RunPass(ui::FrameProcessor* p, const Params& params) {
  for (int guard = 0; guard < 1000 && p->Background(params, 16); ++guard) {
  }
}

// Every frame: the GUI's confirmed/raw split equals the batch run's.
void ExpectMatchesBatch(ui::FrameProcessor* p, const std::string& clip, const Params& params,
                        int* confirmed_total, int* unconfirmed_total) {
  TrackRun run;
  RunTrackOnVideo(clip, params, &run);
  ASSERT_EQ(run.batch.frames.size(), static_cast<size_t>(kFrames));
  const auto history = p->History();
  ASSERT_TRUE(history);
  ASSERT_EQ(history->frames_done, kFrames);
  *confirmed_total = *unconfirmed_total = 0;
  for (int k = 0; k < kFrames; ++k) {
    const FrameRow& row = run.batch.frames[static_cast<size_t>(k)];
    const FrameResultPtr r = p->Compute(k, params);
    ASSERT_TRUE(r->support) << "frame " << k;
    EXPECT_EQ(r->detection.detections.size(), static_cast<size_t>(row.raw_detections))
        << "frame " << k;
    EXPECT_EQ(r->confirmed_detections().size(), static_cast<size_t>(row.detections))
        << "frame " << k;
    EXPECT_EQ(history->frames[static_cast<size_t>(k)].detections, row.detections);
    *confirmed_total += row.detections;
    *unconfirmed_total += row.raw_detections - row.detections;
  }
}

TEST(UiSupport, PassReplaysTemporalSupportAsTheBatchPathDoes) {
  test::TempDir dir("ui_support");
  const std::string clip = MakeClip(dir);
  Params params;
  params.support.enabled = true;
  params.support.window_frames = 3;
  params.support.min_hits = 2;
  auto p = ui::OpenClip(clip, params);
  RunPass(p.get(), params);
  int confirmed = 0, unconfirmed = 0;
  ExpectMatchesBatch(p.get(), clip, params, &confirmed, &unconfirmed);
  EXPECT_GT(confirmed, kFrames / 2);  // the crossing square
  EXPECT_GT(unconfirmed, 0);          // the flashes, at least

  // A support.* change: one Background call replays support and tracker over the kept lists
  // and has nothing left to decode.
  Params stricter = params;
  stricter.support.min_hits = 3;
  EXPECT_FALSE(p->Background(stricter, 1));
  int confirmed3 = 0, unconfirmed3 = 0;
  ExpectMatchesBatch(p.get(), clip, stricter, &confirmed3, &unconfirmed3);
  EXPECT_LT(confirmed3, confirmed);
  EXPECT_EQ(confirmed3 + unconfirmed3, confirmed + unconfirmed);  // same raw detections

  // Off: every raw detection confirmed, as the paper.
  Params off = params;
  off.support.enabled = false;
  EXPECT_FALSE(p->Background(off, 1));
  const FrameResultPtr r = p->Compute(kFrames / 2, off);
  ASSERT_TRUE(r->support);
  EXPECT_EQ(r->confirmed_detections().size(), r->detection.detections.size());
}

}  // namespace
}  // namespace aw
