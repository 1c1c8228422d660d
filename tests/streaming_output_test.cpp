// Streamed outputs (issue 8, flat memory): AtomicFileWriter keeps WriteFileAtomic's guarantees
// while a file grows piece by piece; the streaming `detect` and `track` writers produce exactly
// the bytes of the in-memory writers; DurationStats' quantiles agree with sorting every sample.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/common/duration_stats.hpp"
#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/params/params.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/run/track_run.hpp"
#include "core/video/video_source.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Text of `n` numbered lines (distinct, so a lost or repeated piece shows).
std::string Lines(int first, int n) {
  std::string s;
  for (int i = first; i < first + n; ++i) s += "line " + std::to_string(i) + " of the stream\n";
  return s;
}

TEST(AtomicFileWriter, StreamsManyPiecesAndRenamesOnlyOnCommit) {
  test::TempDir dir("stream-commit");
  const std::string path = dir / "rows.csv";
  WriteFileAtomic(path, "old\n");
  std::string expected;
  {
    AtomicFileWriter w(path);
    // Far more than the buffer, in small pieces and one piece larger than the buffer.
    for (int i = 0; i < 4000; ++i) {
      const std::string piece = Lines(i * 3, 3);
      w.Append(piece);
      expected += piece;
    }
    const std::string big(AtomicFileWriter::kBufferBytes * 2 + 17, 'x');
    w.Append(big);
    expected += big;
    ASSERT_GT(expected.size(), 4 * AtomicFileWriter::kBufferBytes);
    EXPECT_EQ(w.bytes(), static_cast<long long>(expected.size()));
    // While it streams, the final name still holds the previous file; one temporary beside it.
    EXPECT_EQ(ReadFileText(path), "old\n");
    const auto names = Names(dir.path());
    ASSERT_EQ(names.size(), 2u);
    EXPECT_EQ(names[1].rfind("rows.csv.tmp.", 0), 0u) << names[1];
    w.Commit();
  }
  EXPECT_EQ(ReadFileText(path), expected);
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"rows.csv"});
}

TEST(AtomicFileWriter, DestroyedWithoutCommitLeavesThePreviousFileAndNoTemporary) {
  test::TempDir dir("stream-abort");
  const std::string path = dir / "rows.csv";
  WriteFileAtomic(path, "previous run\n");
  {
    AtomicFileWriter w(path);
    w.Append(Lines(0, 20000));  // partly flushed to the temporary already
  }
  EXPECT_EQ(ReadFileText(path), "previous run\n");
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"rows.csv"});
  {
    AtomicFileWriter w(dir / "new.csv");
    w.Append("a\n");
    w.Abort();
    EXPECT_TRUE(w.aborted());
  }
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"rows.csv"});
}

// Runs `body` in a child process with the file size limit at `limit_bytes` and SIGXFSZ ignored,
// so a write beyond it fails with EFBIG as on a full disk; returns the aw::Error it threw
// ("" when none, "?" when the child failed otherwise).
std::string ErrorUnderFileLimit(long limit_bytes, const std::string& scratch,
                                const std::function<void()>& body) {
  const std::string message_file = scratch + "-message.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim {};
    lim.rlim_cur = lim.rlim_max = static_cast<rlim_t>(limit_bytes);
    ::setrlimit(RLIMIT_FSIZE, &lim);
    std::string message;
    try {
      body();
    } catch (const Error& e) {
      message = e.code() == ExitCode::kOutputError ? e.what() : "wrong code";
    }
    std::FILE* f = std::fopen(message_file.c_str(), "w");
    if (f == nullptr) ::_exit(2);
    std::fputs(message.c_str(), f);
    std::fclose(f);
    ::_exit(0);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "?";
  std::string message = ReadFileText(message_file);
  fs::remove(message_file);
  return message;
}

TEST(AtomicFileWriter, AWriteFailureNamesTheFileAndRemovesTheTemporary) {
  test::TempDir dir("stream-full");
  const std::string path = dir / "frames.csv";
  WriteFileAtomic(path, "previous run\n");
  const std::string message = ErrorUnderFileLimit(100 * 1024, dir.path(), [&] {
    AtomicFileWriter w(path);
    for (int i = 0; i < 10000; ++i) w.Append(Lines(i * 10, 10));  // fails mid-stream
    w.Commit();
  });
  EXPECT_EQ(message, path + ": write failed (File too large)");
  EXPECT_EQ(ReadFileText(path), "previous run\n");
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"frames.csv"});
}

TEST(AtomicFileWriter, CommitAllRenamesNoneWhenOneCannotBeFlushed) {
  test::TempDir dir("stream-commit-all");
  WriteFileAtomic(dir / "a.csv", "old a\n");
  WriteFileAtomic(dir / "b.csv", "old b\n");
  const std::string message = ErrorUnderFileLimit(8 * 1024, dir.path(), [&] {
    AtomicFileWriter a(dir / "a.csv"), b(dir / "b.csv");
    a.Append("new a\n");
    b.Append(Lines(0, 1000));  // ~25 KB, still in the buffer: fails when flushed
    CommitAll({&a, &b});
  });
  EXPECT_EQ(message, dir / "b.csv" + ": write failed (File too large)");
  EXPECT_EQ(ReadFileText(dir / "a.csv"), "old a\n");
  EXPECT_EQ(ReadFileText(dir / "b.csv"), "old b\n");
  EXPECT_EQ(Names(dir.path()), (std::vector<std::string>{"a.csv", "b.csv"}));
}

TEST(AtomicFileWriter, AFileThatCannotBeCreatedIsNamed) {
  test::TempDir dir("stream-missing");
  try {
    AtomicFileWriter w(dir / "no/such/folder.csv");
    FAIL() << "must throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kOutputError);
    EXPECT_EQ(std::string(e.what()),
              dir / "no/such/folder.csv" + ": cannot write (No such file or directory)");
  }
}

// A character device node (major, minor) at `path`, as /dev/full (1, 7) or /dev/null (1, 3) are;
// false where the test may not create one (no CAP_MKNOD).
bool MakeCharDevice(const std::string& path, unsigned major_number, unsigned minor_number) {
  return ::mknod(path.c_str(), S_IFCHR | 0644, makedev(major_number, minor_number)) == 0;
}

TEST(AtomicFileWriter, AFullDeviceNamedAsTheOutputFailsNamingTheFileAndKeepsTheDevice) {
  test::TempDir dir("atomic-device");
  const std::string full = dir / "full", null = dir / "null";
  if (!MakeCharDevice(full, 1, 7) || !MakeCharDevice(null, 1, 3))
    GTEST_SKIP() << "cannot create device nodes here";
  try {
    WriteFileAtomic(full, Lines(0, 10));
    FAIL() << "must throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kOutputError);
    EXPECT_EQ(std::string(e.what()), full + ": write failed (No space left on device)");
  }
  // A streamed file fails at the first flush, past the buffer.
  try {
    AtomicFileWriter w(full);
    for (int i = 0; i < 10000; ++i) w.Append(Lines(i * 10, 10));
    w.Commit();
    FAIL() << "must throw";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), full + ": write failed (No space left on device)");
  }
  WriteFileAtomic(null, Lines(0, 10));  // a device that takes everything: written, no rename
  struct stat st {};
  ASSERT_EQ(::lstat(full.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node was replaced";
  ASSERT_EQ(::lstat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node was replaced";
  EXPECT_EQ(Names(dir.path()), (std::vector<std::string>{"full", "null"}));
}

// The frames of the bundled clip's first `n` frames, as RunTrackOnVideo reads them.
FrameSource ClipFrames(VideoSource* src, int n) {
  return [src, n](int index, DecodedFrame* f) {
    Frame frame;
    if (index >= n || !src->Next(&frame)) return false;
    f->gray = frame.gray;
    f->time_s = frame.time_s;
    f->decode_error = frame.corrupt;
    return true;
  };
}

TEST(AtomicFileWriter, APlantedSymlinkAtTheTemporaryNameIsNotFollowed) {
  // In a shared writable folder someone plants <path>.tmp.<pid> -> a file of theirs; writing
  // must neither truncate nor write that file, nor leave the symlink under the final name.
  test::TempDir dir("atomic");
  const std::string victim = dir / "victim.txt", path = dir / "out.csv";
  WriteFileAtomic(victim, "keep me\n");
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  fs::create_symlink(victim, tmp);
  WriteFileAtomic(path, "new text\n");
  std::string text;
  {
    std::ifstream in(victim, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_EQ(text, "keep me\n");
  EXPECT_FALSE(fs::is_symlink(path));
  {
    std::ifstream in(path, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_EQ(text, "new text\n");
  EXPECT_FALSE(fs::exists(fs::symlink_status(tmp)));
}

TEST(StreamingWriters, TrackAndDetectFilesEqualTheInMemoryWritersByteForByte) {
  const std::string clip = test::SourceDir() + "/assets/clips/default/clip.mp4";
  constexpr int kFrames = 90;
  test::TempDir streamed("stream-track"), kept("stream-track-kept");
  test::TempDir det_streamed("stream-detect"), det_kept("stream-detect-kept");

  // One streamed run: every file written as the frames come; the rows seen are kept by the test
  // only, to write the same frames with the in-memory writers.
  std::vector<FrameRow> rows;
  std::vector<DetectionRow> dets, weak, tbd;
  Params params;
  params.detect.weak_seed_ratio = 1.5;  // weak candidates too, in their own file
  params.tbd.enabled = true;            // and the track-before-detect channel's, in theirs
  TrackRecorder rec;
  rec.keep_log = true;
  TrackRun run;
  {
    TrackOutputWriter writer(streamed.path(), /*log=*/true);
    DetectRunWriter det_writer(det_streamed.path(), clip, {640, 480}, 30.0, /*with_tbd=*/true);
    run.on_row = [&](const FrameRow& row, const TrackFrame& tf) {
      writer.Add(row, tf);
      rows.push_back(row);
      rec.Add(tf);
    };
    int shown = 0;
    VideoSource src(clip);
    RunTrackOnFrames(ClipFrames(&src, kFrames), 30.0, kFrames, params, &run, {},
                     [&](const FrameResultPtr& r, const TrackFrame&) {
                       det_writer.Add(rows.back(), r->detection.detections,
                                      r->detection.weak_detections, r->tbd.detections);
                       for (const Detection& d : r->detection.detections)
                         dets.push_back({r->frame_index, d});
                       for (const Detection& d : r->detection.weak_detections)
                         weak.push_back({r->frame_index, d});
                       for (const Detection& d : r->tbd.detections)
                         tbd.push_back({r->frame_index, d});
                       ++shown;
                     });
    EXPECT_EQ(shown, kFrames);
    EXPECT_EQ(writer.frames(), kFrames);
    EXPECT_EQ(det_writer.frames(), kFrames);
    EXPECT_EQ(writer.track_rows(), static_cast<long long>(rec.rows.size()));
    // Nothing per frame kept by the run itself.
    EXPECT_TRUE(run.batch.frames.empty());
    EXPECT_TRUE(run.batch.detections.empty());
    EXPECT_TRUE(run.recorder.rows.empty());
    EXPECT_TRUE(run.recorder.tracks_per_frame.empty());
    EXPECT_EQ(run.batch.frames_done, kFrames);
    rec.events.fps = run.recorder.events.fps;
    rec.events.frames = run.recorder.events.frames;
    writer.Commit(run.recorder.events);
    det_writer.Commit();
  }
  ASSERT_GT(rec.rows.size(), 20u)
      << "the clip's aircraft must be tracked for the test to mean anything";
  ASSERT_GT(dets.size(), 20u);
  ASSERT_GT(weak.size(), 0u);
  ASSERT_GT(tbd.size(), 0u);
  WriteTrackOutputs(kept.path(), rows, rec);
  WriteDetectRun(det_kept.path(), clip, {640, 480}, 30.0, rows, dets, weak, &tbd);
  const std::vector<std::string> track_files = {"events.json", "frames.csv", "track_log.csv",
                                                "tracks.csv"};
  EXPECT_EQ(Names(streamed.path()), track_files);
  for (const std::string& f : track_files)
    EXPECT_EQ(ReadFileText(streamed / f), ReadFileText(kept / f)) << f;
  const std::vector<std::string> detect_files = {"detections.csv", "frames.csv", "run.json",
                                                 "tbd_detections.csv", "weak_detections.csv"};
  EXPECT_EQ(Names(det_streamed.path()), detect_files);
  for (const std::string& f : detect_files)
    EXPECT_EQ(ReadFileText(det_streamed / f), ReadFileText(det_kept / f)) << f;
  // Read back: the weak candidates apart from the detections, in frame order.
  std::vector<FrameRow> read_frames;
  std::vector<DetectionRow> read_dets, read_weak;
  ReadDetectRun(det_streamed.path(), &read_frames, &read_dets, &read_weak);
  EXPECT_EQ(read_dets.size(), dets.size());
  ASSERT_EQ(read_weak.size(), weak.size());
  for (size_t i = 0; i < weak.size(); ++i) {
    EXPECT_EQ(read_weak[i].frame_index, weak[i].frame_index);
    EXPECT_NEAR(read_weak[i].det.bbox_px.x, weak[i].det.bbox_px.x, 1e-6);
  }
  std::vector<DetectionRow> read_tbd;
  ASSERT_TRUE(ReadTbdCandidates(det_streamed.path(), &read_tbd));
  ASSERT_EQ(read_tbd.size(), tbd.size());
  for (size_t i = 0; i < tbd.size(); ++i) {
    EXPECT_EQ(read_tbd[i].frame_index, tbd[i].frame_index);
    EXPECT_NEAR(read_tbd[i].det.bbox_px.y, tbd[i].det.bbox_px.y, 1e-6);
  }
  // The same folder written again without the channel holds no candidates of the run before.
  WriteDetectRun(det_kept.path(), clip, {640, 480}, 30.0, rows, dets, weak);
  EXPECT_FALSE(ReadTbdCandidates(det_kept.path(), &read_tbd));
  EXPECT_TRUE(read_tbd.empty());
  WriteDetectRun(det_kept.path(), clip, {640, 480}, 30.0, rows, dets, weak, &tbd);
  ASSERT_TRUE(std::filesystem::exists(det_kept / "tbd_detections.csv"));
  {
    DetectRunWriter again(det_kept.path(), clip, {640, 480}, 30.0);
    again.Add(rows.front(), {});
    again.Commit();
  }
  EXPECT_FALSE(std::filesystem::exists(det_kept / "tbd_detections.csv"));
  // A folder without the file (written before weak candidates existed) reads as none.
  std::filesystem::remove(det_streamed / "weak_detections.csv");
  ReadDetectRun(det_streamed.path(), &read_frames, &read_dets, &read_weak);
  EXPECT_TRUE(read_weak.empty());
  EXPECT_EQ(read_dets.size(), dets.size());
  // The frame size (the collision decision's camera) comes from run.json; none without one, and a
  // run.json whose size is not a size is an input error naming the file.
  cv::Size size_px;
  ReadDetectRun(det_streamed.path(), &read_frames, &read_dets, nullptr, &size_px);
  EXPECT_EQ(size_px, cv::Size(640, 480));
  WriteFileAtomic(det_streamed / "run.json", "{\"width\": 640, \"height\": \"480\"}");
  try {
    ReadDetectRun(det_streamed.path(), &read_frames, &read_dets, nullptr, &size_px);
    ADD_FAILURE() << "a text height was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("run.json: height is not a frame size"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(det_streamed / "run.json");
  ReadDetectRun(det_streamed.path(), &read_frames, &read_dets, nullptr, &size_px);
  EXPECT_EQ(size_px, cv::Size());
  EXPECT_EQ(read_dets.size(), dets.size());
  // frames.csv: a header and one line per frame, 1-based.
  const std::string text = ReadFileText(streamed / "frames.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), kFrames + 1);
}

TEST(StreamingWriters, AnAbandonedTrackRunLeavesThePreviousFilesAndNoTemporary) {
  test::TempDir dir("stream-abandon");
  WriteFileAtomic(dir / "frames.csv", "frame\n1\n");
  {
    TrackOutputWriter writer(dir.path(), /*log=*/true);
    TrackFrame tf;
    FrameRow row;
    for (int k = 0; k < 500; ++k) {
      row.frame_index = tf.frame_index = k;
      writer.Add(row, tf);
    }
  }  // e.g. an exception: no Commit
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"frames.csv"});
  EXPECT_EQ(ReadFileText(dir / "frames.csv"), "frame\n1\n");
}

TEST(DurationStats, QuantilesAgreeWithSortingEverySampleWithinOneBin) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> dist(0.5, 1.2);  // ms: a long right tail
  DurationStats s;
  std::vector<double> v;
  for (int i = 0; i < 20000; ++i) {
    const double x = i % 50 == 0 ? 0.0 : dist(rng);  // some zeros: stages that did not run
    s.Add(x);
    v.push_back(x);
  }
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  EXPECT_EQ(s.count(), 20000);
  EXPECT_NEAR(s.mean_ms(), sum / 20000.0, 1e-9 * sum);
  EXPECT_EQ(s.max_ms(), v.back());
  EXPECT_EQ(s.min_ms(), 0.0);
  const double bin = std::pow(10.0, 1.0 / DurationStats::kBinsPerDecade);
  for (double q : {0.01, 0.1, 0.5, 0.9, 0.95, 0.99}) {
    const double exact = v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
    const double got = s.Quantile(q);
    if (exact == 0.0) {
      EXPECT_EQ(got, 0.0) << q;
      continue;
    }
    EXPECT_LE(got, exact * bin) << q;
    EXPECT_GE(got, exact / bin) << q;
  }
  EXPECT_EQ(s.Quantile(1.0), v.back());
  EXPECT_TRUE(std::isnan(DurationStats().Quantile(0.5)));
  DurationStats one;
  one.Add(3.25);
  EXPECT_EQ(one.Quantile(0.5), 3.25);  // within [min, max]
  EXPECT_EQ(one.Quantile(0.95), 3.25);
}

}  // namespace
}  // namespace aw
