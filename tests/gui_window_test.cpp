// The real GLFW window: `aerowatch gui CLIP --quit-after-frames N --screenshot FILE` under
// xvfb-run (skipped when xvfb-run is not installed), and the no-display error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"

namespace {

std::string MakeClip(const aw::test::TempDir& dir, int frames) {
  const std::string path = dir / "clip.mp4";
  aw::VideoWriter writer(path, 640, 360);
  cv::Mat frame(360, 640, CV_8UC3);
  for (int k = 0; k < frames; ++k) {
    frame.setTo(cv::Scalar(60, 90, 70));
    cv::circle(frame, cv::Point(40 + 10 * k, 180), 20, cv::Scalar(240, 240, 240), cv::FILLED);
    writer.Write(frame);
  }
  writer.Close();
  return path;
}

TEST(GuiWindow, NoDisplayIsAOneLineErrorWithItsExitCode) {
  // RunAerowatch inherits our environment; run the binary with DISPLAY unset explicitly.
  const std::string cmd =
      "env -u DISPLAY -u WAYLAND_DISPLAY " + aw::test::ShellQuote(AW_BINARY) + " gui";
  const aw::test::CommandResult r = aw::test::RunShell(cmd);
  const std::string& out = r.output;
  EXPECT_EQ(r.exit_code, 7) << out;
  EXPECT_NE(out.find("no display"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

// The latency bench mode runs the tool headless (OSMesa, no display needed) and reports the
// slider-to-redraw latency; the numbers themselves are never asserted.
TEST(GuiWindow, LatencyBenchRunsHeadlessWithoutADisplay) {
  aw::test::TempDir dir("gui-bench");
  const std::string clip = MakeClip(dir, 10);
  const std::string json = dir / "latency.json";
  const auto r = aw::test::RunAerowatch("gui " + aw::test::ShellQuote(clip) +
                                        " --bench-latency 3 --bench-interval 0 --bench-frame 5"
                                        " --bench-json " +
                                        aw::test::ShellQuote(json));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("median"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("on frame 5 of a 640x360 video, window 1280x800"), std::string::npos)
      << r.output;
  const std::string j = aw::ReadFileText(json);
  EXPECT_NE(j.find("\"changes\": 3"), std::string::npos) << j;
  EXPECT_NE(j.find("\"p95_ms\""), std::string::npos) << j;
  // Without a clip it is a one-line usage error.
  const auto bad = aw::test::RunAerowatch("gui --bench-latency 3");
  EXPECT_EQ(bad.exit_code, aw::ToInt(aw::ExitCode::kUsage)) << bad.output;
}

TEST(GuiWindow, ScreenshotOfTheRealWindowUnderXvfb) {
  if (std::string(AW_XVFB_RUN).empty()) GTEST_SKIP() << "xvfb-run not installed";
  aw::test::TempDir dir("gui");
  const std::string clip = MakeClip(dir, 12);
  // A clean first run at both sizes the issue names (the default window is 1280x800).
  for (const cv::Size size : {cv::Size(1280, 800), cv::Size(1920, 1080)}) {
    const std::string shot = dir / ("window_" + std::to_string(size.width) + ".png");
    // Under the asan preset, leak checking is off for this one process: the X/GLX/Mesa driver
    // stack keeps process-lifetime allocations that LeakSanitizer cannot attribute (no frame
    // pointers). Memory errors are still caught, and our own views are leak-checked through the
    // headless OSMesa tests.
    std::string cmd = "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" " +
                      aw::test::ShellQuote(AW_XVFB_RUN) + " -a -s '-screen 0 1920x1080x24' " +
                      aw::test::ShellQuote(AW_BINARY) + " gui " + aw::test::ShellQuote(clip) +
                      " --quit-after-frames 8 --screenshot " + aw::test::ShellQuote(shot);
    if (size.width != 1280)
      cmd += " --width " + std::to_string(size.width) + " --height " + std::to_string(size.height);
    const aw::test::CommandResult r = aw::test::RunShell(cmd);
    const std::string& out = r.output;
    ASSERT_EQ(r.exit_code, 0) << out;
    const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << out;
    EXPECT_EQ(img.cols, size.width);
    EXPECT_EQ(img.rows, size.height);
    // The clip is on screen in colour: its background BGR (60, 90, 70) -- green above blue and
    // red, which a gray frame never shows -- over a large part of the window.
    cv::Mat near_bg;
    cv::inRange(img, cv::Scalar(48, 78, 58), cv::Scalar(72, 102, 82), near_bg);
    EXPECT_GT(cv::countNonZero(near_bg), size.area() / 10)
        << "the colour frame is not in the window";
    cv::Scalar mean, stddev;
    cv::meanStdDev(img, mean, stddev);
    EXPECT_GT(stddev[0], 10.0);
  }
}

}  // namespace
