// `aerowatch report`'s inputs and outputs through the real binary: every input is checked before
// the first frame (nothing is written when one is bad), a truncated clip gives `track`'s exit
// code and says so on the page and in summary.json, a rerun into a folder leaves no file of an
// earlier run behind (and keeps the user's own files), and --compare names what differs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/common/fs_util.hpp"
#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using aw::test::ShellQuote;
using nlohmann::json;

// A small textured pan with a bright block moving across it (features, homographies and
// detections run), `n` frames, H.264 in mkv.
void WriteClip(const std::string& path, int n) {
  aw::VideoWriterOptions o;
  o.gop_frames = 10;
  aw::VideoWriter w(path, 160, 120, o);
  cv::RNG rng(5);
  cv::Mat tex(30, 60, CV_8U), world, frame, bgr;
  rng.fill(tex, cv::RNG::UNIFORM, 40, 200);
  cv::resize(tex, world, cv::Size(240, 150), 0, 0, cv::INTER_CUBIC);
  for (int k = 0; k < n; ++k) {
    world(cv::Rect(k % 80, 0, 160, 120)).copyTo(frame);
    cv::rectangle(frame, cv::Rect(30 + (2 * k) % 100, 40, 8, 6), cv::Scalar(255), cv::FILLED);
    cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
    w.Write(bgr);
  }
  w.Close();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

int Lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

std::string Report(const std::string& clip, const std::string& out, const std::string& extra) {
  return "report " + ShellQuote(clip) + " --out " + ShellQuote(out) + extra;
}

class ReportInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("DISPLAY");
    clip_ = dir_ / "clip.mkv";
    WriteClip(clip_, 24);
  }
  aw::test::TempDir dir_{"report-inputs"};
  std::string clip_;
};

TEST_F(ReportInputs, MissingGroundTruthFolderFailsBeforeTheFirstFrameAndWritesNothing) {
  const std::string out = dir_ / "out";
  const auto r = aw::test::RunAerowatch(Report(clip_, out, " --gt " + ShellQuote(dir_ / "nope")));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("nope: no such ground-truth folder"), std::string::npos) << r.output;
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.find("report:"), std::string::npos) << "no progress: no frame was read";
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ReportInputs, EmptyGroundTruthFolderNamesTheMissingGtCsvAndWritesNothing) {
  const std::string gt = dir_ / "gt";
  fs::create_directories(gt);
  const std::string out = dir_ / "out";
  const auto r = aw::test::RunAerowatch(Report(clip_, out, " --gt " + ShellQuote(gt)));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("gt.csv: missing"), std::string::npos) << r.output;
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_FALSE(fs::exists(out + "/tracks.csv"));
}

TEST_F(ReportInputs, DamagedGtCsvOrGtObjectsJsonFailBeforeTheFirstFrame) {
  const std::string gt = dir_ / "gt";
  fs::create_directories(gt);
  WriteText(gt + "/gt.csv", "1,1,10,10,5,5,1,1,1\n2,1,ten,10,5,5,1,1,1\n");
  const std::string out = dir_ / "out";
  auto r = aw::test::RunAerowatch(Report(clip_, out, " --gt " + ShellQuote(gt)));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("gt.csv"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  WriteText(gt + "/gt.csv", "1,1,10,10,5,5,1,1,1\n");
  WriteText(gt + "/gt_objects.json", "{\"objects\": [ {\"id\": 1, ");
  r = aw::test::RunAerowatch(Report(clip_, out, " --gt " + ShellQuote(gt)));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("gt_objects.json"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("report:"), std::string::npos) << "no frame was read: " << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ReportInputs, CompareTargetIsCheckedBeforeTheFirstFrame) {
  const std::string out = dir_ / "out";
  auto r = aw::test::RunAerowatch(Report(clip_, out, " --compare " + ShellQuote(dir_ / "nope")));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("no such parameter file or report folder"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  // A bad parameter file: the parameter exit code, naming the file.
  WriteText(dir_ / "bad.json", "{\"detect\": {\"threshold\": -5}}");
  r = aw::test::RunAerowatch(Report(clip_, out, " --compare " + ShellQuote(dir_ / "bad.json")));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // A folder that is not a report.
  fs::create_directories(dir_ / "plain");
  r = aw::test::RunAerowatch(Report(clip_, out, " --compare " + ShellQuote(dir_ / "plain")));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("not a report folder"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ReportInputs, TruncatedClipExitsAsTrackDoesAndThePageAndSummarySaySo) {
  const std::string cut = dir_ / "truncated.mkv";
  WriteClip(cut, 80);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  const std::string out = dir_ / "out", track_out = dir_ / "track";
  const auto t =
      aw::test::RunAerowatch("track " + ShellQuote(cut) + " --out " + ShellQuote(track_out));
  ASSERT_EQ(t.exit_code, 6) << t.output;
  const auto r = aw::test::RunAerowatch(Report(cut, out, ""));
  EXPECT_EQ(r.exit_code, t.exit_code) << r.output;
  EXPECT_NE(r.output.find("truncated"), std::string::npos) << r.output;
  const json sum = json::parse(aw::ReadFileText(out + "/summary.json"));
  EXPECT_FALSE(sum["input"]["complete"].get<bool>());
  EXPECT_TRUE(sum["input"]["truncated"].get<bool>());
  EXPECT_NE(sum["input"]["note"].get<std::string>().find("truncated"), std::string::npos);
  EXPECT_LT(sum["input"]["frames"].get<int>(), 80);
  const std::string html = aw::ReadFileText(out + "/index.html");
  EXPECT_NE(html.find("id=\"incomplete\""), std::string::npos);
  EXPECT_NE(html.find("the file is truncated"), std::string::npos);
  // The same frames as `track` kept.
  EXPECT_EQ(aw::ReadFileText(out + "/tracks.csv"), aw::ReadFileText(track_out + "/tracks.csv"));
}

TEST_F(ReportInputs, RerunRemovesFilesOfAnEarlierReportAndKeepsTheUsersOwn) {
  const std::string out = dir_ / "out";
  fs::create_directories(out);
  // What an earlier report of another clip left, and files that are the user's.
  for (const char* f : {"warning_frame_243.png", "warning_frame_243.jpg", "track_99_first.png",
                        "track_99_largest.jpg", "filmstrip_track_99.jpg", "overlay.mp4",
                        "eval.json", "contact_sheet.png"})
    WriteText(out + "/" + f, "stale");
  for (const char* f : {"notes.txt", "warning_frame_mine.png", "track_99_holiday.jpg"})
    WriteText(out + "/" + f, "mine");
  fs::create_directories(out + "/compare");
  WriteText(out + "/compare/tracks.csv", "stale");
  const auto r = aw::test::RunAerowatch(Report(clip_, out, ""));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json sum = json::parse(aw::ReadFileText(out + "/summary.json"));
  std::vector<std::string> listed = sum["files"].get<std::vector<std::string>>();
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    if (n == "notes.txt" || n == "warning_frame_mine.png" || n == "track_99_holiday.jpg") {
      EXPECT_EQ(aw::ReadFileText(e.path().string()), "mine") << n;
      continue;
    }
    EXPECT_NE(std::find(listed.begin(), listed.end(), n), listed.end())
        << n << " is left from the earlier run";
  }
  for (const std::string& f : listed) EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(out + "/compare"));
}

TEST_F(ReportInputs, CompareWithAParameterFileListsWhatDiffersAndBothTimelines) {
  WriteText(dir_ / "other.json", "{\"detect\": {\"threshold\": 31}}");
  const std::string out = dir_ / "out";
  const auto r =
      aw::test::RunAerowatch(Report(clip_, out, " --compare " + ShellQuote(dir_ / "other.json")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json sum = json::parse(aw::ReadFileText(out + "/summary.json"));
  ASSERT_TRUE(sum.contains("compare"));
  EXPECT_EQ(sum["compare"]["params_differ"], json::array({"detect.threshold"}));
  EXPECT_TRUE(fs::exists(out + "/compare/tracks.csv"));
  EXPECT_TRUE(fs::exists(out + "/timeline_compare.png"));
  const std::string html = aw::ReadFileText(out + "/index.html");
  EXPECT_NE(html.find("id=\"compare\""), std::string::npos);
  EXPECT_NE(html.find("<td>detect.threshold</td>"), std::string::npos);
  // Kept + gained = this run's warnings, kept + lost = the other's.
  const json ev = json::parse(aw::ReadFileText(out + "/events.json"));
  const json oev = json::parse(aw::ReadFileText(out + "/compare/events.json"));
  EXPECT_EQ(sum["compare"]["warnings_kept"].size() + sum["compare"]["warnings_gained"].size(),
            ev["warnings"].size());
  EXPECT_EQ(sum["compare"]["warnings_kept"].size() + sum["compare"]["warnings_lost"].size(),
            oev["warnings"].size());
}

TEST_F(ReportInputs, CompareWithAReportOfAnotherClipIsRefused) {
  const std::string other_clip = dir_ / "other.mkv";
  WriteClip(other_clip, 12);
  const std::string a = dir_ / "a";
  ASSERT_EQ(aw::test::RunAerowatch(Report(other_clip, a, "")).exit_code, 0);
  const std::string out = dir_ / "out";
  const auto r = aw::test::RunAerowatch(Report(clip_, out, " --compare " + ShellQuote(a)));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("a report of another clip"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The bundled clip against an earlier report of it whose warning rule cannot fire: the warning
// is gained, none kept or lost, and the earlier run's parameter is named.
TEST(ReportCompareBundledClip, AnEarlierReportFolderGivesTheWarningsGainedAndLost) {
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-compare");
  const std::string clip = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  const std::string before = dir / "before", after = dir / "after";
  const auto b = aw::test::RunAerowatch(Report(clip, before, " --set collision.max_miss_sizes=0"));
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const auto a = aw::test::RunAerowatch(Report(clip, after, " --compare " + ShellQuote(before)));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const json sum = json::parse(aw::ReadFileText(after + "/summary.json"));
  const json ev = json::parse(aw::ReadFileText(after + "/events.json"));
  ASSERT_FALSE(ev["warnings"].empty()) << "the bundled clip warns with the defaults";
  EXPECT_EQ(sum["compare"]["warnings_gained"].size(), ev["warnings"].size());
  EXPECT_TRUE(sum["compare"]["warnings_lost"].empty());
  EXPECT_TRUE(sum["compare"]["warnings_kept"].empty());
  EXPECT_EQ(sum["compare"]["params_differ"], json::array({"collision.max_miss_sizes"}));
  const std::string html = aw::ReadFileText(after + "/index.html");
  EXPECT_NE(html.find("<td>gained</td>"), std::string::npos);
  EXPECT_NE(html.find("warned in this run only"), std::string::npos);
}

}  // namespace

namespace {

TEST(ReportSuiteCompare, BadParameterFileIsRefusedBeforeAnyScenarioIsRendered) {
  aw::test::TempDir dir("report-suite-bad");
  WriteText(dir / "bad.json", "{\"detect\": {\"threshold\": -5}}");
  const std::string out = dir / "suite";
  const auto r =
      aw::test::RunAerowatch("report-suite --out " + ShellQuote(out) +
                             " --scenario sky_only --compare " + ShellQuote(dir / "bad.json"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out + "/scenes"));
}

// The bundled approach with a parameter file whose warning rule cannot fire: the index puts the
// two runs side by side, and the other run warned nothing.
TEST(ReportSuiteCompare, EveryScenarioGetsBothRunsSideBySide) {
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-suite-compare");
  WriteText(dir / "strict.json", "{\"collision\": {\"max_miss_sizes\": 0}}");
  const std::string out = dir / "suite";
  const auto r = aw::test::RunAerowatch("report-suite --out " + ShellQuote(out) +
                                        " --scenario approach_with_crossing --compare " +
                                        ShellQuote(dir / "strict.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json suite = json::parse(aw::ReadFileText(out + "/suite.json"));
  ASSERT_EQ(suite["scenarios"].size(), 1u);
  const json& s = suite["scenarios"][0];
  ASSERT_TRUE(s.contains("other"));
  EXPECT_EQ(s["other"]["warnings"], 0);
  EXPECT_EQ(s["other"]["approaching_warned"], 0);
  const std::string html = aw::ReadFileText(out + "/index.html");
  EXPECT_NE(html.find("id=\"suite-compare\""), std::string::npos);
  const json sum = json::parse(aw::ReadFileText(out + "/approach_with_crossing/summary.json"));
  EXPECT_EQ(sum["compare"]["params_differ"], json::array({"collision.max_miss_sizes"}));
  EXPECT_EQ(sum["compare"]["warnings_gained"].size(), s["warnings"].get<size_t>());
}

}  // namespace
