// The real GLFW window: `aerowatch gui CLIP --quit-after-frames N --screenshot FILE` under
// xvfb-run (skipped when xvfb-run is not installed), and the no-display error.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = ::pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 7) << out;
  EXPECT_NE(out.find("no display"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

TEST(GuiWindow, ScreenshotOfTheRealWindowUnderXvfb) {
  if (std::string(AW_XVFB_RUN).empty()) GTEST_SKIP() << "xvfb-run not installed";
  aw::test::TempDir dir("gui");
  const std::string clip = MakeClip(dir, 12);
  const std::string shot = dir / "window.png";
  // Under the asan preset, leak checking is off for this one process: the X/GLX/Mesa driver
  // stack keeps process-lifetime allocations that LeakSanitizer cannot attribute (no frame
  // pointers). Memory errors are still caught, and our own views are leak-checked through the
  // headless OSMesa tests.
  const std::string cmd = "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" " +
                          aw::test::ShellQuote(AW_XVFB_RUN) + " -a -s '-screen 0 1920x1080x24' " +
                          aw::test::ShellQuote(AW_BINARY) + " gui " + aw::test::ShellQuote(clip) +
                          " --quit-after-frames 8 --screenshot " + aw::test::ShellQuote(shot) +
                          " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = ::pclose(p);
  ASSERT_EQ(WEXITSTATUS(status), 0) << out;
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << out;
  EXPECT_EQ(img.cols, 1280);
  EXPECT_EQ(img.rows, 800);
  // The clip is on screen: the viewport shows its background's luma (0.299 R + 0.587 G +
  // 0.114 B = 81) over a large area.
  cv::Mat near_bg;
  cv::inRange(img, cv::Scalar(74, 74, 74), cv::Scalar(88, 88, 88), near_bg);
  EXPECT_GT(cv::countNonZero(near_bg), 100000) << "the frame is not in the window";
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  EXPECT_GT(stddev[0], 10.0);
}

}  // namespace
