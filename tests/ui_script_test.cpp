// Scripted sessions (`aerowatch gui CLIP --script FILE`, ui/script.hpp): each command does what
// it says, and a bad line is a one-line error naming it (exit 2) before anything runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/track_eval.hpp"
#include "core/io/mot_io.hpp"
#include "tests/test_support.hpp"
#include "tests/ui_support.hpp"
#include "ui/ab_compare.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/script.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;

std::string BundledClip() {
  return test::SourceDir() + "/assets/clips/default/clip.mp4";
}

std::string WriteScript(const test::TempDir& dir, const std::string& text) {
  const std::string path = dir / "script.txt";
  std::ofstream(path) << text;
  return path;
}

test::CommandResult RunScriptFile(const std::string& clip, const std::string& script) {
  return test::RunAerowatch("gui " + test::ShellQuote(clip) + " --script " +
                            test::ShellQuote(script) + " --width 640 --height 400");
}

// The line number an error names ("NAME:LINE: ...").
void ExpectErrorAtLine(const test::CommandResult& r, const std::string& script, int line,
                       const std::string& words) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(script + ":" + std::to_string(line) + ": "), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(words), std::string::npos) << r.output;
}

TEST(UiScript, AnUnknownCommandIsAnErrorNamingItsLineBeforeAnythingRuns) {
  test::TempDir dir("ui_script_unknown");
  const std::string out = dir / "exported";
  const std::string script =
      WriteScript(dir, "# a comment\n\nset detect.adaptive_k=9\nexport " + out + "\nscreenshot " +
                           (dir / "s.png") + "\nfrobnicate 3\n");
  const test::CommandResult r = RunScriptFile(BundledClip(), script);
  ExpectErrorAtLine(r, script, 6, "unknown command 'frobnicate'");
  EXPECT_FALSE(fs::exists(out));  // the export before it did not run
  EXPECT_FALSE(fs::exists(dir / "s.png"));
}

TEST(UiScript, EveryBadArgumentNamesItsLine) {
  test::TempDir dir("ui_script_bad");
  const Params defaults;
  struct Case {
    std::string text;
    int line;
    std::string words;
  };
  const Case cases[] = {
      {"seek 10\nseek 0\n", 2, "not a frame number"},
      {"wait\nseek ten\n", 2, "not a frame number"},
      {"set no.such_key=1\n", 1, "unknown parameter 'no.such_key'"},
      {"wait\n\nset detect.adaptive_k=abc\n", 3, "detect.adaptive_k"},
      {"set detect.adaptive_k=1e9\n", 1, "outside"},
      {"set detect.adaptive_k\n", 1, "usage: set KEY=VALUE"},
      {"wait now\n", 1, "usage: wait"},
      {"export\n", 1, "usage: export DIR"},
      {"quit\nexport a b\n", 2, "usage: export DIR"},
      {"undo\n", 1, "undo: no parameter change to undo"},
      {"set detect.adaptive_k=9\nundo\nundo\n", 3, "no parameter change to undo"},
      {"set detect.adaptive_k=9\nredo\n", 2, "redo: no parameter change to redo"},
      {"set detect.adaptive_k=9\nundo\nset detect.threshold=30\nredo\n", 4, "redo"},
      {"undo 2\n", 1, "usage: undo"},
      {"split on\npin\n", 1, "split on: nothing pinned as A"},
      {"pin\nsplit yes\n", 2, "split: 'yes' is not on or off"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    try {
      (void)ui::ParseScript(c.text, "s.txt", defaults);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage);
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("s.txt:" + std::to_string(c.line) + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(c.words), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  // A seek past the clip's end is found once the clip is open, still before anything runs.
  const std::string out = dir / "exported";
  const std::string script = WriteScript(dir, "export " + out + "\nseek 301\n");
  ExpectErrorAtLine(RunScriptFile(BundledClip(), script), script, 2, "the clip has 300 frames");
  EXPECT_FALSE(fs::exists(out));
}

TEST(UiScript, SetAndSeekChangeTheParametersAndTheFrameAsThePanelsDo) {
  ui::OsmesaTarget target(cv::Size(640, 400));
  ui::App app(&target);
  app.OpenProcessor(std::make_unique<test::SyntheticProcessor>(40), "synthetic");
  const std::uint64_t version = app.params_version();
  const auto script = ui::ParseScript("set detect.adaptive_k=9\nseek 12\n", "s", Params{});
  ui::RunScript(script, &app);
  EXPECT_DOUBLE_EQ(app.state().params.detect.adaptive_k, 9);
  EXPECT_GT(app.params_version(), version);
  EXPECT_EQ(app.state().current_frame, 11);  // 1-based in the script
  ASSERT_TRUE(app.WaitForCurrent(30));
  app.RunFrame(1.0 / 60);
  ASSERT_TRUE(app.shown());
  EXPECT_EQ(app.shown()->result->frame_index, 11);
}

TEST(UiScript, WaitExportScreenshotAndQuitDoWhatTheySay) {
  test::TempDir dir("ui_script_run");
  const std::string a = dir / "a", b = dir / "b", png = dir / "view.png";
  const std::string script = WriteScript(
      dir, "seek 250\nwait\nexport " + a + "\nscreenshot " + png + "\nquit\nexport " + b + "\n");
  const test::CommandResult r = RunScriptFile(BundledClip(), script);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"tracks.csv", "events.json", "frames.csv"})
    EXPECT_TRUE(fs::is_regular_file(a + "/" + f)) << f;
  const auto rows = test::ReadCsvRecords(a + "/frames.csv");
  EXPECT_EQ(rows.size(), 300u);  // the whole clip, not a part of it
  const cv::Mat shot = cv::imread(png, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(shot.empty());
  EXPECT_EQ(shot.cols, 640);
  EXPECT_EQ(shot.rows, 400);
  cv::Scalar mean, sd;
  cv::meanStdDev(shot, mean, sd);
  EXPECT_GT(sd[0] + sd[1] + sd[2], 10);  // drawn, not a blank buffer
  EXPECT_FALSE(fs::exists(b));           // after quit nothing runs
}

// The file's bytes; for frames.csv without the *_ms columns (wall-clock times differ per run).
std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return fs::path(path).filename() == "frames.csv" ? test::WithoutTimingColumns(text) : text;
}

// Set A, set B, undo: A's parameters and byte for byte A's exported tracks and events (frames.csv
// but for its timing columns); redo: B's.
TEST(UiScript, UndoGivesBackTheEarlierParametersAndTheirTracks) {
  test::TempDir dir("ui_script_undo");
  const std::string a = dir / "a", b = dir / "b", undone = dir / "undone", redone = dir / "redone";
  const std::string script = WriteScript(
      dir, "set detect.adaptive_k=9\nexport " + a +
               "\nset detect.adaptive_k=22\nset track.max_coast_frames=3\nexport " + b +
               "\nundo\nundo\nexport " + undone + "\nredo\nredo\nexport " + redone + "\n");
  const test::CommandResult r = RunScriptFile(BundledClip(), script);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  bool any_differs = false;
  for (const char* f : {"tracks.csv", "events.json", "frames.csv"}) {
    SCOPED_TRACE(f);
    const std::string fa = Slurp(a + "/" + f), fb = Slurp(b + "/" + f);
    ASSERT_FALSE(fa.empty());
    any_differs = any_differs || fa != fb;
    EXPECT_EQ(Slurp(undone + "/" + f), fa);
    EXPECT_EQ(Slurp(redone + "/" + f), fb);
  }
  EXPECT_TRUE(any_differs) << "A and B give the same exports: the test cannot tell them apart";
}

}  // namespace
}  // namespace aw

namespace aw {
namespace {

// pin / compare: the tracks and warnings gained and lost between the pinned parameters (A) and
// the current ones (B) are those between `aerowatch track` with A and with B.
TEST(UiScript, CompareListsWhatTwoTrackRunsGainAndLose) {
  test::TempDir dir("ui_script_ab");
  const std::string diff = dir / "ab.txt", a = dir / "a", b = dir / "b";
  const std::string script =
      WriteScript(dir, "pin\nset detect.adaptive_k=7\nset track.show_min_hit_ratio=0.3\ncompare " +
                           diff + "\n");
  const test::CommandResult g = RunScriptFile(BundledClip(), script);
  ASSERT_EQ(g.exit_code, 0) << g.output;
  ASSERT_EQ(
      test::RunAerowatch("track " + test::ShellQuote(BundledClip()) + " --out " + a).exit_code, 0);
  ASSERT_EQ(test::RunAerowatch("track " + test::ShellQuote(BundledClip()) + " --out " + b +
                               " --set detect.adaptive_k=7 --set track.show_min_hit_ratio=0.3")
                .exit_code,
            0);
  const ui::TrackDiff d =
      ui::CompareTrackRuns(ReadMotCsv(a + "/tracks.csv"), ReadEventsJson(a + "/events.json"),
                           ReadMotCsv(b + "/tracks.csv"), ReadEventsJson(b + "/events.json"));
  EXPECT_FALSE(d.gained.empty() && d.lost.empty()) << "the change made no difference to compare";
  EXPECT_EQ(ReadFileText(diff), ui::FormatTrackDiff(d));
}

TEST(UiScript, CompareWithNothingPinnedIsAnErrorNamingItsLine) {
  test::TempDir dir("ui_script_ab_bad");
  const std::string script = WriteScript(dir, "set detect.adaptive_k=9\ncompare x.txt\npin\n");
  ExpectErrorAtLine(RunScriptFile(BundledClip(), script), script, 2, "nothing pinned");
}

// Matching by box overlap: a track of B over a track of A is the same track (its warning,
// absent in A, is gained); A's other track and its warning are lost; B's far track is gained.
TEST(AbCompare, MatchesTracksByOverlapAndListsWhatIsGainedAndLost) {
  std::vector<MotRow> ra, rb;
  const auto row = [](int frame, int id, double x, double y) {
    MotRow r;
    r.frame = frame;
    r.id = id;
    r.x_px = x;
    r.y_px = y;
    r.w_px = r.h_px = 10;
    return r;
  };
  for (int f = 1; f <= 10; ++f) ra.push_back(row(f, 1, 0, 0));
  for (int f = 5; f <= 8; ++f) ra.push_back(row(f, 2, 50, 50));
  for (int f = 2; f <= 10; ++f) rb.push_back(row(f, 7, 1, 0));
  for (int f = 20; f <= 25; ++f) rb.push_back(row(f, 8, 200, 100));
  EventsFile ea, eb;
  ea.warnings.push_back({2, 7, 0, 0.9, {}, 1});
  eb.warnings.push_back({7, 9, 0, 0.9, {}, 1});
  const ui::TrackDiff d = ui::CompareTrackRuns(ra, ea, rb, eb);
  ASSERT_EQ(d.matched.size(), 1u);
  EXPECT_EQ(d.matched[0].a.id, 1);
  EXPECT_EQ(d.matched[0].b.id, 7);
  EXPECT_EQ(d.matched[0].overlapping_frames, 9);
  ASSERT_EQ(d.lost.size(), 1u);
  EXPECT_EQ(d.lost[0].id, 2);
  ASSERT_EQ(d.gained.size(), 1u);
  EXPECT_EQ(d.gained[0].id, 8);
  ASSERT_EQ(d.warnings_lost.size(), 1u);
  EXPECT_EQ(d.warnings_lost[0].warning_frame, 7);
  ASSERT_EQ(d.warnings_gained.size(), 1u);
  EXPECT_EQ(d.warnings_gained[0].id, 7);
  EXPECT_EQ(ui::FormatTrackDiff(d),
            "lost A2 frames 5-8\ngained B8 frames 20-25\nwarning lost A2 at frame 7\n"
            "warning gained B7 at frame 9\nmatched A1 B7 frames 1-10 -> 2-10, warning none -> 9\n");
}

}  // namespace
}  // namespace aw

namespace aw {
namespace {

// tab NAME [SEARCH]: the tab comes to the front (the Parameters tab draws its rows, filtered by
// the search text); an unknown tab is an error naming its line.
TEST(UiScript, TabBringsASidePanelTabToTheFrontWithItsSearch) {
  ui::OsmesaTarget target(cv::Size(1280, 800));
  ui::App app(&target);
  ASSERT_TRUE(app.Open(BundledClip()));
  app.RunFrame(1.0 / 60);
  EXPECT_TRUE(app.param_rows_drawn().empty());  // the Layers tab is in front at first
  ui::RunScript(ui::ParseScript("tab Parameters adaptive\n", "s", app.state().params), &app);
  ASSERT_FALSE(app.param_rows_drawn().empty());
  for (const std::string& key : app.param_rows_drawn())
    EXPECT_NE(key.find("adaptive"), std::string::npos) << key;
  ui::RunScript(ui::ParseScript("tab Layers\n", "s", app.state().params), &app);
  EXPECT_TRUE(app.param_rows_drawn().empty());
  test::TempDir dir("ui_script_tab");
  const std::string script = WriteScript(dir, "wait\ntab Options\n");
  ExpectErrorAtLine(RunScriptFile(BundledClip(), script), script, 2, "'Options'");
}

}  // namespace
}  // namespace aw

namespace aw {
namespace {

// Kalman-box green (colors::kTrackKalman, 40 235 80) in a BGRA screenshot pixel: a box drawn
// at full opacity, not the faint one of a tentative track nor the sky or the fields.
bool KalmanGreen(const cv::Vec4b& bgra) {
  return bgra[1] >= 190 && bgra[2] <= 110 && bgra[0] <= 140;
}

// Kalman-green pixels of the screenshot within 2 px of the left edge of image box `r` (a
// tracks.csv row) as the left or the right view of the viewport draws it.
int GreenOnLeftEdge(const cv::Mat& shot, const ui::ViewportReadout& v, const MotRow& r,
                    bool right) {
  const ImVec2 top =
      v.ImageToScreen(static_cast<float>(r.x_px) - 0.5f, static_cast<float>(r.y_px) - 0.5f, right);
  const ImVec2 bottom = v.ImageToScreen(static_cast<float>(r.x_px) - 0.5f,
                                        static_cast<float>(r.y_px + r.h_px) - 0.5f, right);
  int n = 0;
  for (int y = static_cast<int>(top.y) - 1; y <= static_cast<int>(bottom.y) + 1; ++y)
    for (int x = static_cast<int>(top.x) - 2; x <= static_cast<int>(top.x) + 2; ++x)
      if (x >= 0 && y >= 0 && x < shot.cols && y < shot.rows &&
          KalmanGreen(shot.at<cv::Vec4b>(y, x)))
        ++n;
  return n;
}

bool Near(const MotRow& a, const MotRow& b, double margin_px) {
  return a.x_px - margin_px < b.x_px + b.w_px && b.x_px < a.x_px + a.w_px + margin_px &&
         a.y_px - margin_px < b.y_px + b.h_px && b.y_px < a.y_px + a.h_px + margin_px;
}

// split on: with A pinned at the defaults and B at a detect.adaptive_k that loses a track of A
// (`aerowatch track` with each), the left view of a screenshot has that track's green Kalman
// box where A's tracks.csv puts it and the right view has not, while the right view has B's
// own track at its box; split off (or the A key) leaves one view.
TEST(UiScript, SplitViewDrawsThePinnedTracksLeftAndTheCurrentTracksRight) {
  test::TempDir dir("ui_script_split");
  const std::string a = dir / "a", b = dir / "b", png = dir / "split.png";
  const std::string clip = test::ShellQuote(BundledClip());
  ASSERT_EQ(test::RunAerowatch("track " + clip + " --out " + a).exit_code, 0);
  ASSERT_EQ(
      test::RunAerowatch("track " + clip + " --out " + b + " --set detect.adaptive_k=40").exit_code,
      0);
  const std::vector<MotRow> ra = ReadMotCsv(a + "/tracks.csv"), rb = ReadMotCsv(b + "/tracks.csv");
  const ui::TrackDiff d = ui::CompareTrackRuns(ra, ReadEventsJson(a + "/events.json"), rb,
                                               ReadEventsJson(b + "/events.json"));
  ASSERT_FALSE(d.lost.empty()) << "detect.adaptive_k=40 loses no track: nothing to look for";
  // A frame of a lost track where B has a track, none of B's near the lost one's box.
  MotRow lost, kept;
  for (const ui::TrackSpan& span : d.lost) {
    for (const MotRow& r : ra) {
      if (r.id != span.id || lost.frame != 0) continue;
      bool clear = true, has_b = false;
      for (const MotRow& q : rb) {
        if (q.frame != r.frame) continue;
        clear = clear && !Near(r, q, 6);
        if (!has_b) kept = q;
        has_b = true;
      }
      if (clear && has_b) lost = r;
    }
  }
  ASSERT_NE(lost.frame, 0) << "no frame shows a lost track of A apart from B's tracks";

  ui::OsmesaTarget target(cv::Size(1920, 1080));
  ui::App app(&target);
  ASSERT_TRUE(app.Open(BundledClip()));
  ui::RunScript(ui::ParseScript("seek " + std::to_string(lost.frame) +
                                    "\npin\nset detect.adaptive_k=40\nsplit on\nwait\nscreenshot " +
                                    png + "\n",
                                "s", app.state().params),
                &app);
  ASSERT_TRUE(app.state().split_ab);
  const ui::ViewportReadout v = app.viewport();
  ASSERT_GT(v.right_max.x, v.right_min.x);   // two views
  EXPECT_GE(v.right_min.x, v.canvas_max.x);  // B's right of A's
  const cv::Mat shot = cv::imread(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(shot.type(), CV_8UC4);
  SCOPED_TRACE("lost A" + std::to_string(lost.id) + " at frame " + std::to_string(lost.frame));
  EXPECT_GT(GreenOnLeftEdge(shot, v, lost, false), 0) << "A's view lacks A's track";
  EXPECT_EQ(GreenOnLeftEdge(shot, v, lost, true), 0) << "B's view shows a track B lost";
  EXPECT_GT(GreenOnLeftEdge(shot, v, kept, true), 0) << "B's view lacks B's own track";

  ui::RunScript(ui::ParseScript("split off\n", "s", app.state().params), &app);
  EXPECT_FALSE(app.state().split_ab);
  EXPECT_EQ(app.viewport().right_max.x, 0);
  test::PressKey(&app, ui::Key::kA);  // the hotkey
  app.RunFrame(1.0 / 60);
  EXPECT_TRUE(app.state().split_ab);
  EXPECT_GT(app.viewport().right_max.x, 0);
}

}  // namespace
}  // namespace aw
