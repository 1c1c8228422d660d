// The analysis tool's file features and seek semantics on real clips, headless through OSMesa,
// scripted through the real views and commands: drag and drop, the ground-truth layer, export
// of the view as PNG and of tracks/events as `aerowatch track` writes them, far seeks that
// show the sequential result (or say they are approximate), the colour frame, track labels
// that never overlap, and the inspector's line on how the flow was searched.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "core/common/fs_util.hpp"
#include "core/eval/detect_eval.hpp"
#include "core/features/feature_tracker.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/track/track_frame.hpp"
#include "core/video/video_source.hpp"
#include "core/video/video_writer.hpp"
#include "tests/detect_scene.hpp"
#include "tests/test_support.hpp"
#include "tests/ui_support.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/panels.hpp"

namespace {

using aw::ui::App;
using aw::ui::Layer;

// A camera panning over a seeded texture (3 px/frame) with a bright box flying right and
// growing: a moving object on a moving background. Colour: the texture is tinted green so a
// colour frame and its gray plane differ. Lossless (ffv1) so the test sees what it drew.
std::string MakeClip(const aw::test::TempDir& dir, const std::string& name, cv::Size size,
                     int frames) {
  const std::string path = dir / name;
  aw::VideoWriterOptions o;
  o.codec = "ffv1";
  aw::VideoWriter w(path, size.width, size.height, o);
  cv::RNG rng(5);
  cv::Mat small(size.height / 6 + 2, size.width / 6 + 3 * frames / 6 + 4, CV_8U);
  rng.fill(small, cv::RNG::UNIFORM, 30, 200);
  cv::Mat world;
  cv::resize(small, world, cv::Size(small.cols * 6, small.rows * 6), 0, 0, cv::INTER_CUBIC);
  cv::Mat gray, bgr;
  for (int k = 0; k < frames; ++k) {
    world(cv::Rect(3 * k, 0, size.width, size.height)).copyTo(gray);
    const int s = 8 + k / 3;
    cv::rectangle(gray, cv::Rect(size.width / 5 + 5 * k, size.height / 3, s + 4, s),
                  cv::Scalar(250), cv::FILLED);
    cv::Mat planes[3] = {gray * 0.6, gray, gray * 0.7};
    cv::merge(planes, 3, bgr);
    w.Write(bgr);
  }
  w.Close();
  return path;
}

void Settle(App* app) {
  ASSERT_TRUE(app->WaitForCurrent(60));
  app->RunFrame(1.0 / 60);
  app->RunFrame(1.0 / 60);
}

// Waits until the whole-clip pass is through the clip under the current parameters.
std::shared_ptr<const aw::ui::ClipHistory> WaitForPass(App* app) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(300)) {
    auto h = app->session()->History();
    if (h && h->frames_done >= h->frame_count && h->params_version == app->params_version())
      return h;
    app->RunFrame(1.0 / 60);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return nullptr;
}

cv::Mat ViewportPixels(App* app) {
  const cv::Mat all = app->target()->ReadPixels();
  const auto& v = app->viewport();
  const cv::Rect r(cv::Point(static_cast<int>(v.canvas_min.x), static_cast<int>(v.canvas_min.y)),
                   cv::Point(static_cast<int>(v.canvas_max.x), static_cast<int>(v.canvas_max.y)));
  return all(r & cv::Rect(0, 0, all.cols, all.rows)).clone();
}

// Only the frame and `keep` visible.
void OnlyLayer(App* app, Layer keep) {
  for (int i = 0; i < aw::ui::kLayerCount; ++i) {
    const Layer l = static_cast<Layer>(i);
    app->Apply(aw::ui::cmd::SetLayer{l, l == keep, 1.0f});
  }
}

class UiFeatures : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new aw::test::TempDir("ui-features");
    clip_ = MakeClip(*dir_, "pan.mkv", cv::Size(480, 270), 36);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    target_ = std::make_unique<aw::ui::OsmesaTarget>(cv::Size(1280, 800));
    app_ = std::make_unique<App>(target_.get());
  }
  static aw::test::TempDir* dir_;
  static std::string clip_;
  std::unique_ptr<aw::ui::OsmesaTarget> target_;
  std::unique_ptr<App> app_;
};
aw::test::TempDir* UiFeatures::dir_ = nullptr;
std::string UiFeatures::clip_;

TEST_F(UiFeatures, DroppingAVideoOnTheWindowOpensIt) {
  ASSERT_EQ(app_->state().frame_count, 0);
  app_->RunFrame(1.0 / 60);
  target_->Drop({clip_});
  app_->RunFrame(1.0 / 60);
  // The drop became an OpenFile command, and the session opened the clip.
  bool open_cmd = false;
  for (const auto& c : app_->last_commands())
    if (const auto* o = std::get_if<aw::ui::cmd::OpenFile>(&c)) open_cmd = o->path == clip_;
  EXPECT_TRUE(open_cmd);
  EXPECT_EQ(app_->state().video_path, clip_);
  EXPECT_EQ(app_->state().frame_count, 36);
  EXPECT_EQ(app_->state().width_px, 480);
  ASSERT_NE(app_->session(), nullptr);
  Settle(app_.get());
  EXPECT_EQ(app_->shown()->result->frame_index, 0);
  EXPECT_EQ(app_->shown()->result->gray.cols, 480);
  // A dropped file that is not a video: one line in the status bar, the clip stays open.
  const std::string junk = *dir_ / "junk.mp4";
  aw::WriteFileAtomic(junk, "not a video");
  target_->Drop({junk});
  app_->RunFrame(1.0 / 60);
  EXPECT_EQ(app_->state().video_path, clip_);
  EXPECT_NE(app_->state().status.find("junk.mp4"), std::string::npos) << app_->state().status;
}

TEST_F(UiFeatures, GroundTruthBesideTheClipIsDrawnAsALayer) {
  aw::test::TempDir dir("ui-gt");
  const std::string clip = MakeClip(dir, "clip.mkv", cv::Size(480, 270), 6);
  // One truth box on frame 3 (1-based in the file), nowhere near the moving box.
  aw::WriteFileAtomic(dir / "gt.csv", "3,7,300.0,200.0,60.0,40.0,1,1,1.0\n");
  ASSERT_TRUE(app_->Open(clip)) << app_->state().status;
  ASSERT_NE(app_->truth(2), nullptr);
  ASSERT_EQ(app_->truth(2)->size(), 1u);
  EXPECT_EQ(app_->truth(1)->size(), 0u);
  // Once the pass is through, nothing else on the viewport changes between the two renders
  // (no "approximate" note being replaced).
  ASSERT_NE(WaitForPass(app_.get()), nullptr);
  app_->Apply(aw::ui::cmd::Seek{2});
  OnlyLayer(app_.get(), Layer::kTruth);
  Settle(app_.get());
  ASSERT_FALSE(app_->shown()->approximate);
  const cv::Mat with = ViewportPixels(app_.get());
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kTruth, false, 1.0f});
  app_->RunFrame(1.0 / 60);
  const cv::Mat without = ViewportPixels(app_.get());
  cv::Mat diff, changed;
  cv::absdiff(with, without, diff);
  cv::cvtColor(diff, diff, cv::COLOR_RGBA2GRAY);
  cv::threshold(diff, changed, 20, 255, cv::THRESH_BINARY);
  ASSERT_GT(cv::countNonZero(changed), 100) << "no truth box drawn";
  // The changed pixels are the box (and its label below it): where the fitted frame puts image
  // rectangle (300, 200, 60, 40).
  const cv::Rect drawn = cv::boundingRect(changed);
  const double zoom = std::min(with.cols / 480.0, with.rows / 270.0);
  const double x0 = with.cols / 2.0 + (300 - 0.5 - 239.5) * zoom;
  const double y0 = with.rows / 2.0 + (200 - 0.5 - 134.5) * zoom;
  EXPECT_NEAR(drawn.x, x0, 3);
  EXPECT_NEAR(drawn.y, y0, 3);
  EXPECT_NEAR(drawn.width, 60 * zoom, 40);  // the "gt 7" label may stick out
  // On a frame without truth nothing is drawn.
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kTruth, true, 1.0f});
  app_->Apply(aw::ui::cmd::Seek{1});
  Settle(app_.get());
  const cv::Mat none_with = ViewportPixels(app_.get());
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kTruth, false, 1.0f});
  app_->RunFrame(1.0 / 60);
  EXPECT_EQ(aw::test::MeanAbsDiff(none_with, ViewportPixels(app_.get())), 0.0);
}

// With the track-before-detect channel on, the whole-clip pass records per track the
// statistics of the candidates that held it (the inspector's history): on exactly the frames
// where `aerowatch track --log` names the channel `tbd`, each at least tbd.threshold.
TEST(UiBundled, ThePassRecordsTheTbdStatisticOnTheFramesTheCliLogsAsTbd) {
  const std::string clip = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  if (!std::filesystem::exists(clip)) GTEST_SKIP() << clip << " not available";
  aw::test::TempDir dir("ui-tbd-history");
  const aw::test::CommandResult cli =
      aw::test::RunAerowatch("track " + aw::test::ShellQuote(clip) + " --out " +
                             aw::test::ShellQuote(dir / "run") + " --log --set tbd.enabled=true");
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  std::map<int, std::vector<int>> logged;  // track id -> 0-based frames held by tbd
  for (const auto& row : aw::test::ReadCsvRecords(dir / "run/track_log.csv"))
    if (row.at("channel") == "tbd")
      logged[std::stoi(row.at("id"))].push_back(std::stoi(row.at("frame")) - 1);
  ASSERT_FALSE(logged.empty()) << "no frame of the bundled clip is held by a tbd candidate";

  aw::ui::OsmesaTarget target(cv::Size(1280, 800));
  App app(&target);
  ASSERT_TRUE(app.Open(clip)) << app.state().status;
  app.Apply(aw::ui::cmd::SetParam{"tbd.enabled", 1});
  const auto history = WaitForPass(&app);
  ASSERT_NE(history, nullptr);
  std::map<int, std::vector<int>> recorded;
  for (const aw::ui::TrackSummary& t : history->tracks)
    for (const auto& [frame, s] : t.tbd_statistic) {
      recorded[t.id].push_back(frame);
      EXPECT_GE(s, app.state().params.tbd.threshold) << "track " << t.id << " frame " << frame;
    }
  EXPECT_EQ(recorded, logged);
}

TEST(UiBundled, TheBundledClipsGroundTruthLoads) {
  const std::string clip = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  if (!std::filesystem::exists(clip)) GTEST_SKIP() << clip << " not available";
  aw::ui::OsmesaTarget target(cv::Size(1280, 800));
  App app(&target);
  ASSERT_TRUE(app.Open(clip)) << app.state().status;
  ASSERT_NE(app.truth(0), nullptr);
  ASSERT_EQ(app.truth(0)->size(), 2u);  // gt.csv: frame 1 has objects 1 and 2
  EXPECT_EQ((*app.truth(0))[0].box.id, 1);
  EXPECT_DOUBLE_EQ((*app.truth(0))[0].box.x_px, 325.0);
  // The synthetic clip's gt_frames.csv adds each object's contrast and textured-ground share.
  EXPECT_GT((*app.truth(0))[0].contrast_gl, 0.0);
  EXPECT_GE((*app.truth(0))[0].ground_share, 0.0);
}

// With the track-before-detect channel on, its statistic layer draws the channel's grid of the
// shown frame as a heat map, one texel per cell: a cell of high statistic is painted, a cell of
// statistic 0 is left as the frame, and a scale with the threshold is drawn at the bottom left.
TEST_F(UiFeatures, TheTrackBeforeDetectStatisticLayerPaintsTheChannelsCellsWithAScale) {
  ASSERT_TRUE(app_->Open(clip_)) << app_->state().status;
  app_->Apply(aw::ui::cmd::SetParam{"tbd.enabled", 1});
  app_->Apply(aw::ui::cmd::SetParam{"tbd.threshold", 2});  // many cells above it on this clip
  for (int k = 1; k <= 24; ++k) {  // stepped: the integration runs frame after frame
    app_->Apply(aw::ui::cmd::Seek{k});
    Settle(app_.get());
  }
  const aw::FrameResult& r = *app_->shown()->result;
  ASSERT_EQ(r.frame_index, 24);
  ASSERT_FALSE(r.tbd.statistic_map.empty());
  EXPECT_EQ(r.tbd.statistic_map.size(), cv::Size(480 / r.tbd.cell_px, 270 / r.tbd.cell_px + 1));
  EXPECT_EQ(app_->shown()->tbd_statistic_rgba.size(), r.tbd.statistic_map.size());
  OnlyLayer(app_.get(), Layer::kTbdStatistic);
  app_->RunFrame(1.0 / 60);
  const cv::Mat with = ViewportPixels(app_.get());
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kTbdStatistic, false, 1.0f});
  app_->RunFrame(1.0 / 60);
  const cv::Mat without = ViewportPixels(app_.get());
  const double zoom = std::min(with.cols / 480.0, with.rows / 270.0);
  const auto screen = [&](cv::Point cell) {
    const double c = r.tbd.cell_px;
    return cv::Point(static_cast<int>(with.cols / 2.0 + ((cell.x + 0.5) * c - 240) * zoom),
                     static_cast<int>(with.rows / 2.0 + ((cell.y + 0.5) * c - 135) * zoom));
  };
  const auto changed = [&](cv::Point p) {
    const cv::Vec4b a = with.at<cv::Vec4b>(p), b = without.at<cv::Vec4b>(p);
    return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 30;
  };
  // The strongest cell in the upper half (the scale sits at the bottom left).
  const cv::Mat upper =
      r.tbd.statistic_map(cv::Rect(0, 0, r.tbd.statistic_map.cols, r.tbd.statistic_map.rows / 2));
  double hi = 0;
  cv::Point hi_at, zero_at(-1, -1);
  cv::minMaxLoc(upper, nullptr, &hi, nullptr, &hi_at);
  ASSERT_GT(hi, r.tbd.threshold);
  EXPECT_TRUE(changed(screen(hi_at))) << "cell " << hi_at << " of statistic " << hi;
  for (int y = 2; y < upper.rows && zero_at.x < 0; ++y)
    for (int x = 2; x < upper.cols - 2 && zero_at.x < 0; ++x)
      if (upper.at<float>(y, x) == 0.0f) zero_at = cv::Point(x, y);
  ASSERT_GE(zero_at.x, 0) << "no cell of statistic 0";
  EXPECT_FALSE(changed(screen(zero_at))) << "cell " << zero_at;
  // The scale: the palette's top colour appears in the bottom-left corner only with the layer.
  const cv::Rect corner(0, with.rows - 60, with.cols / 3, 60);
  cv::Mat diff;
  cv::absdiff(with(corner), without(corner), diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1) > 40), 200);
}

TEST_F(UiFeatures, ExportPngWritesTheViewportAsDrawn) {
  ASSERT_TRUE(app_->Open(clip_));
  app_->Apply(aw::ui::cmd::Seek{4});
  Settle(app_.get());
  const std::string png = *dir_ / "view.png";
  std::filesystem::remove(png);
  app_->Apply(aw::ui::cmd::ExportPng{png});
  app_->RunFrame(1.0 / 60);  // exported after this frame is drawn
  const cv::Mat drawn = ViewportPixels(app_.get());
  const cv::Mat file = cv::imread(png, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(file.empty()) << app_->state().status;
  ASSERT_EQ(file.size(), drawn.size());
  cv::Mat rgba;
  cv::cvtColor(file, rgba, cv::COLOR_BGRA2RGBA);
  EXPECT_LT(aw::test::MeanAbsDiff(rgba, drawn), 0.5);
  EXPECT_NE(app_->state().status.find("exported"), std::string::npos);
  // A folder that does not exist: one line in the status bar, no crash.
  app_->Apply(aw::ui::cmd::ExportPng{*dir_ / "missing/sub/v.png"});
  app_->RunFrame(1.0 / 60);
  EXPECT_EQ(app_->state().status.find("exported"), std::string::npos);
}

// The export buttons with the path field left empty: CLIPSTEM-fFRAME-pHASH.png, a new name
// when that one exists (the first file is never overwritten), and another hash after a change.
TEST_F(UiFeatures, AnExportWithoutANameIsNamedAfterClipFrameAndParametersAndNeverOverwrites) {
  namespace fs = std::filesystem;
  ASSERT_TRUE(app_->Open(clip_));
  app_->Apply(aw::ui::cmd::Seek{4});
  Settle(app_.get());
  const fs::path folder = *dir_ / "unnamed-exports";
  fs::create_directories(folder);
  const fs::path cwd = fs::current_path();
  fs::current_path(folder);
  app_->Apply(aw::ui::cmd::ExportPng{""});
  app_->RunFrame(1.0 / 60);
  const std::string next = app_->DefaultExportPath(".png");  // the next free name now
  app_->Apply(aw::ui::cmd::ExportPng{""});
  app_->RunFrame(1.0 / 60);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  const std::string hash = aw::ui::ParamsHash(app_->state().params);
  ASSERT_EQ(names.size(), 2u) << app_->state().status;
  EXPECT_EQ(names[0], "pan-f0005-p" + hash + "-2.png");
  EXPECT_EQ(names[1], "pan-f0005-p" + hash + ".png");
  EXPECT_EQ(next, "pan-f0005-p" + hash + "-2.png");
  EXPECT_NE(app_->state().status.find("pan-f0005-p" + hash + "-2.png"), std::string::npos);
  app_->Apply(aw::ui::cmd::SetParam{"detect.adaptive_k", 10});
  EXPECT_NE(aw::ui::ParamsHash(app_->state().params), hash);
  EXPECT_EQ(app_->DefaultExportPath("-tracks"),
            "pan-p" + aw::ui::ParamsHash(app_->state().params) + "-tracks");
  fs::current_path(cwd);
}

TEST(UiTracksTable, SortsByTheChosenColumnWithUnknownValuesLast) {
  std::vector<aw::ui::TrackSummary> t(4);
  for (int i = 0; i < 4; ++i) {
    t[i].id = i + 1;
    t[i].first_frame = 10 * i;
    t[i].last_frame = 10 * i + 5 + i;
    t[i].ttc_s = i == 2 ? std::nan("") : 4.0 - i;
    t[i].first_warning_frame = i == 1 ? 15 : -1;
  }
  std::vector<const aw::ui::TrackSummary*> rows;
  for (const auto& x : t) rows.push_back(&x);
  const auto ids = [&] {
    std::vector<int> v;
    for (const auto* r : rows) v.push_back(r->id);
    return v;
  };
  aw::ui::SortTrackRows(&rows, -1, true);  // no sort: warned first, then the longest
  EXPECT_EQ(ids(), (std::vector<int>{2, 4, 3, 1}));
  aw::ui::SortTrackRows(&rows, 0, false);  // id, descending
  EXPECT_EQ(ids(), (std::vector<int>{4, 3, 2, 1}));
  aw::ui::SortTrackRows(&rows, 6, true);  // tau ascending, the unknown one last
  EXPECT_EQ(ids(), (std::vector<int>{4, 2, 1, 3}));
  aw::ui::SortTrackRows(&rows, 6, false);  // tau descending, the unknown one still last
  EXPECT_EQ(ids(), (std::vector<int>{1, 2, 4, 3}));
}

// The plot's x-axis labels: the last is the clip's last frame (300, 302, one frame too), they
// start at frame 1, rise, and keep the asked-for spacing on screen at each plot width.
TEST(UiProbabilityPlot, AxisLabelsEndAtTheLastFrameAndKeepTheirSpacing) {
  EXPECT_TRUE(aw::ui::FrameAxisTicks(0, 800, 40).empty());
  EXPECT_EQ(aw::ui::FrameAxisTicks(1, 800, 40), (std::vector<int>{1}));
  for (const int frames : {2, 17, 281, 295, 300, 302, 9000}) {
    for (const float width : {60.0f, 420.0f, 850.0f, 1420.0f}) {
      SCOPED_TRACE(std::to_string(frames) + " frames, " + std::to_string(width) + " px");
      const float gap_px = 40;
      const std::vector<int> ticks = aw::ui::FrameAxisTicks(frames, width, gap_px);
      ASSERT_FALSE(ticks.empty());
      EXPECT_EQ(ticks.back(), frames);
      if (ticks.size() > 1) {
        EXPECT_EQ(ticks.front(), 1);
      }
      const float per_px = width / static_cast<float>(frames);
      for (size_t i = 1; i < ticks.size(); ++i) {
        EXPECT_GT(ticks[i], ticks[i - 1]);
        EXPECT_GE(static_cast<float>(ticks[i] - ticks[i - 1]) * per_px, gap_px - 1e-3f)
            << ticks[i - 1] << " and " << ticks[i] << " overlap";
      }
    }
  }
  // Round steps in between: 300 frames over 850 px, 40 px apart -> every 20 frames.
  const std::vector<int> t = aw::ui::FrameAxisTicks(300, 850, 40);
  ASSERT_GE(t.size(), 4u);
  EXPECT_EQ(t[1], 20);
  EXPECT_EQ(t[2], 40);
}

// Columns of frames.csv that are not timings.
std::string WithoutTimings(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    if (keep.empty())
      for (const std::string& h : cells)
        keep.push_back(h.size() < 3 || h.substr(h.size() - 3) != "_ms");
    for (size_t i = 0; i < cells.size(); ++i)
      if (i < keep.size() && keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

TEST_F(UiFeatures, ExportTracksWritesWhatTheTrackCommandWrites) {
  ASSERT_TRUE(app_->Open(clip_));
  const std::string out = *dir_ / "gui-tracks";
  // Before the pass has gone through the clip: says so, writes nothing.
  app_->Apply(aw::ui::cmd::ExportTracks{out});
  if (!app_->session()->History() || !app_->session()->History()->track_export) {
    EXPECT_NE(app_->state().status.find("still being computed"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(out + "/tracks.csv"));
  }
  ASSERT_NE(WaitForPass(app_.get()), nullptr);
  app_->Apply(aw::ui::cmd::ExportTracks{out});
  ASSERT_TRUE(std::filesystem::exists(out + "/tracks.csv")) << app_->state().status;

  const std::string ref = *dir_ / "cli-tracks";
  const auto r = aw::test::RunAerowatch("track " + aw::test::ShellQuote(clip_) + " --out " +
                                        aw::test::ShellQuote(ref));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string tracks = aw::ReadFileText(out + "/tracks.csv");
  EXPECT_EQ(tracks, aw::ReadFileText(ref + "/tracks.csv"));
  EXPECT_GT(std::count(tracks.begin(), tracks.end(), '\n'), 5) << "the moving box was not tracked";
  EXPECT_EQ(aw::ReadFileText(out + "/events.json"), aw::ReadFileText(ref + "/events.json"));
  EXPECT_EQ(WithoutTimings(aw::ReadFileText(out + "/frames.csv")),
            WithoutTimings(aw::ReadFileText(ref + "/frames.csv")));
  // After a detect.* change (the pass reruns only decoding + detection over the kept
  // homographies) the export follows the new parameters once recomputed, and still equals
  // `track` with those parameters.
  app_->Apply(aw::ui::cmd::SetParam{"detect.min_area_px", 600});
  app_->Apply(aw::ui::cmd::ExportTracks{out + "2"});
  EXPECT_FALSE(std::filesystem::exists(out + "2/tracks.csv")) << "exported stale tracks";
  ASSERT_NE(WaitForPass(app_.get()), nullptr);
  app_->Apply(aw::ui::cmd::ExportTracks{out + "2"});
  const auto r2 =
      aw::test::RunAerowatch("track " + aw::test::ShellQuote(clip_) + " --out " +
                             aw::test::ShellQuote(ref + "2") + " --set detect.min_area_px=600");
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const std::string tracks2 = aw::ReadFileText(out + "2/tracks.csv");
  EXPECT_EQ(tracks2, aw::ReadFileText(ref + "2/tracks.csv"));
  EXPECT_TRUE(tracks2 != tracks) << "the change made no difference: pick another value";
  EXPECT_EQ(WithoutTimings(aw::ReadFileText(out + "2/frames.csv")),
            WithoutTimings(aw::ReadFileText(ref + "2/frames.csv")));
}

// The sequential reference: the pipeline over the clip in order, frame k's result.
aw::FrameResultPtr Sequential(const std::string& clip, int k) {
  aw::VideoSource src(clip);
  aw::Pipeline p{aw::Params{}};
  aw::Frame f;
  aw::FrameResultPtr r;
  for (int i = 0; i <= k && src.Next(&f); ++i) r = p.Process(i, f.time_s, f.gray.clone());
  return r;
}

void ExpectSameResult(const aw::FrameResult& a, const aw::FrameResult& b) {
  EXPECT_EQ(a.frame_index, b.frame_index);
  EXPECT_EQ(a.features.kept_curr_px, b.features.kept_curr_px);
  EXPECT_EQ(a.features.new_px.size(), b.features.new_px.size());
  EXPECT_EQ(a.homography.ok, b.homography.ok);
  EXPECT_EQ(a.homography.inliers, b.homography.inliers);
  EXPECT_TRUE(cv::Matx33d(a.homography.curr_from_prev) == b.homography.curr_from_prev);
  ASSERT_EQ(a.detection.detections.size(), b.detection.detections.size());
  for (size_t i = 0; i < a.detection.detections.size(); ++i)
    EXPECT_EQ(a.detection.detections[i].bbox_px, b.detection.detections[i].bbox_px);
}

TEST_F(UiFeatures, FarSeekShowsTheSequentialResultOrSaysItIsApproximate) {
  ASSERT_TRUE(app_->Open(clip_));
  // Straight to frame 30, before the background pass can have got there.
  app_->Apply(aw::ui::cmd::Seek{30});
  ASSERT_TRUE(app_->WaitForCurrent(60));
  app_->RunFrame(1.0 / 60);
  const auto first = app_->shown();
  const auto h0 = app_->session()->History();
  if (!h0 || h0->frames_done < 30) {
    EXPECT_TRUE(first->approximate);
  }
  // Once the pass is past it, the result on screen is replaced by the exact one.
  ASSERT_NE(WaitForPass(app_.get()), nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  while (app_->shown()->approximate &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30)) {
    app_->session()->WaitIdle(0.05);
    app_->RunFrame(1.0 / 60);
  }
  ASSERT_FALSE(app_->shown()->approximate);
  ASSERT_EQ(app_->shown()->result->frame_index, 30);
  ExpectSameResult(*app_->shown()->result, *Sequential(clip_, 30));
  // Far seeks behind the pass are exact at once (restored from the kept state at k-1).
  for (int k : {12, 3, 25}) {
    app_->Apply(aw::ui::cmd::Seek{k});
    Settle(app_.get());
    EXPECT_FALSE(app_->shown()->approximate);
    ExpectSameResult(*app_->shown()->result, *Sequential(clip_, k));
  }
  // Stepping on from there stays exact.
  app_->Apply(aw::ui::cmd::Step{1});
  Settle(app_.get());
  ExpectSameResult(*app_->shown()->result, *Sequential(clip_, 26));
}

TEST_F(UiFeatures, ColourFrameWithAGrayToggle) {
  ASSERT_TRUE(app_->Open(clip_));
  OnlyLayer(app_.get(), Layer::kCount);  // nothing but the frame
  Settle(app_.get());
  ASSERT_FALSE(app_->shown()->bgr.empty());
  auto green_excess = [](const cv::Mat& rgba) {
    cv::Scalar m = cv::mean(rgba);
    return m[1] - (m[0] + m[2]) / 2;  // RGBA order
  };
  const double colour = green_excess(ViewportPixels(app_.get()));
  aw::test::PressKey(app_.get(), aw::ui::Key::kC);
  EXPECT_FALSE(app_->state().color);
  Settle(app_.get());
  const double gray = green_excess(ViewportPixels(app_.get()));
  EXPECT_GT(colour, 10.0);
  EXPECT_NEAR(gray, 0.0, 1.0);
}

// Three confirmed tracks on top of each other: their labels are laid out without overlap.
class CrowdedTracks : public aw::test::SyntheticProcessor {
 public:
  // Bit i: track i has a tracks.csv row in the frame (TrackReport::shown).
  explicit CrowdedTracks(int shown_mask = 7) : shown_mask_(shown_mask) {}
  aw::FrameResultPtr Compute(int k, const aw::Params& p) override {
    auto r = std::make_shared<aw::FrameResult>(*SyntheticProcessor::Compute(k, p));
    auto tf = std::make_shared<aw::TrackFrame>();
    for (int i = 0; i < 3; ++i) {
      aw::TrackReport t;
      t.id = 10 + i;
      t.state = aw::TrackState::kConfirmed;
      t.shown = shown_mask_ & (1 << i);
      t.kalman_box_px = cv::Rect2d(200 + 3 * i, 150 + 2 * i, 30, 20);
      t.probability = 0.3 + 0.1 * i;
      t.ttc_s = 4.5;
      tf->tracks.push_back(t);
    }
    r->tracks = tf;
    return r;
  }

 private:
  int shown_mask_;
};

TEST(UiLabels, TrackLabelsDoNotOverlap) {
  aw::ui::OsmesaTarget target(cv::Size(1280, 800));
  App app(&target);
  app.OpenProcessor(std::make_unique<CrowdedTracks>(), "crowded");
  Settle(&app);
  const auto& rects = app.viewport().track_labels;
  ASSERT_EQ(rects.size(), 3u);
  for (size_t i = 0; i < rects.size(); ++i)
    for (size_t j = i + 1; j < rects.size(); ++j) {
      const auto& [a0, a1] = rects[i];
      const auto& [b0, b1] = rects[j];
      const bool overlap = a0.x < b1.x && b0.x < a1.x && a0.y < b1.y && b0.y < a1.y;
      EXPECT_FALSE(overlap) << "labels " << i << " and " << j << " overlap";
    }
}

// Confirmed tracks that tracks.csv leaves out in this frame (track.show_window_frames: detected
// too rarely lately) are drawn faint and get no label; the shown ones keep theirs.
TEST(UiLabels, OnlyShownTracksAreLabelled) {
  aw::ui::OsmesaTarget target(cv::Size(1280, 800));
  App app(&target);
  app.OpenProcessor(std::make_unique<CrowdedTracks>(0b101), "crowded");
  Settle(&app);
  EXPECT_EQ(app.viewport().track_labels.size(), 2u);
}

// The inspector's flow line says how the frame's flow was searched: nothing on the first
// frame; on a rigid pan, from the guides' prediction; with guided flow off, in full; on a cut
// to an unrelated view, in full because the guides gave no prediction.
TEST(UiInspector, FlowSummarySaysHowTheFlowWasSearched) {
  const cv::Mat tex = aw::test::MakeGroundTexture({480, 320}, 21);
  const cv::Mat first = tex(cv::Rect(0, 0, 400, 280)).clone();
  const cv::Mat second = tex(cv::Rect(4, 3, 400, 280)).clone();
  const cv::Mat cut = aw::test::MakeGroundTexture({400, 280}, 22);
  auto summaries = [&](int guides, const cv::Mat& next) {
    aw::FeatureParams p;
    p.lk_guide_features = guides;
    aw::FeatureTracker t;
    aw::FeatureFrame f;
    t.Process(first, p, &f, nullptr);
    const std::string before = aw::ui::FlowSummary(f);
    t.Process(next, p, &f, nullptr);
    return std::make_pair(before, aw::ui::FlowSummary(f));
  };
  const auto guided = summaries(32, second);
  EXPECT_EQ(guided.first, "flow: nothing tracked into this frame");
  EXPECT_NE(guided.second.find("flow: 32 guides predicted the other "), std::string::npos)
      << guided.second;
  EXPECT_EQ(summaries(0, second).second, "flow: full search of every feature (no guides)");
  EXPECT_EQ(summaries(32, cut).second, "flow: full search, the 32 guides gave no prediction");
}

// The inspector's ground-truth line: size, the truth's contrast and textured share when known,
// and whether a detection matches (extended IoU >= 0.2) or how close the best one came.
TEST(UiInspector, TruthSummarySaysHowFaintTheObjectIsAndWhetherItWasFound) {
  aw::TruthObject t;
  t.box.id = 3;
  t.box.x_px = 100, t.box.y_px = 50, t.box.w_px = 24, t.box.h_px = 4;
  aw::Detection near, far;
  near.bbox_px = cv::Rect2d(101, 49, 22, 6);
  far.bbox_px = cv::Rect2d(300, 300, 10, 10);
  EXPECT_EQ(aw::ui::TruthSummary(t, {}), "gt 3  24x4 px  missed");
  EXPECT_EQ(aw::ui::TruthSummary(t, {far}), "gt 3  24x4 px  missed");
  const double iou = aw::ExtendedIou(cv::Rect2d(100, 50, 24, 4), near.bbox_px);
  ASSERT_GE(iou, 0.2);
  char found[64];
  std::snprintf(found, sizeof found, "  found (IoU %.2f)", iou);
  t.contrast_gl = 9.44;
  t.ground_share = 1.0;
  EXPECT_EQ(aw::ui::TruthSummary(t, {far, near}),
            std::string("gt 3  24x4 px  contrast 9.4 gl  textured ground 100 %") + found);
  // A box the detection barely touches: missed, with the best IoU.
  aw::Detection edge;
  edge.bbox_px = cv::Rect2d(118, 50, 20, 4);
  const std::string s = aw::ui::TruthSummary(t, {edge});
  EXPECT_NE(s.find("missed (best IoU 0."), std::string::npos) << s;
  t.box.conf = 0;
  EXPECT_NE(aw::ui::TruthSummary(t, {}).find("(not scored)"), std::string::npos);
}

}  // namespace
