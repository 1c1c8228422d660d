// The analysis tool on the real pipeline (VideoSource + Pipeline + Tracker), headless through
// OSMesa: live threshold changes, only downstream stages rerunning, the warning banner, and the
// slider-to-redraw latency (measured and reported, never asserted).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"
#include "tests/ui_support.hpp"
#include "ui/osmesa_target.hpp"

namespace {

using aw::ui::App;
using aw::ui::Layer;

// A camera panning over a fixed texture (2 px/frame to the right) with a bright 14x10 box
// flying across: a moving object on a moving background, seeded.
std::string MakePanClip(const aw::test::TempDir& dir, cv::Size size, int frames) {
  const std::string path = dir / "pan.mkv";
  aw::VideoWriterOptions o;
  o.codec = "ffv1";  // lossless: the test sees exactly what it drew
  o.gray = true;
  aw::VideoWriter w(path, size.width, size.height, o);
  cv::RNG rng(11);
  cv::Mat small(size.height / 6 + 2, size.width / 6 + 40, CV_8U);
  rng.fill(small, cv::RNG::UNIFORM, 30, 220);
  cv::Mat world;
  cv::resize(small, world, cv::Size(small.cols * 6, small.rows * 6), 0, 0, cv::INTER_CUBIC);
  cv::Mat frame;
  for (int k = 0; k < frames; ++k) {
    world(cv::Rect(2 * k, 0, size.width, size.height)).copyTo(frame);
    cv::rectangle(frame, cv::Rect(size.width / 4 + 9 * k, size.height / 3, 14, 10), cv::Scalar(255),
                  cv::FILLED);
    w.Write(frame);
  }
  w.Close();
  return path;
}

class UiPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new aw::test::TempDir("ui-pipeline");
    clip_ = MakePanClip(*dir_, cv::Size(1280, 720), 16);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    target_ = std::make_unique<aw::ui::OsmesaTarget>(cv::Size(1280, 800));
    app_ = std::make_unique<App>(target_.get());
    ASSERT_TRUE(app_->Open(clip_)) << app_->state().status;
  }
  aw::FrameResultPtr Current() {
    EXPECT_TRUE(app_->WaitForCurrent(30));
    app_->RunFrame(1.0 / 60);
    return app_->shown()->result;
  }
  static aw::test::TempDir* dir_;
  static std::string clip_;
  std::unique_ptr<aw::ui::OsmesaTarget> target_;
  std::unique_ptr<App> app_;
};
aw::test::TempDir* UiPipeline::dir_ = nullptr;
std::string UiPipeline::clip_;

TEST_F(UiPipeline, ThresholdChangeChangesTheCurrentFramesDetectionsOnly) {
  app_->Apply(aw::ui::cmd::Seek{8});
  app_->Apply(aw::ui::cmd::SetParam{"detect.threshold_mode", 0});  // fixed
  app_->Apply(aw::ui::cmd::SetParam{"detect.threshold", 40});
  const aw::FrameResultPtr low = Current();
  ASSERT_EQ(low->frame_index, 8);
  ASSERT_TRUE(low->homography.ok) << low->homography.reason;
  ASSERT_FALSE(low->detection.detections.empty());
  const int low_mask = cv::countNonZero(low->detection.mask_raw);

  app_->Apply(aw::ui::cmd::SetParam{"detect.threshold", 254});  // what the slider emits
  const aw::FrameResultPtr high = Current();
  ASSERT_EQ(high->frame_index, 8);
  EXPECT_LT(cv::countNonZero(high->detection.mask_raw), low_mask);
  EXPECT_LT(high->detection.detections.size(), low->detection.detections.size());
  // Only the detection stage reran: same features and homography, same frame buffers.
  EXPECT_EQ(high->features.kept_curr_px, low->features.kept_curr_px);
  EXPECT_EQ(high->homography.inliers, low->homography.inliers);
  EXPECT_EQ(high->gray.data, low->gray.data);
  EXPECT_TRUE(cv::Matx33d(high->homography.curr_from_prev) == low->homography.curr_from_prev);
}

TEST_F(UiPipeline, SliderToRedrawLatencyAt1280x720) {
  app_->Apply(aw::ui::cmd::Seek{8});
  (void)Current();
  std::vector<double> ms;
  for (int i = 0; i < 12; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    app_->Apply(aw::ui::cmd::SetParam{"detect.adaptive_k", 3.0 + 0.5 * i});
    const auto version = app_->params_version();
    // UI frames until the redrawn frame is the new result (what an analyst sees).
    // The window's loop: wait (at most App::kPaceWait_s) for the worker, then draw.
    while (true) {
      app_->Pace();
      app_->RunFrame(1.0 / 60);
      const auto s = app_->shown();
      if (s && s->params_version == version && s->result->frame_index == 8) break;
      ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30));
    }
    (void)target_->ReadPixels();  // the pixels are there
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  // For scale: one UI frame (all panels, 1280x800, llvmpipe) with nothing to recompute.
  std::vector<double> frame_ms;
  for (int i = 0; i < 9; ++i) {
    const auto f0 = std::chrono::steady_clock::now();
    app_->RunFrame(1.0 / 60);
    frame_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f0).count());
  }
  std::sort(frame_ms.begin(), frame_ms.end());
  std::printf("one UI frame (no recompute): median %.1f ms\n", frame_ms[frame_ms.size() / 2]);
  const double median = ms[ms.size() / 2];
  const double p95 = ms[static_cast<size_t>(0.95 * static_cast<double>(ms.size() - 1))];
  std::printf(
      "slider-to-redraw latency, 1280x720 detect.* change, incl. one 1280x800 UI frame: "
      "median %.1f ms, p95 %.1f ms, max %.1f ms (n=%zu)\n",
      median, p95, ms.back(), ms.size());
  RecordProperty("latency_median_ms", std::to_string(median));
  RecordProperty("latency_p95_ms", std::to_string(p95));
  EXPECT_EQ(ms.size(), 12u);
}

TEST_F(UiPipeline, TheMaskLayerShowsThePipelinesMask) {
  app_->Apply(aw::ui::cmd::Seek{8});
  app_->Apply(aw::ui::cmd::SetParam{"detect.threshold_mode", 0});
  app_->Apply(aw::ui::cmd::SetParam{"detect.threshold", 40});
  (void)Current();
  app_->RunFrame(1.0 / 60);
  const cv::Mat with_mask = target_->ReadPixels();
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kMask, false, 0.55f});
  app_->RunFrame(1.0 / 60);
  const cv::Mat without = target_->ReadPixels();
  EXPECT_GT(aw::test::MeanAbsDiff(with_mask, without), 0.0);
}

// On the bundled clip (an approaching aircraft with a crossing distractor), with the defaults
// (the README's quick start warns once there): the frame of the first warning shows the banner
// and the red border. Writes screenshots at 1280x800 and 1920x1080 when
// AW_UI_SCREENSHOTS names a folder.
TEST(UiBundledClip, FirstWarningFrameShowsBannerAndRedBorder) {
  const std::string clip = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  if (!std::filesystem::exists(clip)) GTEST_SKIP() << clip << " not available";
  for (const cv::Size size : {cv::Size(1280, 800), cv::Size(1920, 1080)}) {
    aw::ui::OsmesaTarget target(size);
    App app(&target);
    ASSERT_TRUE(app.Open(clip)) << app.state().status;
    // Let the tracking pass run through the clip.
    const auto t0 = std::chrono::steady_clock::now();
    std::shared_ptr<const aw::ui::ClipHistory> h;
    while (true) {
      h = app.session()->History();
      if (h && h->frames_done >= h->frame_count && h->params_version == app.params_version()) break;
      ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(300));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    int first_warning = -1;
    int track_id = -1;
    for (const auto& t : h->tracks)
      if (t.first_warning_frame >= 0 &&
          (first_warning < 0 || t.first_warning_frame < first_warning)) {
        first_warning = t.first_warning_frame;
        track_id = t.id;
      }
    ASSERT_GE(first_warning, 0) << "the defaults warn once on the bundled clip";
    app.Apply(aw::ui::cmd::SelectTrack{track_id});
    app.Apply(aw::ui::cmd::Seek{first_warning});
    ASSERT_TRUE(app.WaitForCurrent(60));
    app.RunFrame(1.0 / 60);
    app.RunFrame(1.0 / 60);
    ASSERT_TRUE(app.shown()->result->tracks);
    EXPECT_GT(app.shown()->result->tracks->warnings, 0);
    const cv::Mat px = target.ReadPixels();
    // Red border: the canvas's left edge column is the warning red.
    const auto& v = app.viewport();
    const cv::Vec4b edge = px.at<cv::Vec4b>(static_cast<int>((v.canvas_min.y + v.canvas_max.y) / 2),
                                            static_cast<int>(v.canvas_min.x) + 1);
    EXPECT_GT(edge[0], 200);
    EXPECT_LT(edge[1], 60);
    // Why: features, difference, mask and rectangles are all on the frame of the warning.
    const aw::FrameResultPtr warn = app.shown()->result;
    EXPECT_GT(warn->features.total(), 0);
    EXPECT_FALSE(warn->detection.diff.empty());
    EXPECT_GT(cv::countNonZero(warn->detection.mask), 0);
    EXPECT_FALSE(warn->detection.detections.empty());
    if (const char* out = std::getenv("AW_UI_SCREENSHOTS")) {
      cv::Mat bgr;
      cv::cvtColor(px, bgr, cv::COLOR_RGBA2BGR);
      cv::imwrite(std::string(out) + "/warning_" + std::to_string(size.width) + "x" +
                      std::to_string(size.height) + ".png",
                  bgr);
      app.Apply(aw::ui::cmd::SetSideBySide{true, Layer::kMask});
      app.Apply(aw::ui::cmd::SetLayer{Layer::kDifference, true, 0.6f});
      app.RunFrame(1.0 / 60);
      cv::cvtColor(target.ReadPixels(), bgr, cv::COLOR_RGBA2BGR);
      cv::imwrite(std::string(out) + "/side_by_side_" + std::to_string(size.width) + "x" +
                      std::to_string(size.height) + ".png",
                  bgr);
      if (size.width == 1280) {
        // The side panel's other tabs (tab headers at y = 61 in this layout).
        const std::pair<const char*, float> tabs[] = {
            {"parameters", 1015.0f}, {"tracks", 1088.0f}, {"inspector", 1158.0f}};
        for (const auto& [name, x] : tabs) {
          aw::test::Click(&app, ImVec2(x, 61));
          app.RunFrame(1.0 / 60);
          cv::cvtColor(target.ReadPixels(), bgr, cv::COLOR_RGBA2BGR);
          cv::imwrite(std::string(out) + "/tab_" + name + ".png", bgr);
        }
      }
    }
    if (size.width != 1280) continue;
    // Move the threshold: the mask of this frame changes at once, and once the tracking pass
    // has rerun with it, so does the warning.
    const int mask_before = cv::countNonZero(warn->detection.mask);
    const double p_before = [&] {
      for (const auto& t : warn->tracks->tracks)
        if (t.id == track_id) return t.probability;
      return -1.0;
    }();
    app.Apply(aw::ui::cmd::SetSideBySide{false, Layer::kMask});
    // The threshold in force here is the adaptive floor: raise it by half.
    const double thr_before = warn->detection.threshold_used;
    app.Apply(aw::ui::cmd::SetParam{"detect.adaptive_min_threshold", std::round(thr_before * 1.5)});
    ASSERT_TRUE(app.WaitForCurrent(60));
    app.RunFrame(1.0 / 60);
    const aw::FrameResultPtr moved = app.shown()->result;
    EXPECT_NE(cv::countNonZero(moved->detection.mask), mask_before);
    const auto t1 = std::chrono::steady_clock::now();
    while (true) {
      h = app.session()->History();
      if (h && h->frames_done >= h->frame_count && h->params_version == app.params_version()) break;
      ASSERT_LT(std::chrono::steady_clock::now() - t1, std::chrono::seconds(300));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    app.Apply(aw::ui::cmd::RerunFrom{first_warning});  // pick up the tracks of the new pass
    ASSERT_TRUE(app.WaitForCurrent(60));
    app.RunFrame(1.0 / 60);
    app.RunFrame(1.0 / 60);
    const aw::FrameResultPtr after = app.shown()->result;
    ASSERT_TRUE(after->tracks);
    double p_after = -1;
    for (const auto& t : after->tracks->tracks)
      if (t.id == track_id) p_after = t.probability;
    EXPECT_TRUE(after->tracks->warnings != warn->tracks->warnings || p_after != p_before)
        << "the warning did not change with the threshold";
    std::printf(
        "threshold %.0f -> %.0f at frame %d: mask %d -> %d px, warnings %d -> %d, "
        "track #%d p %.2f -> %.2f\n",
        thr_before, moved->detection.threshold_used, first_warning + 1, mask_before,
        cv::countNonZero(moved->detection.mask), warn->tracks->warnings, after->tracks->warnings,
        track_id, p_before, p_after);
    if (const char* out = std::getenv("AW_UI_SCREENSHOTS")) {
      cv::Mat bgr;
      cv::cvtColor(target.ReadPixels(), bgr, cv::COLOR_RGBA2BGR);
      cv::imwrite(std::string(out) + "/threshold_moved_1280x800.png", bgr);
    }
  }
}

}  // namespace
