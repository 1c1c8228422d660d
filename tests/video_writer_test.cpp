// VideoWriter: files appear only when closed, and what is written reads back (sequentially,
// with OpenCV's FFmpeg reader as an independent decoder) with the right count, size and content.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>

#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/error.hpp"
#include "core/video/video_writer.hpp"
#include "tests/frame_code.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;

// Reads every frame sequentially and returns the decoded frame codes.
std::vector<int> ReadCodes(const std::string& path, cv::Size* size) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  EXPECT_TRUE(cap.isOpened()) << path;
  std::vector<int> codes;
  cv::Mat bgr, gray;
  while (cap.read(bgr)) {
    *size = bgr.size();
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    codes.push_back(test::ReadFrameCode(gray));
  }
  return codes;
}

void RoundTrip(const std::string& name, const VideoWriterOptions& opts, int w, int h, bool gray) {
  test::TempDir dir("video_writer");
  const std::string path = dir / name;
  const int n = 40;
  {
    VideoWriter writer(path, w, h, opts);
    cv::Mat frame(h, w, gray ? CV_8UC1 : CV_8UC3);
    for (int i = 0; i < n; ++i) {
      test::DrawFrameCode(i * 7 + 3, frame);
      writer.Write(frame);
      EXPECT_FALSE(fs::exists(path)) << "file visible before Close()";
    }
    EXPECT_EQ(writer.frames_written(), n);
    writer.Close();
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1)
      << "temporary file left behind";
  cv::Size size;
  const std::vector<int> codes = ReadCodes(path, &size);
  ASSERT_EQ(static_cast<int>(codes.size()), n) << name;
  EXPECT_EQ(size, cv::Size(w, h));
  for (int i = 0; i < n; ++i) EXPECT_EQ(codes[i], i * 7 + 3) << name << " frame " << i;
}

TEST(VideoWriter, H264WithBFramesRoundTrips) {
  VideoWriterOptions o;
  o.b_frames = 3;
  o.gop_frames = 12;
  RoundTrip("a.mp4", o, 160, 120, false);
}

TEST(VideoWriter, H264OddSizeAndGrayRoundTrip) {
  RoundTrip("odd.mp4", {}, 161, 119, false);
  VideoWriterOptions o;
  o.gray = true;
  RoundTrip("gray.mkv", o, 160, 120, true);
}

TEST(VideoWriter, H264TenBitRoundTrips) {
  VideoWriterOptions o;
  o.bit_depth = 10;
  RoundTrip("ten.mkv", o, 160, 120, false);
}

TEST(VideoWriter, MjpegAviAndFfv1MkvRoundTrip) {
  VideoWriterOptions m;
  m.codec = "mjpeg";
  RoundTrip("m.avi", m, 160, 120, false);
  VideoWriterOptions f;
  f.codec = "ffv1";
  f.gray = true;
  RoundTrip("f.mkv", f, 160, 120, true);
}

TEST(VideoWriter, ErrorsNameThePath) {
  test::TempDir dir("video_writer");
  auto expect_error = [](const std::function<void()>& f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "expected aw::Error containing " << needle;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kOutputError);
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error([&] { VideoWriter w(dir / "x.webm", 64, 64); }, "x.webm");
  expect_error([&] { VideoWriter w(dir / "no/such/dir/x.mp4", 64, 64); }, "x.mp4");
  VideoWriterOptions m;
  m.codec = "mjpeg";
  m.bit_depth = 10;
  expect_error([&] { VideoWriter w(dir / "y.avi", 64, 64, m); }, "y.avi");
  expect_error(
      [&] {
        VideoWriter w(dir / "z.mp4", 64, 64);
        w.Write(cv::Mat(32, 32, CV_8UC3, cv::Scalar::all(0)));
      },
      "z.mp4");
  expect_error(
      [&] {
        VideoWriter w(dir / "t.mp4", 64, 64);
        cv::Mat f(64, 64, CV_8UC3, cv::Scalar::all(0));
        w.Write(f, 1.0);
        w.Write(f, 0.5);
      },
      "t.mp4");
  // No temporary files are left behind by the failed writers.
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

TEST(VideoWriter, FullDiskGivesAnErrorAndNoFileUnderTheFinalName) {
  // A file size limit stands in for a full disk: writes beyond it fail with EFBIG.
  test::TempDir dir("video_writer");
  const std::string path = dir / "full.mkv";
  struct rlimit old_limit {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 256 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    VideoWriterOptions o;
    o.codec = "ffv1";  // lossless: noise frames stay large
    VideoWriter w(path, 320, 240, o);
    cv::Mat noise(240, 320, CV_8UC3);
    for (int i = 0; i < 40; ++i) {
      cv::randu(noise, 0, 256);
      w.Write(noise);
    }
    w.Close();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kOutputError);
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(message.find(path), std::string::npos) << "no error naming the path: " << message;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 0)
      << "temporary file left behind";
}

}  // namespace
}  // namespace aw
