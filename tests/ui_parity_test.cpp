// Parity by construction: the GUI's passes run the sequence runner `aerowatch track` runs, so
// after any sequence of parameter changes, seeks and waits in a running GUI its export equals
// `aerowatch track` with the final parameters, byte for byte (frames.csv without its timing
// columns). Seeded random sequences over keys of every stage, on the bundled clip and the first
// frames of a real clip; and the frame on screen carries the pass's tracks after a change.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/fs_util.hpp"
#include "core/params/params.hpp"
#include "core/track/track_frame.hpp"
#include "core/video/video_source.hpp"
#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"
#include "ui/app.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/script.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;

std::string BundledClip() {
  return test::SourceDir() + "/assets/clips/default/clip.mp4";
}

// frames.csv without the *_ms columns (wall-clock times differ from run to run).
std::string WithoutTimings(const std::string& path) {
  return test::WithoutTimingColumns(ReadFileText(path));
}

// A value near the current one: a few steps either way for numbers, any choice or the other
// truth value otherwise; always within the row's range.
double DrawValue(const ParamInfo& info, double current, std::mt19937* rng) {
  if (info.kind == ParamKind::kBool) return current != 0 ? 0 : 1;
  if (!info.choices.empty()) {
    std::uniform_int_distribution<int> pick(0, static_cast<int>(info.choices.size()) - 1);
    return pick(*rng);
  }
  const double step = info.step > 0 ? info.step : (info.max - info.min) / 20;
  std::uniform_int_distribution<int> steps(-3, 3);
  double v = current + step * steps(*rng);
  if (info.kind == ParamKind::kInt) v = std::round(v);
  return std::clamp(v, info.min, info.max);
}

struct Sequence {
  std::string script;             // the session's commands, without the final export
  std::vector<std::string> sets;  // --set KEY=VALUE of the final parameters (changed keys)
  std::string description;
};

// The frame stage's parameters (a change of them restarts the GUI's pass from frame 0).
bool IsFrameStageKey(const ParamInfo& info) {
  return info.stage == "features" || info.stage == "homography" || info.stage == "baseline";
}

// `changes` parameter changes over keys of every stage (video.* aside: it changes no result),
// with seeks and waits between them; with `replay_only`, over the stages from detect on only
// (the changes the GUI replays over its kept frame-stage outputs).
Sequence DrawSequence(unsigned seed, int frames, int changes, bool replay_only = false) {
  std::mt19937 rng(seed);
  std::vector<const ParamInfo*> keys;
  for (const ParamInfo& info : ParamTable())
    if (info.stage != "video" && !(replay_only && IsFrameStageKey(info))) keys.push_back(&info);
  std::vector<std::string> stages;
  for (const ParamInfo* k : keys)
    if (std::find(stages.begin(), stages.end(), k->stage) == stages.end())
      stages.push_back(k->stage);
  Params params;
  Sequence s;
  std::uniform_int_distribution<int> frame(1, frames);
  std::uniform_real_distribution<double> u(0, 1);
  for (int c = 0; c < changes;) {
    // A stage first, then one of its keys, so every stage is as likely as another.
    const std::string& stage =
        stages[std::uniform_int_distribution<size_t>(0, stages.size() - 1)(rng)];
    std::vector<const ParamInfo*> of_stage;
    for (const ParamInfo* k : keys)
      if (k->stage == stage) of_stage.push_back(k);
    const ParamInfo& info =
        *of_stage[std::uniform_int_distribution<size_t>(0, of_stage.size() - 1)(rng)];
    Params next = params;
    info.set(next, DrawValue(info, info.get(params), &rng));
    if (!next.Check().empty() || info.get(next) == info.get(params)) continue;
    params = next;
    ++c;
    s.script += "set " + info.key + "=" + FormatParamValue(info, info.get(params)) + "\n";
    s.description += info.key + "=" + FormatParamValue(info, info.get(params)) + " ";
    if (u(rng) < 0.5) s.script += "seek " + std::to_string(frame(rng)) + "\n";
    if (u(rng) < 0.35) s.script += "wait\n";
  }
  const Params defaults;
  for (const ParamInfo& info : ParamTable())
    if (ParamDiffers(info, params, defaults))
      s.sets.push_back(info.key + "=" + FormatParamValue(info, info.get(params)));
  return s;
}

void ExpectScriptedExportEqualsTrack(const std::string& clip, const Sequence& s) {
  test::TempDir dir("ui_parity");
  const std::string gui_out = dir / "gui", cli_out = dir / "cli", script = dir / "script.txt";
  std::ofstream(script) << s.script << "export " << gui_out << "\n";
  const test::CommandResult g =
      test::RunAerowatch("gui " + test::ShellQuote(clip) + " --script " + test::ShellQuote(script) +
                         " --width 640 --height 400");
  ASSERT_EQ(g.exit_code, 0) << g.output;
  std::string sets;
  for (const std::string& kv : s.sets) sets += " --set " + test::ShellQuote(kv);
  const test::CommandResult t = test::RunAerowatch("track " + test::ShellQuote(clip) + " --out " +
                                                   test::ShellQuote(cli_out) + sets);
  ASSERT_TRUE(t.exit_code == 0) << t.output;
  EXPECT_EQ(ReadFileText(gui_out + "/tracks.csv"), ReadFileText(cli_out + "/tracks.csv"));
  EXPECT_EQ(ReadFileText(gui_out + "/events.json"), ReadFileText(cli_out + "/events.json"));
  EXPECT_EQ(WithoutTimings(gui_out + "/frames.csv"), WithoutTimings(cli_out + "/frames.csv"));
}

void ExpectScriptedExportEqualsTrack(const std::string& clip, int frames, unsigned seed,
                                     int changes, bool replay_only = false) {
  Sequence s = DrawSequence(seed, frames, changes, replay_only);
  // A finished first pass, so the changes replay over the whole clip's kept frames.
  if (replay_only) s.script = "wait\n" + s.script;
  SCOPED_TRACE("seed " + std::to_string(seed) + ": " + s.description);
  std::printf("seed %u: %s\n", seed, s.description.c_str());  // what this sequence changed
  ExpectScriptedExportEqualsTrack(clip, s);
}

// The first `frames` frames of a clip, re-encoded (the GUI and the CLI then read the same file).
std::string ClipPrefix(const std::string& src, const std::string& out, int frames) {
  VideoSourceOptions o;
  o.bgr = true;
  VideoSource in(src, o);
  VideoWriter w(out, in.info().width_px, in.info().height_px, VideoWriterOptions{});
  Frame f;
  for (int k = 0; k < frames && in.Next(&f); ++k) w.Write(f.bgr);
  w.Close();
  return out;
}

TEST(UiParity, RandomChangesSeeksAndWaitsOnTheBundledClipEndWithTracksExport) {
  for (unsigned seed : {11u, 12u, 13u})
    ExpectScriptedExportEqualsTrack(BundledClip(), 300, seed, 4);
}

// Changes of the detection stage and the sequence stages after a finished pass (and during the
// replays they start) rerun only those stages over the kept frame-stage outputs; the export is
// still `aerowatch track` with the final parameters.
TEST(UiParity, DetectionAndTrackerChangesReplayedOverKeptFramesEndWithTracksExport) {
  for (unsigned seed : {31u, 32u, 33u})
    ExpectScriptedExportEqualsTrack(BundledClip(), 300, seed, 5, /*replay_only=*/true);
}

// The whole-clip pass of the running tool, under its current parameters, written as `aerowatch
// track` writes it and compared with `aerowatch track --set` of every changed key.
void ExpectAppExportEqualsTrack(ui::App* app, const std::vector<std::string>& sets) {
  test::TempDir dir("ui_parity_app");
  const std::string gui_out = dir / "gui", cli_out = dir / "cli";
  ASSERT_TRUE(app->ExportTracks(gui_out)) << app->state().status;
  std::string args;
  for (const std::string& kv : sets) args += " --set " + test::ShellQuote(kv);
  const test::CommandResult t = test::RunAerowatch("track " + test::ShellQuote(BundledClip()) +
                                                   " --out " + test::ShellQuote(cli_out) + args);
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_EQ(ReadFileText(gui_out + "/tracks.csv"), ReadFileText(cli_out + "/tracks.csv"));
  EXPECT_EQ(ReadFileText(gui_out + "/events.json"), ReadFileText(cli_out + "/events.json"));
  EXPECT_EQ(WithoutTimings(gui_out + "/frames.csv"), WithoutTimings(cli_out + "/frames.csv"));
}

int FullPasses(ui::App* app) {
  const auto h = app->session()->History();
  return h ? h->full_passes : -1;
}

// A detect.* or track.* change recomputes from its own stage over the kept frames (no second
// pass from frame 0); a features.* change starts a new pass.
TEST(UiParity, OnlyAFrameStageChangeStartsANewPass) {
  ui::OsmesaTarget target(cv::Size(640, 400));
  ui::App app(&target);
  ASSERT_TRUE(app.Open(BundledClip()));
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  EXPECT_EQ(FullPasses(&app), 1);
  app.Apply(ui::cmd::SetParam{"detect.adaptive_k", 10});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  app.Apply(ui::cmd::SetParam{"track.show_min_hit_ratio", 0.6});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  EXPECT_EQ(FullPasses(&app), 1);
  ExpectAppExportEqualsTrack(&app, {"detect.adaptive_k=10", "track.show_min_hit_ratio=0.6"});
  const ParamInfo* f = FindParam("features.target_total");
  ASSERT_NE(f, nullptr);
  const double changed = f->get(app.state().params) + 10 * f->step;
  app.Apply(ui::cmd::SetParam{f->key, changed});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  EXPECT_EQ(FullPasses(&app), 2);
  ExpectAppExportEqualsTrack(&app, {"detect.adaptive_k=10", "track.show_min_hit_ratio=0.6",
                                    f->key + "=" + FormatParamValue(*f, changed)});
}

// With frame-stage outputs over their bound (video.cache_mb), a detect.* change starts a new
// pass and ends with the same export.
TEST(UiParity, ADetectionChangeBeyondTheReplayBudgetStartsANewPassWithTheSameExport) {
  ui::OsmesaTarget target(cv::Size(640, 400));
  ui::App app(&target);
  app.state().params.video.cache_mb = 1;  // three gray frames of 640x480
  ASSERT_TRUE(app.Open(BundledClip()));
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  app.Apply(ui::cmd::SetParam{"detect.adaptive_k", 10});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  EXPECT_EQ(FullPasses(&app), 2);
  ExpectAppExportEqualsTrack(&app, {"detect.adaptive_k=10"});
}

// The detection threshold changed in the running tool after a finished pass and set back: the
// export is the defaults' (the homography-fallback frames keep their threshold and detections).
TEST(UiParity, AThresholdChangedAndSetBackInTheRunningToolExportsTheDefaultsTracks) {
  const ParamInfo* k = FindParam("detect.adaptive_k");
  ASSERT_NE(k, nullptr);
  Sequence s;
  s.script = "seek 150\nwait\nset detect.adaptive_k=22\nseek 200\nwait\nset detect.adaptive_k=" +
             FormatParamValue(*k, k->get(Params{})) + "\n";
  ExpectScriptedExportEqualsTrack(BundledClip(), s);
}

TEST(UiParity, RandomChangesSeeksAndWaitsOnARealClipEndWithTracksExport) {
  const std::string real = test::RealClipsDir() + "/V_HELICOPTER_007/clip.mp4";
  ASSERT_TRUE(fs::exists(real)) << real;
  test::TempDir dir("ui_parity_real");
  const std::string clip = ClipPrefix(real, dir / "heli120.mkv", 120);
  for (unsigned seed : {21u, 22u}) ExpectScriptedExportEqualsTrack(clip, 120, seed, 4);
  ExpectScriptedExportEqualsTrack(clip, 120, 23u, 4, /*replay_only=*/true);
}

// After a change in the running tool, the frame on screen shows the tracks the finished pass
// (= `aerowatch track`) has at that frame, also after stepping away and back.
TEST(UiParity, TheFrameOnScreenCarriesThePassTracksAfterAChange) {
  ui::OsmesaTarget target(cv::Size(640, 400));
  ui::App app(&target);
  ASSERT_TRUE(app.Open(BundledClip()));
  app.Apply(ui::cmd::Seek{250});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  app.Apply(ui::cmd::SetParam{"detect.adaptive_k", 9});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  const auto h = app.session()->History();
  ASSERT_TRUE(h && h->track_export);
  const auto shown_ids = [&] {
    std::vector<int> ids;
    const ui::ShownFramePtr f = app.shown();
    if (f && f->result && f->result->tracks)
      for (const TrackReport& t : f->result->tracks->tracks)
        if (t.shown) ids.push_back(t.id);
    return ids;
  };
  std::vector<int> expected;
  for (const MotRow& r : h->track_export->recorder.rows)
    if (r.frame == 251) expected.push_back(r.id);
  ASSERT_FALSE(expected.empty());  // the bundled clip's aircraft is tracked there
  ASSERT_TRUE(app.shown()->result->tracks);
  EXPECT_EQ(shown_ids(), expected);
  app.Apply(ui::cmd::Seek{100});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  app.Apply(ui::cmd::Seek{250});
  ASSERT_TRUE(ui::WaitForPasses(&app, 600));
  EXPECT_EQ(shown_ids(), expected);
}

}  // namespace
}  // namespace aw
