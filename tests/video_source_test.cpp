// VideoSource: frame-exact random access on clips whose frames carry their own index in their
// pixels, timestamps (VFR, missing fps), sizes, bit depths, image folders, bad inputs, and the
// real clips (assets/clips/real).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/error.hpp"
#include "core/video/video_source.hpp"
#include "core/video/video_writer.hpp"
#include "tests/frame_code.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;
using test::ReadFrameCode;

// Writes `n` coded frames (frame i shows code i) and returns the path.
std::string MakeClip(const std::string& path, const VideoWriterOptions& o, int w, int h, int n,
                     int type = CV_8UC3, const std::function<double(int)>& pts = {}) {
  VideoWriter writer(path, w, h, o);
  cv::Mat frame(h, w, type);
  for (int i = 0; i < n; ++i) {
    test::DrawFrameCode(i, frame);
    writer.Write(frame, pts ? pts(i) : -1.0);
  }
  writer.Close();
  return path;
}

// Reads 200 seeded random indices (mixing forward and backward jumps, single steps and
// repeats) and asserts each frame is exactly the one asked for.
void ExpectRandomAccessExact(const std::string& path, int n, const VideoSourceOptions& so = {}) {
  VideoSource src(path, so);
  ASSERT_EQ(src.info().frame_count, n) << path;
  std::mt19937 rng(20260);
  std::uniform_int_distribution<int> any(0, n - 1);
  int64_t prev = 0;
  int backward = 0, forward = 0;
  for (int k = 0; k < 200; ++k) {
    int64_t idx;
    const int mode = k % 4;
    if (mode == 0)
      idx = any(rng);
    else if (mode == 1)
      idx = std::max<int64_t>(0, prev - 1);
    else if (mode == 2)
      idx = std::min<int64_t>(n - 1, prev + 1);
    else
      idx = any(rng);
    if (idx < prev) ++backward;
    if (idx > prev) ++forward;
    const Frame f = src.Read(idx);
    ASSERT_EQ(f.index, idx);
    ASSERT_EQ(f.gray.type(), CV_8UC1);
    ASSERT_EQ(f.gray.cols, src.info().width_px);
    ASSERT_EQ(f.gray.rows, src.info().height_px);
    ASSERT_FALSE(f.corrupt) << path << " frame " << idx;
    ASSERT_EQ(ReadFrameCode(f.gray), idx) << path << " read #" << k;
    prev = idx;
  }
  EXPECT_GT(backward, 40);
  EXPECT_GT(forward, 40);
}

std::string ErrorOf(const std::function<void()>& f, ExitCode code = ExitCode::kInputError) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "expected aw::Error";
  return {};
}

void ExpectOpenError(const std::string& path, const std::string& needle) {
  const std::string msg = ErrorOf([&] { VideoSource s(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find(needle), std::string::npos) << "'" << needle << "' not in: " << msg;
}

bool HaveFfmpegCli() {
  return std::system("command -v ffmpeg > /dev/null 2>&1") == 0;
}

TEST(VideoSource, H264WithBFramesIsFrameExact) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.b_frames = 3;
  o.gop_frames = 25;
  for (const char* name : {"bf.mp4", "bf.mkv", "bf.mov"}) {
    const std::string path = MakeClip(dir / name, o, 160, 120, 120);
    ExpectRandomAccessExact(path, 120);
    VideoSource src(path);
    EXPECT_EQ(src.info().codec, "h264");
    EXPECT_NEAR(src.info().fps, 30.0, 1e-6) << name;
    EXPECT_FALSE(src.info().fps_assumed);
    EXPECT_FALSE(src.info().variable_frame_rate) << name;
    EXPECT_NEAR(src.info().duration_s, 4.0, 0.04) << name;
    EXPECT_NEAR(src.Read(90).time_s, 3.0, 0.002) << name;
  }
}

TEST(VideoSource, SmallCacheStillExact) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.b_frames = 2;
  o.gop_frames = 30;
  const std::string path = MakeClip(dir / "c.mp4", o, 160, 120, 90);
  VideoSourceOptions so;
  so.cache_frames = 2;
  ExpectRandomAccessExact(path, 90, so);
  so.cache_frames = 64;
  so.cache_bytes = 1;  // at most one frame kept
  ExpectRandomAccessExact(path, 90, so);
}

TEST(VideoSource, MjpegAviIsFrameExact) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.codec = "mjpeg";
  const std::string path = MakeClip(dir / "m.avi", o, 160, 120, 90);
  ExpectRandomAccessExact(path, 90);
  VideoSource src(path);
  EXPECT_EQ(src.info().codec, "mjpeg");
  EXPECT_NEAR(src.info().fps, 30.0, 1e-6);
}

TEST(VideoSource, PngFolderIsFrameExactAndReportsGaps) {
  test::TempDir dir("video_source");
  cv::Mat frame(120, 160, CV_8UC1);
  const int n = 80;
  for (int i = 0; i < n; ++i) {
    test::DrawFrameCode(i, frame);
    // Numbers 10.., with 3 numbers missing after the 40th image; zero padding varies.
    const int number = 10 + i + (i >= 40 ? 3 : 0);
    char name[64];
    std::snprintf(name, sizeof(name), i % 2 ? "img_%05d.png" : "img_%d.png", number);
    ASSERT_TRUE(cv::imwrite(dir / name, frame));
  }
  std::ofstream(dir / "notes.txt") << "not an image";
  std::ofstream(dir / "Thumbs.db") << "x";
  ExpectRandomAccessExact(dir.path(), n);
  VideoSource src(dir.path());
  const VideoInfo& v = src.info();
  EXPECT_EQ(v.kind, SourceKind::kImages);
  EXPECT_EQ(v.codec, "png");
  EXPECT_EQ(v.width_px, 160);
  EXPECT_EQ(v.height_px, 120);
  EXPECT_EQ(v.first_number, 10);
  EXPECT_EQ(v.missing_numbers, 3);
  EXPECT_EQ(v.gaps, "50-52");
  EXPECT_EQ(v.ignored_files, 2);
  EXPECT_TRUE(v.fps_assumed);
  // Times follow the numbers, so a gap shows as a longer interval.
  EXPECT_NEAR(src.Read(39).time_s, 39 / 30.0, 1e-9);
  EXPECT_NEAR(src.Read(40).time_s, 43 / 30.0, 1e-9);
}

// Entries that are not numbered images are skipped and named; a numbered image whose header
// cannot be read keeps its number as a corrupt (black) frame, so later images keep theirs; the
// run's note says both.
TEST(VideoSource, UnreadableImagesKeepTheirNumbersAndSkippedEntriesAreNamed) {
  test::TempDir dir("video_source_odd");
  for (int i = 1; i <= 4; ++i)
    ASSERT_TRUE(cv::imwrite(dir / ("f_" + std::to_string(i) + ".png"),
                            cv::Mat(24, 32, CV_8UC1, cv::Scalar(50 * i))));
  std::ofstream(dir / "f_2.png", std::ios::trunc) << "not a png";  // number 2: unreadable
  std::ofstream(dir / "notes.txt") << "x";
  std::filesystem::create_directories(dir / "sub");
  VideoSource src(dir.path());
  const VideoInfo& v = src.info();
  EXPECT_EQ(v.frame_count, 4);
  EXPECT_EQ(v.width_px, 32);
  EXPECT_EQ(v.unreadable_images, 1);
  EXPECT_EQ(v.ignored_files, 2);
  std::vector<std::string> ignored = v.ignored_examples;
  std::sort(ignored.begin(), ignored.end());
  EXPECT_EQ(ignored, (std::vector<std::string>{"notes.txt (not an image file)", "sub (a folder)"}));
  EXPECT_FALSE(src.Read(0).corrupt);
  EXPECT_TRUE(src.Read(1).corrupt);
  EXPECT_EQ(src.Read(2).gray.at<uint8_t>(0, 0), 150);  // image 3 is frame 2, not frame 1
  EXPECT_FALSE(src.Read(2).corrupt);
  const std::vector<std::string> notes = SourceNotes(v);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("skipped 2 entries that are not numbered images: "), std::string::npos)
      << notes[0];
  EXPECT_NE(notes[0].find("sub (a folder)"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("notes.txt (not an image file)"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("1 image cannot be read, kept at its number as a decode_error frame: "
                          "f_2.png ("),
            std::string::npos)
      << notes[1];
  // No readable image at all: refused, naming the first.
  test::TempDir bad("video_source_bad");
  std::ofstream(bad / "a_1.png") << "garbage";
  try {
    VideoSource none(bad.path());
    ADD_FAILURE() << "must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no image can be read (image a_1.png: "),
              std::string::npos)
        << e.what();
  }
}

// A display rotation is reported and noted; the frames stay as stored.
TEST(VideoSource, RotationMetadataIsNotedAndFramesStayAsStored) {
  test::TempDir dir("video_source_rot");
  {
    VideoWriterOptions o;
    VideoWriter w(dir / "plain.mp4", 64, 48, o);
    cv::Mat f(48, 64, CV_8UC1, cv::Scalar(90));
    for (int i = 0; i < 5; ++i) w.Write(f);
    w.Close();
  }
  const std::string cmd = "ffmpeg -v error -y -i " + test::ShellQuote(dir / "plain.mp4") +
                          " -c copy -metadata:s:v:0 rotate=90 " +
                          test::ShellQuote(dir / "rotated.mp4");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  VideoSource plain(dir / "plain.mp4"), rotated(dir / "rotated.mp4");
  EXPECT_EQ(plain.info().rotation_deg, 0);
  EXPECT_TRUE(SourceNotes(plain.info()).empty());
  EXPECT_NE(rotated.info().rotation_deg, 0);
  EXPECT_EQ(rotated.info().width_px, 64);  // as stored
  EXPECT_EQ(rotated.Read(0).gray.cols, 64);
  const std::vector<std::string> notes = SourceNotes(rotated.info());
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find(std::to_string(rotated.info().rotation_deg) +
                          " deg clockwise rotation; frames are analysed as stored (not rotated)"),
            std::string::npos)
      << notes[0];
}

TEST(VideoSource, OtherImageFormatsOpen) {
  test::TempDir dir("video_source");
  cv::Mat frame(48, 64, CV_8UC3);
  for (const char* ext : {"jpg", "bmp", "tif"}) {
    const std::string sub = dir / ext;
    fs::create_directory(sub);
    for (int i = 0; i < 3; ++i) {
      test::DrawFrameCode(i + 5, frame);
      ASSERT_TRUE(cv::imwrite(sub + "/f" + std::to_string(i) + "." + ext, frame));
    }
    VideoSource src(sub);
    EXPECT_EQ(src.info().frame_count, 3) << ext;
    EXPECT_EQ(src.info().width_px, 64) << ext;
    EXPECT_EQ(src.info().height_px, 48) << ext;
    EXPECT_EQ(ReadFrameCode(src.Read(2).gray), 7) << ext;
  }
}

TEST(VideoSource, SequentialNextMatchesRandomAccess) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.b_frames = 3;
  o.gop_frames = 20;
  const std::string path = MakeClip(dir / "s.mp4", o, 160, 120, 70);
  for (int threads : {1, 2}) {
    VideoSourceOptions so;
    so.decode_threads = threads;
    VideoSource src(path, so);
    Frame f;
    int64_t count = 0;
    while (src.Next(&f)) {
      ASSERT_EQ(f.index, count);
      ASSERT_EQ(ReadFrameCode(f.gray), count);
      EXPECT_NEAR(f.time_s, static_cast<double>(count) / 30.0, 1e-6);
      ++count;
    }
    EXPECT_EQ(count, 70);
    src.Rewind(33);
    ASSERT_TRUE(src.Next(&f));
    EXPECT_EQ(ReadFrameCode(f.gray), 33);
  }
}

TEST(VideoSource, VariableFrameRateTimesComeFromPts) {
  test::TempDir dir("video_source");
  // Irregular intervals: 1/30 s, with every 7th interval four times as long.
  std::vector<double> t(60);
  for (int i = 1; i < 60; ++i) t[i] = t[i - 1] + (i % 7 == 0 ? 4.0 : 1.0) / 30.0;
  VideoWriterOptions o;
  o.b_frames = 2;
  o.gop_frames = 15;
  for (const char* name : {"vfr.mp4", "vfr.mkv"}) {
    const std::string path =
        MakeClip(dir / name, o, 160, 120, 60, CV_8UC3, [&](int i) { return t[i]; });
    VideoSource src(path);
    EXPECT_EQ(src.info().frame_count, 60) << name;
    EXPECT_TRUE(src.info().variable_frame_rate) << name;
    for (int i : {0, 6, 7, 8, 44, 13, 59, 1}) {
      const Frame f = src.Read(i);
      EXPECT_EQ(ReadFrameCode(f.gray), i) << name;
      EXPECT_NEAR(f.time_s, t[i], 0.0011) << name << " frame " << i;
      EXPECT_NEAR(src.TimeOf(i), t[i], 0.0011) << name;
    }
  }
}

TEST(VideoSource, RawH264WithoutContainerFpsIsAssumedAndExact) {
  if (!HaveFfmpegCli()) GTEST_SKIP() << "ffmpeg command line tool not installed";
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.b_frames = 3;
  o.gop_frames = 20;
  const std::string mp4 = MakeClip(dir / "in.mp4", o, 160, 120, 60);
  const std::string raw = dir / "out.h264";
  const std::string cmd = "ffmpeg -v error -y -i " + test::ShellQuote(mp4) +
                          " -c copy -bsf:v h264_mp4toannexb " + test::ShellQuote(raw);
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  VideoSource src(raw);
  EXPECT_TRUE(src.info().fps_assumed);
  EXPECT_GT(src.info().fps, 0.0);
  EXPECT_EQ(src.info().frame_count, 60);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> any(0, 59);
  for (int k = 0; k < 30; ++k) {
    const int i = k % 3 == 0 ? 59 - k : any(rng);
    const Frame f = src.Read(i);
    ASSERT_EQ(ReadFrameCode(f.gray), i);
    EXPECT_NEAR(f.time_s, i / src.info().fps, 1e-9);
  }
}

TEST(VideoSource, OddSizesAndTinyVideos) {
  test::TempDir dir("video_source");
  VideoWriterOptions x264;
  x264.b_frames = 2;
  x264.gop_frames = 10;
  VideoWriterOptions mjpeg;
  mjpeg.codec = "mjpeg";
  for (const auto& [name, o] : std::vector<std::pair<std::string, VideoWriterOptions>>{
           {"odd.mp4", x264}, {"odd.avi", mjpeg}}) {
    const std::string path = MakeClip(dir / name, o, 641, 479, 24);
    VideoSource src(path);
    EXPECT_EQ(src.info().width_px, 641) << name;
    EXPECT_EQ(src.info().height_px, 479) << name;
    for (int i : {23, 3, 12, 11, 0}) EXPECT_EQ(ReadFrameCode(src.Read(i).gray), i) << name;
  }
  // 1x1, one frame.
  VideoWriterOptions ffv1;
  ffv1.codec = "ffv1";
  ffv1.gray = true;
  const std::string one = dir / "one.mkv";
  {
    VideoWriter w(one, 1, 1, ffv1);
    w.Write(cv::Mat(1, 1, CV_8UC1, cv::Scalar(77)));
    w.Close();
  }
  VideoSource src(one);
  EXPECT_EQ(src.info().frame_count, 1);
  EXPECT_EQ(src.info().width_px, 1);
  const Frame f = src.Read(0);
  EXPECT_EQ(f.gray.at<uint8_t>(0, 0), 77);
  const std::string msg = ErrorOf([&] { src.Read(1); });
  EXPECT_NE(msg.find("frame 1"), std::string::npos) << msg;
}

TEST(VideoSource, GraySourcesKeepTheirLuma) {
  test::TempDir dir("video_source");
  cv::Mat noise(96, 128, CV_8UC1);
  cv::randu(noise, 0, 256);
  VideoWriterOptions o;
  o.codec = "ffv1";
  o.gray = true;
  const std::string path = dir / "gray.mkv";
  {
    VideoWriter w(path, 128, 96, o);
    for (int i = 0; i < 5; ++i) w.Write(noise + i);  // saturating add
    w.Close();
  }
  VideoSource src(path);
  EXPECT_EQ(src.info().pixel_format, "gray");
  EXPECT_EQ(src.info().bit_depth, 8);
  for (int i : {4, 0, 2}) {
    cv::Mat expect = noise + i;
    EXPECT_EQ(cv::norm(src.Read(i).gray, expect, cv::NORM_INF), 0.0) << i;
  }
  // Lossy gray H.264 too.
  VideoWriterOptions x;
  x.gray = true;
  ExpectRandomAccessExact(MakeClip(dir / "gray.mp4", x, 160, 120, 60, CV_8UC1), 60);
}

TEST(VideoSource, TenBitSourcesAreScaledToEightBits) {
  test::TempDir dir("video_source");
  cv::Mat deep(64, 80, CV_16UC1);
  cv::randu(deep, 0, 1024);
  VideoWriterOptions o;
  o.codec = "ffv1";
  o.gray = true;
  o.bit_depth = 10;
  const std::string path = dir / "ten.mkv";
  {
    VideoWriter w(path, 80, 64, o);
    w.Write(deep);
    w.Close();
  }
  VideoSource src(path);
  EXPECT_EQ(src.info().bit_depth, 10);
  const cv::Mat g = src.Read(0).gray;
  int bad = 0;
  for (int y = 0; y < deep.rows; ++y)
    for (int x = 0; x < deep.cols; ++x) {
      const int expect = (deep.at<uint16_t>(y, x) * 255 + 511) / 1023;
      if (std::abs(g.at<uint8_t>(y, x) - expect) > 0) ++bad;
    }
  EXPECT_EQ(bad, 0);
  // 10-bit 4:2:0 H.264 with B-frames, frame exact.
  VideoWriterOptions x;
  x.bit_depth = 10;
  x.b_frames = 2;
  x.gop_frames = 20;
  const std::string h = MakeClip(dir / "ten.mp4", x, 160, 120, 60);
  VideoSource hs(h);
  EXPECT_EQ(hs.info().pixel_format, "yuv420p10le");
  EXPECT_EQ(hs.info().bit_depth, 10);
  ExpectRandomAccessExact(h, 60);
}

TEST(VideoSource, GrayIsFullRangeLumaAndBgrIsOptional) {
  test::TempDir dir("video_source");
  cv::Mat bgr(64, 64, CV_8UC3);
  cv::randu(bgr, 0, 256);
  cv::GaussianBlur(bgr, bgr, cv::Size(9, 9), 3);  // smooth, so 4:2:0 chroma loses little
  VideoWriterOptions o;
  o.codec = "ffv1";
  const std::string path = dir / "c.mkv";
  {
    VideoWriter w(path, 64, 64, o);
    w.Write(bgr);
    w.Close();
  }
  VideoSourceOptions so;
  so.bgr = true;
  VideoSource src(path, so);
  const Frame f = src.Read(0);
  cv::Mat expect_gray;
  cv::cvtColor(bgr, expect_gray, cv::COLOR_BGR2GRAY);
  EXPECT_LE(cv::norm(f.gray, expect_gray, cv::NORM_INF), 2.0);
  ASSERT_EQ(f.bgr.type(), CV_8UC3);
  EXPECT_LE(cv::norm(f.bgr, bgr, cv::NORM_L1) / static_cast<double>(bgr.total() * 3), 3.0);
  VideoSource plain(path);
  EXPECT_TRUE(plain.Read(0).bgr.empty());
}

TEST(VideoSource, FramesYouHoldAreNeverOverwritten) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.gop_frames = 10;
  const std::string path = MakeClip(dir / "h.mp4", o, 160, 120, 40);
  VideoSourceOptions so;
  so.cache_frames = 2;
  VideoSource src(path, so);
  const Frame kept = src.Read(5);
  const cv::Mat copy = kept.gray.clone();
  for (int i = 0; i < 40; ++i) src.Read((i * 17) % 40);
  EXPECT_EQ(cv::norm(kept.gray, copy, cv::NORM_INF), 0.0);
  EXPECT_EQ(ReadFrameCode(kept.gray), 5);
}

TEST(VideoSource, TruncatedFileKeepsTheFramesBeforeTheCut) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.b_frames = 2;
  o.gop_frames = 10;
  const std::string path = MakeClip(dir / "t.mkv", o, 160, 120, 100);
  fs::resize_file(path, fs::file_size(path) / 2);
  VideoSource src(path);
  const int64_t n = src.info().frame_count;
  EXPECT_GT(n, 20);
  EXPECT_LT(n, 100);
  EXPECT_TRUE(src.info().truncated);
  // Frames well before the cut are exact.
  for (int64_t i = n - 10; i >= 0; i -= 7) EXPECT_EQ(ReadFrameCode(src.Read(i).gray), i);
  const std::string msg = ErrorOf([&] { src.Read(n + 5); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stops after frame " + std::to_string(n - 1)), std::string::npos) << msg;
  // An mp4 cut before its index (moov at the end) cannot be opened at all.
  const std::string mp4 = MakeClip(dir / "t.mp4", o, 160, 120, 30);
  fs::resize_file(mp4, fs::file_size(mp4) / 2);
  ExpectOpenError(mp4, "not a video");
}

TEST(VideoSource, CorruptFrameInTheMiddleIsFlagged) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.codec = "mjpeg";
  const std::string path = MakeClip(dir / "c.avi", o, 160, 120, 60);
  // Destroy the JPEG start marker of the 31st picture (frame 30).
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  size_t at = 0;
  int found = 0;
  for (size_t i = 0; i + 2 < bytes.size(); ++i) {
    if (static_cast<uint8_t>(bytes[i]) == 0xFF && static_cast<uint8_t>(bytes[i + 1]) == 0xD8 &&
        static_cast<uint8_t>(bytes[i + 2]) == 0xFF) {
      if (found++ == 30) {
        at = i;
        break;
      }
    }
  }
  ASSERT_GT(at, 0u);
  // Zero the whole picture up to the next one, so no decoder can make sense of it.
  const size_t next = bytes.find("\xFF\xD8\xFF", at + 3);
  ASSERT_NE(next, std::string::npos);
  for (size_t i = at; i + 16 < next; ++i) bytes[i] = 0;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  {
    VideoSource src(path);
    EXPECT_EQ(src.info().frame_count, 60);
    EXPECT_EQ(ReadFrameCode(src.Read(29).gray), 29);
    const Frame bad = src.Read(30);
    EXPECT_TRUE(bad.corrupt);
    EXPECT_EQ(bad.index, 30);
    EXPECT_EQ(ReadFrameCode(bad.gray), 29);  // the previous picture is held
    EXPECT_EQ(ReadFrameCode(src.Read(31).gray), 31);
  }
  {
    VideoSource src(path);  // random access straight to the damaged frame
    const Frame bad = src.Read(30);
    EXPECT_TRUE(bad.corrupt);
    const int code = ReadFrameCode(bad.gray);
    EXPECT_TRUE(code == 29 || code == 31 || code == 0) << code;
    EXPECT_FALSE(src.Read(45).corrupt);
  }
  VideoSource src(path);
  Frame f;
  int corrupt = 0, count = 0;
  while (src.Next(&f)) {
    if (f.corrupt)
      ++corrupt;
    else
      EXPECT_EQ(ReadFrameCode(f.gray), count);
    ++count;
  }
  EXPECT_EQ(count, 60);
  EXPECT_EQ(corrupt, 1);
}

// Overwrites `bytes` bytes at the middle of the file with seeded random bytes.
void DamageMiddle(const std::string& path, size_t bytes, unsigned seed) {
  std::string data;
  {
    std::ifstream in(path, std::ios::binary);
    data.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(data.size(), 2 * bytes);
  std::mt19937 rng(seed);
  for (size_t i = data.size() / 2; i < data.size() / 2 + bytes; ++i)
    data[i] = static_cast<char>(rng() & 0xFF);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << data;
}

TEST(VideoSource, FramesLostMidFileKeepTheirNumbersAsFlaggedGaps) {
  // A 13 s mkv (three clusters) whose middle is damaged: the demuxer skips the damaged clusters, so
  // their packets never arrive. Frames after the damage keep their numbers (from the timestamps);
  // the lost ones are flagged frames in their places, and the count stays what the file holds.
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  o.b_frames = 2;
  o.gop_frames = 12;
  const std::string path = MakeClip(dir / "lost.mkv", o, 160, 120, 400);
  DamageMiddle(path, 4096, 7);
  VideoSource src(path);
  EXPECT_EQ(src.info().frame_count, 400);
  EXPECT_GT(src.info().lost_frames, 0);
  EXPECT_FALSE(src.info().variable_frame_rate);
  Frame f;
  int64_t count = 0, flagged = 0, exact = 0;
  while (src.Next(&f)) {
    EXPECT_EQ(f.index, count);
    EXPECT_NEAR(f.time_s, static_cast<double>(count) / 30.0, 0.002) << count;
    if (f.corrupt) {
      ++flagged;
    } else {
      EXPECT_EQ(ReadFrameCode(f.gray), count);
      ++exact;
    }
    ++count;
  }
  EXPECT_EQ(count, 400);
  EXPECT_GE(flagged, src.info().lost_frames);
  EXPECT_GT(exact, 300);
  // Random access agrees: the frames after the damage are exact at their own numbers.
  for (int64_t i : {int64_t{399}, int64_t{390}, int64_t{5}, int64_t{380}}) {
    const Frame r = src.Read(i);
    ASSERT_FALSE(r.corrupt) << i;
    EXPECT_EQ(ReadFrameCode(r.gray), i);
  }
}

TEST(VideoSource, DamagedFilesNeverCrash) {
  // Random bytes overwritten inside the coded data of several containers: opening may be
  // refused with aw::Error; otherwise every frame can be asked for, sequentially and at
  // random, and the frame count never changes.
  test::TempDir dir("video_source");
  VideoWriterOptions x264;
  x264.b_frames = 2;
  x264.gop_frames = 12;
  VideoWriterOptions mjpeg;
  mjpeg.codec = "mjpeg";
  const std::vector<std::pair<std::string, VideoWriterOptions>> kinds = {
      {"d.mp4", x264}, {"d.mkv", x264}, {"d.avi", mjpeg}};
  for (const auto& [name, o] : kinds) {
    const std::string clean = MakeClip(dir / ("clean_" + name), o, 96, 64, 48);
    std::string bytes;
    {
      std::ifstream in(clean, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    for (unsigned seed = 1; seed <= 4; ++seed) {
      std::mt19937 rng(seed);
      std::string damaged = bytes;
      std::uniform_int_distribution<size_t> where(damaged.size() / 4, damaged.size() - 1);
      for (int k = 0; k < 40; ++k) damaged[where(rng)] = static_cast<char>(rng() & 0xFF);
      std::string file_name = "s";
      file_name += std::to_string(seed);
      file_name += "_";
      file_name += name;
      const std::string path = dir / file_name;
      std::ofstream(path, std::ios::binary) << damaged;
      try {
        VideoSource src(path);
        const int64_t n = src.info().frame_count;
        EXPECT_GT(n, 0);
        Frame f;
        int64_t count = 0;
        while (src.Next(&f)) {
          EXPECT_EQ(f.gray.rows, 64);
          ++count;
        }
        EXPECT_EQ(count, n) << path;
        std::uniform_int_distribution<int64_t> any(0, n - 1);
        for (int k = 0; k < 20; ++k) {
          const Frame r = src.Read(any(rng));
          EXPECT_EQ(r.gray.cols, 96);
        }
        EXPECT_EQ(src.info().frame_count, n);
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ExitCode::kInputError) << e.what();
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
    }
  }
}

// A WAV file: a container FFmpeg reads, with audio and no video.
void WriteWav(const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  const uint32_t rate = 8000, n = 8000;
  auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [&](uint16_t v) { out.write(reinterpret_cast<const char*>(&v), 2); };
  out << "RIFF";
  u32(36 + n * 2);
  out << "WAVEfmt ";
  u32(16);
  u16(1);
  u16(1);
  u32(rate);
  u32(rate * 2);
  u16(2);
  u16(16);
  out << "data";
  u32(n * 2);
  for (uint32_t i = 0; i < n; ++i) u16(static_cast<uint16_t>((i * 37) & 0x3FFF));
}

TEST(VideoSource, BadInputsGiveOneLineErrorsNamingThePath) {
  test::TempDir dir("video_source");
  ExpectOpenError(dir / "missing.mp4", "no such file");
  const std::string empty_dir = dir / "empty_dir";
  fs::create_directory(empty_dir);
  ExpectOpenError(empty_dir, "no numbered images");
  const std::string text_dir = dir / "text_dir";
  fs::create_directory(text_dir);
  std::ofstream(text_dir + "/readme.txt") << "hello";
  ExpectOpenError(text_dir, "no numbered images");
  const std::string empty = dir / "empty.mp4";
  std::ofstream(empty).close();
  ExpectOpenError(empty, "empty file");
  const std::string text = dir / "text.mp4";
  std::ofstream(text) << "This is not a video, just some text.\nSecond line.\n";
  ErrorOf([&] { VideoSource s(text); });
  EXPECT_NE(ErrorOf([&] { VideoSource s(text); }).find(text), std::string::npos);
  const std::string noise = dir / "noise.mp4";
  {
    std::mt19937 rng(3);
    std::ofstream out(noise, std::ios::binary);
    for (int i = 0; i < 20000; ++i) out.put(static_cast<char>(rng() & 0xFF));
  }
  EXPECT_NE(ErrorOf([&] { VideoSource s(noise); }).find(noise), std::string::npos);
  const std::string wav = dir / "audio.wav";
  WriteWav(wav);
  ExpectOpenError(wav, "no video stream");
  // Unsupported codec: an AVI whose fourcc names no decoder.
  VideoWriterOptions m;
  m.codec = "mjpeg";
  const std::string avi = MakeClip(dir / "odd_codec.avi", m, 32, 32, 3);
  {
    std::fstream f(avi, std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    for (size_t p = bytes.find("MJPG"); p != std::string::npos; p = bytes.find("MJPG", p + 1)) {
      f.seekp(static_cast<std::streamoff>(p));
      f.write("QQZZ", 4);
    }
  }
  ExpectOpenError(avi, "unsupported video codec");
  // Too large.
  VideoWriterOptions ffv1;
  ffv1.codec = "ffv1";
  ffv1.gray = true;
  const std::string wide = dir / "wide.mkv";
  {
    VideoWriter w(wide, 8200, 8, ffv1);
    w.Write(cv::Mat(8, 8200, CV_8UC1, cv::Scalar(0)));
    w.Close();
  }
  ExpectOpenError(wide, "8192");
  const std::string wide_dir = dir / "wide_dir";
  fs::create_directory(wide_dir);
  cv::imwrite(wide_dir + "/1.png", cv::Mat(2, 8200, CV_8UC1, cv::Scalar(0)));
  ExpectOpenError(wide_dir, "8192");
  // Image folders: mixed sizes name the first odd file; duplicate numbers; a broken image.
  const std::string mixed = dir / "mixed";
  fs::create_directory(mixed);
  for (int i = 1; i <= 5; ++i)
    cv::imwrite(mixed + "/f" + std::to_string(i) + ".png",
                cv::Mat(i >= 4 ? 50 : 40, 60, CV_8UC1, cv::Scalar(9)));
  ExpectOpenError(mixed, "f4.png");
  const std::string dup = dir / "dup";
  fs::create_directory(dup);
  cv::imwrite(dup + "/a7.png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)));
  cv::imwrite(dup + "/b007.png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)));
  ExpectOpenError(dup, "number 7");
  const std::string broken = dir / "broken";
  fs::create_directory(broken);
  std::ofstream(broken + "/1.png") << "not really a png";
  ExpectOpenError(broken, "1.png");
  // Unreadable (root reads everything, so only checked as an ordinary user).
  if (::geteuid() != 0) {
    const std::string locked = dir / "locked.mp4";
    MakeClip(locked, m, 32, 32, 2);
    ::chmod(locked.c_str(), 0);
    ExpectOpenError(locked, "cannot read");
  }
}

TEST(InfoCommand, PrintsWhatTheSourceIs) {
  test::TempDir dir("video_source");
  VideoWriterOptions o;
  const std::string path = MakeClip(dir / "i.mp4", o, 160, 120, 45);
  const test::CommandResult r = test::RunAerowatch("info --json " + test::ShellQuote(path));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["frames"], 45);
  EXPECT_EQ(j["width"], 160);
  EXPECT_EQ(j["kind"], "video");
  EXPECT_EQ(j["fps_assumed"], false);
  EXPECT_NEAR(j["fps"].get<double>(), 30.0, 1e-6);
  const test::CommandResult text = test::RunAerowatch("info " + test::ShellQuote(path));
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.output.find("160x120"), std::string::npos) << text.output;
  const std::string missing = dir / "nope.mp4";
  const test::CommandResult bad = test::RunAerowatch("info " + test::ShellQuote(missing));
  EXPECT_EQ(bad.exit_code, ToInt(ExitCode::kInputError));
  EXPECT_NE(bad.output.find(missing), std::string::npos) << bad.output;
}

uint64_t Hash(const cv::Mat& m) {
  uint64_t h = 1469598103934665603ull;
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* p = m.ptr<uint8_t>(y);
    for (int x = 0; x < m.cols * static_cast<int>(m.elemSize()); ++x)
      h = (h ^ p[x]) * 1099511628211ull;
  }
  return h;
}

TEST(VideoSource, RealClipsCountAndRandomAccessMatchesSequential) {
  const std::string real = test::RealClipsDir();
  ASSERT_TRUE(fs::is_directory(real)) << real;
  // Every clip: the frame count. Two clips (two GOP structures; small, so the suite stays fast
  // under sanitizers): their first 160 frames sequentially, then random access into them.
  int clips = 0;
  for (const auto& e : fs::directory_iterator(real)) {
    const std::string clip = e.path().string() + "/clip.mp4";
    const std::string info_json = e.path().string() + "/info.json";
    if (!fs::exists(clip) || !fs::exists(info_json)) continue;
    ++clips;
    const auto info = nlohmann::json::parse(std::ifstream(info_json));
    VideoSource src(clip);
    EXPECT_EQ(src.info().frame_count, info["frames"].get<int64_t>()) << clip;
    EXPECT_EQ(src.info().width_px, info["width"].get<int>()) << clip;
    const std::string name = e.path().filename().string();
    if (name != "IR_HELICOPTER_022" && name != "V_DRONE_045") continue;
    std::vector<uint64_t> hashes;
    Frame f;
    while (hashes.size() < 160 && src.Next(&f)) {
      ASSERT_FALSE(f.corrupt) << clip;
      hashes.push_back(Hash(f.gray));
    }
    ASSERT_EQ(hashes.size(), 160u) << clip;
    VideoSource ra(clip);
    std::mt19937 rng(static_cast<unsigned>(clips));
    std::uniform_int_distribution<int64_t> any(0, static_cast<int64_t>(hashes.size()) - 1);
    for (int k = 0; k < 4; ++k) {
      const int64_t i = any(rng);
      EXPECT_EQ(Hash(ra.Read(i).gray), hashes[static_cast<size_t>(i)]) << clip << " " << i;
      if (i > 0) {
        EXPECT_EQ(Hash(ra.Read(i - 1).gray), hashes[static_cast<size_t>(i - 1)]) << clip;
      }
    }
  }
  EXPECT_GT(clips, 0);
}

}  // namespace
}  // namespace aw
