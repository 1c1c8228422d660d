// Runs every row of tests/bad_inputs.tsv against the real binary: the exit code must be the
// documented one, the output one line naming the problem (or, for inputs that are processed,
// no error line and the expected note), the output files what the row's checks say, and
// nothing may crash or hang. Also: a full disk while `track` and `detect` write their outputs.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"

namespace aw::test {
namespace {

struct Case {
  std::string name, args, message;
  int exit_code = 0;
  std::vector<std::string> checks;  // 5th column, space-separated (see bad_inputs.tsv)
};

std::vector<Case> LoadCases() {
  std::ifstream in(TestDataDir() + "/bad_inputs.tsv");
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '\t')) cols.push_back(col);
    if (cols.size() != 4 && cols.size() != 5) {
      ADD_FAILURE() << "bad_inputs.tsv: expected 4 or 5 tab-separated columns: " << line;
      continue;
    }
    Case c{cols[0], cols[1], cols[3], std::stoi(cols[2]), {}};
    if (cols.size() == 5) {
      std::stringstream cs(cols[4]);
      for (std::string tok; cs >> tok;) c.checks.push_back(tok);
    }
    cases.push_back(c);
  }
  return cases;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Frame i of a small scene with texture that pans 2 px per frame (so features, homographies
// and the whole pipeline run): a seeded random texture, smoothed, cropped at a moving offset.
cv::Mat MovingScene(int i, int w, int h) {
  static cv::Mat texture;
  if (texture.empty()) {
    cv::Mat noise(400, 800, CV_8UC1);
    cv::RNG rng(8);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(noise, texture, cv::Size(0, 0), 2.0);
    cv::normalize(texture, texture, 20, 235, cv::NORM_MINMAX);
  }
  const int cw = std::min(w, 400), ch = std::min(h, 300);
  cv::Mat gray = texture(cv::Rect(2 * i % (texture.cols - cw), 40, cw, ch)).clone();
  if (cw != w || ch != h) cv::resize(gray, gray, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

void WriteScene(const std::string& path, int w, int h, int n, const VideoWriterOptions& o) {
  VideoWriter writer(path, w, h, o);
  for (int i = 0; i < n; ++i) writer.Write(MovingScene(i, w, h));
  writer.Close();
}

// Zeroes the JPEG data of picture `k` (0-based) of an MJPEG file, so no decoder can use it.
void DamageMjpegPicture(const std::string& path, int k) {
  std::string bytes = ReadBytes(path);
  size_t at = std::string::npos;
  int found = 0;
  for (size_t i = 0; i + 2 < bytes.size(); ++i)
    if (bytes.compare(i, 3, "\xFF\xD8\xFF") == 0 && found++ == k) {
      at = i;
      break;
    }
  ASSERT_NE(at, std::string::npos);
  const size_t next = bytes.find("\xFF\xD8\xFF", at + 3);
  ASSERT_NE(next, std::string::npos);
  for (size_t i = at; i + 16 < next; ++i) bytes[i] = 0;
  WriteBytes(path, bytes);
}

// Video fixtures of the table (all made here, a few KiB each).
void MakeVideoFixtures(const std::string& dir) {
  VideoWriterOptions h264;
  h264.gop_frames = 10;
  WriteScene(dir + "/clip.mkv", 160, 120, 40, h264);
  // Cut in the middle of the coded data: the container declares 80 frames.
  WriteScene(dir + "/truncated.mkv", 160, 120, 80, h264);
  std::filesystem::resize_file(dir + "/truncated.mkv",
                               std::filesystem::file_size(dir + "/truncated.mkv") / 2);
  WriteScene(dir + "/single.mkv", 160, 120, 1, h264);
  VideoWriterOptions ffv1;
  ffv1.codec = "ffv1";
  ffv1.gray = true;
  WriteScene(dir + "/tiny.mkv", 1, 1, 10, ffv1);
  WriteScene(dir + "/huge.mkv", 8200, 16, 2, ffv1);
  VideoWriterOptions mjpeg;
  mjpeg.codec = "mjpeg";
  WriteScene(dir + "/corrupt.avi", 160, 120, 40, mjpeg);
  DamageMjpegPicture(dir + "/corrupt.avi", 20);
  // An AVI whose video stream is tagged with a codec FFmpeg does not know.
  WriteScene(dir + "/unknown_codec.avi", 32, 24, 3, mjpeg);
  std::string avi = ReadBytes(dir + "/unknown_codec.avi");
  for (size_t p; (p = avi.find("MJPG")) != std::string::npos;) avi.replace(p, 4, "QQQQ");
  WriteBytes(dir + "/unknown_codec.avi", avi);
  // A raw H.264 stream: no container, so no container frame rate.
  const std::string cmd = "ffmpeg -v error -y -i " + ShellQuote(dir + "/clip.mkv") +
                          " -c copy -bsf:v h264_mp4toannexb " + ShellQuote(dir + "/raw.h264");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // Complete files with more streams: audio running past the video's end; two video streams.
  WriteScene(dir + "/clip60.mkv", 160, 120, 60, h264);
  const std::string q = ShellQuote(dir + "/clip.mkv");
  const std::string more =
      "ffmpeg -v error -y -i " + q +
      " -f lavfi -i anullsrc=r=8000:cl=mono -t 3 -map 0:v -map 1:a -c:v copy -c:a pcm_s16le " +
      ShellQuote(dir + "/audio_longer.mkv") + " && ffmpeg -v error -y -i " + q + " -i " +
      ShellQuote(dir + "/clip60.mkv") + " -map 0:v -map 1:v -c copy " +
      ShellQuote(dir + "/two_video.mkv");
  ASSERT_EQ(std::system(more.c_str()), 0) << more;
  // Rotation in the display metadata (FFmpeg 5.1's mp4 muxer writes the rotate tag as a display
  // matrix).
  const std::string rotate = "ffmpeg -v error -y -i " + q + " -c copy -metadata:s:v:0 rotate=90 " +
                             ShellQuote(dir + "/rotated.mp4");
  ASSERT_EQ(std::system(rotate.c_str()), 0) << rotate;
  // Playlists naming the clip.
  WriteBytes(dir + "/playlist.m3u8",
             "#EXTM3U\n#EXT-X-TARGETDURATION:2\n#EXTINF:1.3,\nclip.mkv\n#EXT-X-ENDLIST\n");
  WriteBytes(dir + "/playlist.ffconcat", "ffconcat version 1.0\nfile clip.mkv\n");
  // An AVI whose header says 0 fps (scale and rate zeroed; FFmpeg's AVI reader then uses 25).
  WriteScene(dir + "/zero_fps.avi", 160, 120, 20, mjpeg);
  avi = ReadBytes(dir + "/zero_fps.avi");
  const size_t avih = avi.find("avih");
  const size_t strh = avi.find("strh");
  ASSERT_NE(avih, std::string::npos);
  ASSERT_NE(strh, std::string::npos);
  avi.replace(avih + 8, 4, std::string(4, '\0'));   // dwMicroSecPerFrame
  avi.replace(strh + 28, 8, std::string(8, '\0'));  // dwScale, dwRate
  WriteBytes(dir + "/zero_fps.avi", avi);
}

// Fixture files named in the table, made fresh in `dir`.
void MakeFixtures(const std::string& dir) {
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name, std::ios::binary) << text;
  };
  write("not_json.json", "{detect: threshold=3");
  write("empty.json", "");
  write("wrong_type.json", R"({"detect": {"threshold": "high"}})");
  write("out_of_range.json", R"({"detect": {"threshold": 999}})");
  write("unknown_key.json", R"({"detect": {"bogus": 1}})");
  write("duplicate.json", R"({"detect": {"threshold": 10, "threshold": 20}})");
  write("inf.json", R"({"detect": {"threshold": 1e999}})");
  write("many_bad.json", R"({"features": {"lk_levels": 2.5}, "detect": {"bogus": 1}})");
  write("empty.mp4", "");
  write("text.mp4", "this is not a video\n");
  std::string noise(20000, '\0');
  unsigned state = 12345;
  for (char& c : noise) c = static_cast<char>((state = state * 1664525u + 1013904223u) >> 24);
  write("random.mp4", noise);
  std::filesystem::create_directories(dir + "/emptydir");
  // A WAV file: a valid container with one audio stream and no video.
  std::string wav = "RIFF";
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) wav.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  auto u16 = [&](uint16_t v) {
    for (int i = 0; i < 2; ++i) wav.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  const uint32_t samples = 8000;
  u32(36 + samples * 2);
  wav += "WAVEfmt ";
  u32(16);
  u16(1);
  u16(1);
  u32(8000);
  u32(16000);
  u16(2);
  u16(16);
  wav += "data";
  u32(samples * 2);
  wav.append(samples * 2, '\0');
  write("audio.wav", wav);
  // Image folders: two sizes; a broken image among good ones.
  std::filesystem::create_directories(dir + "/mixed");
  cv::imwrite(dir + "/mixed/frame_001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(10)));
  cv::imwrite(dir + "/mixed/frame_002.png", cv::Mat(24, 40, CV_8UC1, cv::Scalar(10)));
  std::filesystem::create_directories(dir + "/broken");
  cv::imwrite(dir + "/broken/frame_001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(10)));
  write("broken/frame_002.png", "\x89PNG\r\n\x1a\n garbage");
  // Numbered images beside a folder and a broken symlink with image names.
  std::filesystem::create_directories(dir + "/odd_images/frame_003.png");
  cv::imwrite(dir + "/odd_images/frame_001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(10)));
  cv::imwrite(dir + "/odd_images/frame_002.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(20)));
  std::filesystem::create_symlink(dir + "/nowhere.png", dir + "/odd_images/frame_004.png");
  // A folder of files that are not numbered images.
  std::filesystem::create_directories(dir + "/textdir");
  write("textdir/readme.txt", "notes\n");
  // Readers' limits: NUL bytes, a byte order mark, devices, FIFOs, oversized files, long lines.
  write("nul.json", std::string(R"({"detect": {"threshold": 10}})") + '\0' + "garbage");
  write("big.json", std::string(2 << 20, ' ') + "{}");
  write("huge_int.json", R"({"features": {"lk_levels": 1e30}})");
  std::filesystem::create_directories(dir + "/run_ok");
  write("run_ok/tracks.csv", "1,1,10,10,5,5,1,-1,-1,-1\n2,1,11,10,5,5,1,-1,-1,-1\n");
  write("run_ok/events.json", R"({"video": "x", "fps": 30.0, "frames": 2, "warnings": []})");
  for (const char* d : {"gt_bom", "gt_nul", "gt_fifo", "gt_long"})
    std::filesystem::create_directories(dir + "/" + d);
  const std::string gt_rows = "1,1,10,10,5,5,1,1,1\n2,1,11,10,5,5,1,1,1\n";
  write("gt_bom/gt.csv", "\xEF\xBB\xBF" + gt_rows);
  write("gt_nul/gt.csv", gt_rows + "3,1,10,10,5,5" + '\0' + "garbage,1,1,1\n");
  ::mkfifo((dir + "/gt_fifo/gt.csv").c_str(), 0644);
  write("gt_long/gt.csv", gt_rows + "3,1,10,10,5,x" + std::string(100000, 'y') + "\n");
  // `track --from-detect` folders: frames.csv with a bad cell each (detections.csv and run.json
  // valid), and one without run.json (the frame size the collision decision needs).
  const std::string fh = "frame,time_s,homography_ok,detections\n";
  const auto det_dir = [&](const std::string& name, const std::string& frames) {
    std::filesystem::create_directories(dir + "/" + name);
    write(name + "/frames.csv", fh + frames);
    write(name + "/detections.csv", "frame,x,y,w,h\n2,10,10,4,4\n");
    write(name + "/run.json",
          R"({"video": "x", "width": 64, "height": 48, "fps": 30.0, "frames": 3})");
  };
  det_dir("det_ok", "1,0,0,0\n2,0.033333,1,1\n3,0.066667,1,0\n");
  det_dir("det_no_size", "1,0,0,0\n2,0.033333,1,1\n3,0.066667,1,0\n");
  std::filesystem::remove(dir + "/det_no_size/run.json");
  det_dir("det_empty_time", "1,0,0,0\n2,,1,1\n3,0.066667,1,0\n");
  det_dir("det_huge_frame", "1,0,0,0\n1e300,0.033333,1,1\n3,0.066667,1,0\n");
  det_dir("det_zero_times", "1,0,0,0\n2,0,1,1\n3,0,1,0\n");
  det_dir("det_nan_count", "1,0,0,0\n2,0.033333,1,nan\n3,0.066667,1,0\n");
  write("unreadable.mp4", ReadBytes(dir + "/text.mp4"));
  ::chmod((dir + "/unreadable.mp4").c_str(), 0);
  MakeVideoFixtures(dir);
}

std::string Expand(std::string args, const std::string& fixtures, const std::string& out) {
  for (size_t pos; (pos = args.find("{F:")) != std::string::npos;) {
    const size_t end = args.find('}', pos);
    args.replace(pos, end - pos + 1,
                 ShellQuote(fixtures + "/" + args.substr(pos + 3, end - pos - 3)));
  }
  for (size_t pos; (pos = args.find("{OUT}")) != std::string::npos;) args.replace(pos, 5, out);
  return args;
}

// Data rows of a CSV file with a header (-1 when the file is missing).
std::vector<std::vector<std::string>> CsvRows(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  if (!std::getline(in, line)) return rows;
  *header = line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

int ColumnOf(const std::string& header, const std::string& name) {
  std::stringstream ss(header);
  int i = 0;
  for (std::string c; std::getline(ss, c, ','); ++i)
    if (c == name) return i;
  return -1;
}

// The frame number N in "stopped after frame N" (-1 when absent).
int StoppedAfter(const std::string& output) {
  const std::string key = "stopped after frame ";
  const size_t p = output.find(key);
  if (p == std::string::npos) return -1;
  return std::atoi(output.c_str() + p + key.size());
}

// Applies one row's output checks (see the header of bad_inputs.tsv) to the folder `out`.
void CheckOutputs(const Case& c, const std::string& out, const std::string& output) {
  namespace fs = std::filesystem;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << "temporary file left: " << name;
    if (e.path().extension() != ".csv") continue;
    std::string text = ReadBytes(e.path().string());
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    EXPECT_EQ(text.find("nan"), std::string::npos) << name;
    EXPECT_EQ(text.find("inf"), std::string::npos) << name;
  }
  for (const std::string& check : c.checks) {
    const size_t eq = check.find('=');
    const std::string key = check.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : check.substr(eq + 1);
    if (key == "files") {
      std::stringstream ss(value);
      for (std::string f; std::getline(ss, f, ',');) {
        EXPECT_TRUE(fs::is_regular_file(out + "/" + f)) << f << " not written";
      }
    } else if (key == "nofiles") {
      EXPECT_TRUE(fs::is_empty(out)) << "outputs written for an input that was refused";
    } else if (key == "rows" || key == "flagged") {
      std::string header;
      const auto rows = CsvRows(out + "/frames.csv", &header);
      if (key == "rows") {
        const int want = value == "@" ? StoppedAfter(output) : std::stoi(value);
        EXPECT_GT(want, 0) << "no frame count in: " << output;
        EXPECT_EQ(static_cast<int>(rows.size()), want) << "frames.csv rows";
        // Complete up to there: frames 1..N in order.
        for (size_t i = 0; i < rows.size(); ++i) {
          ASSERT_FALSE(rows[i].empty());
          EXPECT_EQ(rows[i][0], std::to_string(i + 1));
        }
      } else {
        const int col = ColumnOf(header, "decode_error");
        ASSERT_GE(col, 0) << header;
        int flagged = 0;
        for (const auto& r : rows)
          if (static_cast<int>(r.size()) > col && r[static_cast<size_t>(col)] == "1") ++flagged;
        EXPECT_EQ(flagged, std::stoi(value)) << "frames flagged decode_error";
      }
    } else if (key == "short") {
      // Error lines quote at most ~200 bytes of the input.
      std::stringstream lines(output);
      for (std::string l; std::getline(lines, l);) EXPECT_LT(l.size(), 600u) << l.substr(0, 300);
    } else if (key != "as-user") {
      ADD_FAILURE() << "unknown check '" << check << "'";
    }
  }
}

bool Has(const Case& c, const std::string& check) {
  return std::find(c.checks.begin(), c.checks.end(), check) != c.checks.end();
}

// Runs `PREFIX aerowatch ARGS` through /bin/sh (PREFIX: shell commands or a wrapper).
CommandResult RunWithPrefix(const std::string& prefix, const std::string& args) {
  const std::string cmd = prefix + ShellQuote(AW_BINARY) + " " + args + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buf{};
  for (size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;)
    result.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.exit_code = 128 + WTERMSIG(status);
  return result;
}

// Runs `aerowatch ARGS` with the file size limit at `limit_bytes` and SIGXFSZ ignored, so a
// write beyond it fails with EFBIG as on a full disk (no root, no tmpfs needed).
CommandResult RunWithFileSizeLimit(long limit_bytes, const std::string& args) {
  // POSIX sh counts `ulimit -f` in 512-byte blocks.
  return RunWithPrefix("ulimit -f " + std::to_string(limit_bytes / 512) + " && trap '' XFSZ && ",
                       args);
}

// setpriv exists and user nobody can run the binary (not so when it lies under /root).
bool NobodyCanRunAerowatch() {
  const std::string cmd = "setpriv --reuid=65534 --regid=65534 --clear-groups test -x " +
                          ShellQuote(AW_BINARY) + " > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

TEST(BadInputs, EveryTableRowFailsCleanlyWithItsExitCodeAndMessage) {
  const std::vector<Case> cases = LoadCases();
  ASSERT_GE(cases.size(), 15u);
  TempDir fixtures("bad-inputs");
  MakeFixtures(fixtures.path());
  for (const Case& c : cases) {
    // Root reads any file: such rows run as user nobody (setpriv), or are skipped.
    const bool as_nobody = Has(c, "as-user") && ::geteuid() == 0;
    if (as_nobody && !NobodyCanRunAerowatch()) {
      std::printf("[ skipped  ] %s: as root, and nobody cannot run the binary\n", c.name.c_str());
      continue;
    }
    TempDir out("bad-inputs-out");
    if (as_nobody) ::chmod(out.path().c_str(), 0777);
    const std::string args = Expand(c.args, fixtures.path(), out.path());
    const CommandResult r =
        as_nobody ? RunWithPrefix("setpriv --reuid=65534 --regid=65534 --clear-groups ", args)
                  : RunAerowatch(args);
    SCOPED_TRACE(c.name + ": aerowatch " + args + "\n" + r.output);
    EXPECT_EQ(r.exit_code, c.exit_code);
    EXPECT_NE(r.output.find(c.message), std::string::npos);
    // No crash report, no stack trace.
    EXPECT_EQ(r.output.find("Sanitizer"), std::string::npos);
    EXPECT_EQ(r.output.find("terminate called"), std::string::npos);
    std::vector<std::string> error_lines;
    std::stringstream lines(r.output);
    for (std::string l; std::getline(lines, l);)
      if (l.rfind("aerowatch: error: ", 0) == 0) error_lines.push_back(l);
    if (c.exit_code == 0) {
      // Processed: no error, and the note (or summary) the row expects.
      EXPECT_TRUE(error_lines.empty());
    } else if (c.exit_code != 2) {
      // Exactly one error line, and it carries the message (progress lines may precede it).
      ASSERT_EQ(error_lines.size(), 1u);
      EXPECT_NE(error_lines[0].find(c.message), std::string::npos);
    }
    CheckOutputs(c, out.path(), r.output);
  }
}

TEST(BadInputs, FullDiskWhileWritingOutputsFailsCleanlyAndLeavesNoHalfFile) {
  namespace fs = std::filesystem;
  TempDir fixtures("bad-inputs-disk");
  VideoWriterOptions o;
  o.gop_frames = 10;
  const std::string clip = fixtures / "clip.mkv";
  WriteScene(clip, 160, 120, 40, o);
  for (const char* command_name : {"track", "detect"}) {
    const std::string command = command_name;
    SCOPED_TRACE(command);
    // A run without the limit: frames.csv is the largest file; the limit goes just above
    // every other file, so writing frames.csv is what fills the "disk".
    TempDir full("bad-inputs-disk-full");
    const CommandResult ok =
        RunAerowatch(command + " " + ShellQuote(clip) + " --out " + ShellQuote(full.path()));
    ASSERT_EQ(ok.exit_code, 0) << ok.output;
    std::string header;
    EXPECT_EQ(CsvRows(full / "frames.csv", &header).size(), 40u);
    uintmax_t others = 0;
    for (const auto& e : fs::directory_iterator(full.path()))
      if (e.path().filename() != "frames.csv") others = std::max(others, fs::file_size(e.path()));
    const long limit = static_cast<long>((others / 512 + 1) * 512);
    ASSERT_GT(fs::file_size(full / "frames.csv"), static_cast<uintmax_t>(limit) + 512);

    TempDir out("bad-inputs-disk-out");
    // An earlier run's frames.csv must survive the failed rewrite untouched.
    const std::string old_text = "frame,time_s\n1,0\n";
    WriteBytes(out / "frames.csv", old_text);
    const CommandResult r = RunWithFileSizeLimit(
        limit, command + " " + ShellQuote(clip) + " --out " + ShellQuote(out.path()));
    SCOPED_TRACE(r.output);
    EXPECT_EQ(r.exit_code, 5);
    std::vector<std::string> error_lines;
    std::stringstream lines(r.output);
    for (std::string l; std::getline(lines, l);)
      if (l.rfind("aerowatch: error: ", 0) == 0) error_lines.push_back(l);
    ASSERT_EQ(error_lines.size(), 1u);
    EXPECT_NE(error_lines[0].find(out / "frames.csv"), std::string::npos);
    EXPECT_NE(error_lines[0].find("write failed (File too large)"), std::string::npos);
    EXPECT_EQ(r.output.find("Sanitizer"), std::string::npos);
    // No half-written file under a final name, no temporary left behind; the files written
    // before the failure are complete.
    EXPECT_EQ(ReadBytes(out / "frames.csv"), old_text);
    for (const auto& e : fs::directory_iterator(out.path())) {
      const std::string name = e.path().filename().string();
      EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
      if (name != "frames.csv") {
        EXPECT_EQ(fs::file_size(e.path()), fs::file_size(full / name)) << name;
      }
    }
  }
}

// /dev/full (a character device 1,7, made in a temporary folder) named as an output file
// (frames.csv of `track`, the file of `params --out`): the write fails, the error names the file
// and says why, exit 5, and the device node stays a device.
TEST(BadInputs, AFullDeviceAsAnOutputFileFailsNamingTheFileWithExit5) {
  namespace fs = std::filesystem;
  TempDir fixtures("bad-inputs-devfull");
  const std::string clip = fixtures / "clip.mkv";
  WriteScene(clip, 160, 120, 20, VideoWriterOptions{});
  const std::string out = fixtures / "out", node = fixtures / "out/frames.csv";
  fs::create_directories(out);
  if (::mknod(node.c_str(), S_IFCHR | 0644, makedev(1, 7)) != 0)
    GTEST_SKIP() << "cannot create device nodes here";
  struct Run {
    std::string args, file;
  };
  for (const Run& run : {Run{"track " + ShellQuote(clip) + " --out " + ShellQuote(out), node},
                         Run{"params --out " + ShellQuote(node), node}}) {
    const CommandResult r = RunAerowatch(run.args);
    SCOPED_TRACE(run.args + "\n" + r.output);
    EXPECT_EQ(r.exit_code, 5);
    EXPECT_NE(
        r.output.find("aerowatch: error: " + run.file + ": write failed (No space left on device)"),
        std::string::npos);
    struct stat st {};
    ASSERT_EQ(::lstat(node.c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node was replaced by a file";
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace aw::test
