// Golden image of the viewport view drawn headless (OSMesa) the way the report draws it: a fixed
// frame of the bundled clip (assets/clips/default/clip.mp4, frame kFrame, default parameters,
// every overlay layer on) through ui::ViewRenderer at a fixed size, built-in font, no
// imgui.ini. An unintended change to the views or to the pipeline's output for that frame shows
// up here.
//
// Tolerance (tests/golden_support.hpp): mean absolute difference <= 0.5 grey levels per channel
// and < 0.2 % of pixels off by more than 24 (llvmpipe versions may rasterise anti-aliased edges
// differently).
// Regenerate after an intended change: AW_UPDATE_GOLDEN=1 ctest --preset release -R report_golden
// (writes tests/golden/viewport_bundled_clip.png; then look at it before committing).
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/run/track_run.hpp"
#include "core/track/track_frame.hpp"
#include "tests/golden_support.hpp"
#include "tests/test_support.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/report_views.hpp"

namespace {

constexpr int kFrame = 78;  // 0-based (frame 79): one detection, two tracks
struct StopPass {};

// Frame k of the bundled clip with the tracker's output for it, computed as `track` does.
aw::FrameResultPtr BundledFrame(int k) {
  const std::string clip = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  aw::TrackRun run;
  aw::FrameResultPtr frame;
  try {
    aw::RunTrackOnVideo(clip, aw::Params{}, &run, {},
                        [&](const aw::FrameResultPtr& r, const aw::TrackFrame& tf) {
                          if (r->frame_index != k) return;
                          frame = aw::WithTracks(r, tf);
                          throw StopPass{};  // the rest of the clip is not needed
                        });
  } catch (const StopPass&) {
  }
  return frame;
}

TEST(ReportGolden, BundledClipFrameThroughTheViewportMatchesTheStoredImage) {
  const aw::FrameResultPtr frame = BundledFrame(kFrame);
  ASSERT_TRUE(frame);
  ASSERT_TRUE(frame->tracks);
  ASSERT_FALSE(frame->tracks->tracks.empty()) << "the golden frame should show a track";
  ASSERT_FALSE(frame->detection.detections.empty());

  aw::ui::OsmesaTarget target(cv::Size(800, 600));
  aw::ui::ViewRenderer views(&target);
  aw::ui::UiState s = aw::ui::DefaultUiState();
  s.frame_count = 300;
  s.fps = 30;
  s.width_px = frame->gray.cols;
  s.height_px = frame->gray.rows;
  s.current_frame = kFrame;
  for (aw::ui::LayerState& l : s.layers) l.visible = true;
  s.layers[static_cast<size_t>(aw::ui::Layer::kTruth)].visible = false;
  // The track-before-detect channel is off in the defaults: its layers would only add their
  // "no grid" note.
  s.layers[static_cast<size_t>(aw::ui::Layer::kTbdResponse)].visible = false;
  s.layers[static_cast<size_t>(aw::ui::Layer::kTbdStatistic)].visible = false;
  const aw::ui::ShownFramePtr shown = aw::ui::MakeShownFrame(frame, 1, true);
  const cv::Mat bgr = views.Viewport(s, *shown, cv::Size(640, 480 + 30));
  ASSERT_EQ(bgr.size(), cv::Size(640, 510));

  // The view drew the overlays: pure track colours are present (green Kalman box; a small box
  // on the crossing aircraft, mostly under the red and yellow ones: 17 px of it show).
  cv::Mat green;
  cv::inRange(bgr, cv::Scalar(60, 215, 20), cv::Scalar(100, 255, 60), green);
  EXPECT_GT(cv::countNonZero(green), 10);

  aw::test::ExpectMatchesGolden(bgr, "viewport_bundled_clip.png");
}

// The same view twice gives the same pixels (what makes a golden image possible at all), and a
// different layer choice gives different ones.
TEST(ReportGolden, ViewRendererIsDeterministicAndFollowsTheLayers) {
  const aw::FrameResultPtr frame = BundledFrame(3);
  ASSERT_TRUE(frame);
  aw::ui::OsmesaTarget target(cv::Size(700, 560));
  aw::ui::ViewRenderer views(&target);
  aw::ui::UiState s = aw::ui::DefaultUiState();
  s.frame_count = 300;
  s.current_frame = 3;
  const aw::ui::ShownFramePtr shown = aw::ui::MakeShownFrame(frame, 1, true);
  const cv::Mat a = views.Canvas(s, *shown, cv::Size(320, 240));
  const cv::Mat b = views.Canvas(s, *shown, cv::Size(320, 240));
  ASSERT_EQ(a.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  for (aw::ui::LayerState& l : s.layers) l.visible = false;
  const cv::Mat plain = views.Canvas(s, *shown, cv::Size(320, 240));
  EXPECT_GT(cv::norm(a, plain, cv::NORM_L1), 1000.0);
  // With no layer the canvas is the frame itself, downscaled: close to the gray image.
  cv::Mat small, gray;
  cv::resize(frame->gray, small, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
  cv::cvtColor(plain, gray, cv::COLOR_BGR2GRAY);
  cv::Mat d;
  cv::absdiff(small, gray, d);
  EXPECT_LT(cv::mean(d)[0], 20.0);
}

}  // namespace
