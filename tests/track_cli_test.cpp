// `aerowatch track --from-detect` and `aerowatch eval` end to end on a synthetic detection
// sequence: an approaching object (size ~ 1/range) and a constant-size crossing object.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "core/common/fs_util.hpp"
#include "core/eval/track_eval.hpp"
#include "core/pipeline/detect_io.hpp"
#include "test_support.hpp"

namespace aw {
namespace {

struct Scene {
  std::vector<FrameRow> frames;
  std::vector<DetectionRow> dets;
  std::vector<MotRow> gt;
};

// 30 fps, 300 frames (10 s). Object 1 closes from 330 m at 30 m/s (closest approach, 30 m, at
// t = 10 s); object 2 crosses at constant size. 3 % size noise, seeded.
Scene MakeScene() {
  Scene s;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.03);
  for (int k = 0; k < 300; ++k) {
    FrameRow f;
    f.frame_index = k;
    f.time_s = k / 30.0;
    f.homography_ok = k > 0;
    s.frames.push_back(f);
    const double range = 330.0 - 30.0 * f.time_s;
    const double a = 800.0 * 6.0 / range * (1 + n(rng));
    Detection d1;
    d1.bbox_px = {300 - a / 2, 200 - a / 4, a, a / 2};
    d1.area_px = a * a / 2 * 0.7;
    const double b = 16 * (1 + n(rng));
    Detection d2;
    d2.bbox_px = {40 + 2.0 * k, 400, b, b / 2};
    d2.area_px = b * b / 2 * 0.7;
    s.dets.push_back({k, d1});
    s.dets.push_back({k, d2});
    s.gt.push_back({k + 1, 1, d1.bbox_px.x, d1.bbox_px.y, a, a / 2, 1, 1, 1});
    s.gt.push_back({k + 1, 2, d2.bbox_px.x, d2.bbox_px.y, b, b / 2, 1, 1, 1});
  }
  return s;
}

TEST(TrackCli, FromDetectWritesTracksEventsFramesAndEvalScoresThem) {
  test::TempDir dir("track_cli");
  const Scene s = MakeScene();
  const std::string det = dir / "det", gt = dir / "gt", run = dir / "run";
  EnsureOutputDir(det);
  EnsureOutputDir(gt);
  WriteFileAtomic(det + "/frames.csv", FormatFramesCsv(s.frames));
  WriteFileAtomic(det + "/detections.csv", FormatDetectionsCsv(s.dets));
  WriteFileAtomic(gt + "/gt.csv", FormatGtCsv(s.gt));
  WriteFileAtomic(gt + "/gt_objects.json", R"({"objects": [
      {"id": 1, "class": 1, "approaching": true, "closest_approach": {"time_s": 10.0, "range_m": 30.0}},
      {"id": 2, "class": 1, "approaching": false, "closest_approach": {"time_s": 0.0, "range_m": 300.0}}]})");
  std::string frames_csv =
      "frame,time_s,h00,h01,h02,h10,h11,h12,h20,h21,h22,range_m_1,tca_s_1,range_m_2,tca_s_2\n";
  for (const FrameRow& f : s.frames) {
    char line[200];
    std::snprintf(line, sizeof line, "%d,%.6f,1,0,0,0,1,0,0,0,1,%.3f,%.3f,300,0\n",
                  f.frame_index + 1, f.time_s, 330 - 30 * f.time_s, 10 - f.time_s);
    frames_csv += line;
  }
  WriteFileAtomic(gt + "/gt_frames.csv", frames_csv);

  // The collision decision needs the camera's frame (run.json): without one the folder is
  // refused before anything is written.
  const auto no_size = test::RunAerowatch("track x --from-detect " + test::ShellQuote(det) +
                                          " --out " + test::ShellQuote(run));
  EXPECT_EQ(no_size.exit_code, 4) << no_size.output;
  EXPECT_NE(no_size.output.find("no frame size (run.json)"), std::string::npos) << no_size.output;
  EXPECT_FALSE(std::filesystem::exists(run + "/tracks.csv"));
  // A 924 px wide frame: focal length 800 px at the default 60 degree field of view, as the
  // scene's sizes (800 px x 6 m / range) say.
  WriteFileAtomic(det + "/run.json",
                  R"({"video": "x", "width": 924, "height": 520, "fps": 30.0, "frames": 300})");
  const auto r = test::RunAerowatch("track x --from-detect " + test::ShellQuote(det) + " --out " +
                                    test::ShellQuote(run));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<MotRow> tracks = ReadMotCsv(run + "/tracks.csv");
  EXPECT_GT(tracks.size(), 500u);
  for (const MotRow& t : tracks) {
    EXPECT_GE(t.frame, 1);
    EXPECT_LE(t.frame, 300);
    EXPECT_GE(t.conf, 0.0);
    EXPECT_LE(t.conf, 1.0);
  }
  const EventsFile ev = ReadEventsJson(run + "/events.json");
  EXPECT_EQ(ev.frames, 300);
  ASSERT_EQ(ev.warnings.size(), 1u) << ReadFileText(run + "/events.json");
  EXPECT_LT(ev.warnings[0].time_s, 8.0);  // at least 2 s before closest approach
  EXPECT_TRUE(std::isfinite(ev.warnings[0].ttc_s));
  const CsvTable fr = ParseCsvTable(ReadFileText(run + "/frames.csv"), "frames.csv");
  ASSERT_GE(fr.Column("tracks"), 0);
  ASSERT_GE(fr.Column("warnings"), 0);
  ASSERT_EQ(fr.rows.size(), 300u);
  EXPECT_EQ(fr.rows.back()[static_cast<size_t>(fr.Column("tracks"))], 2);

  const std::string json = dir / "eval.json";
  const auto e = test::RunAerowatch("eval --gt " + test::ShellQuote(gt) + " --run " +
                                    test::ShellQuote(run) + " --json " + test::ShellQuote(json));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const nlohmann::json j = nlohmann::json::parse(ReadFileText(json));
  EXPECT_EQ(j["events"]["approaching_warned"], 1);
  EXPECT_EQ(j["events"]["false_warnings"], 0);
  EXPECT_GT(j["events"]["objects"][0]["time_to_closest_at_warning_s"].get<double>(), 2.0);
  EXPECT_GT(j["mota"].get<double>(), 0.9);
  EXPECT_GT(j["idf1"].get<double>(), 0.9);
  EXPECT_EQ(j["id_switches"], 0);
}

// A detect folder replays the track-before-detect channel: tracking it with the channel on gives
// the tracks of tracking the video with the channel on (whose log names the frames the channel
// fed a track), and a folder detected without the channel is refused for such a run, naming the
// missing file.
TEST(TrackCli, FromDetectReplaysTheTbdChannelAndRefusesAFolderDetectedWithoutIt) {
  test::TempDir dir("track_cli_tbd");
  const std::string clip_dir = dir / "clip";
  const auto s = test::RunAerowatch(
      "synth " + test::ShellQuote(test::TestDataDir() + "/data/tbd_replay_scenario.json") +
      " --frames 60 --out " + test::ShellQuote(clip_dir));
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const std::string clip = test::ShellQuote(clip_dir + "/clip.mp4");
  const auto run = [&](const std::string& args) {
    const auto r = test::RunAerowatch(args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
  };
  const std::string live_on = dir / "live_on", live_off = dir / "live_off";
  const std::string det_on = dir / "det_on", det_off = dir / "det_off";
  const std::string replay_on = dir / "replay_on", replay_off = dir / "replay_off";
  run("track " + clip + " --config tbd --log --out " + test::ShellQuote(live_on));
  run("track " + clip + " --out " + test::ShellQuote(live_off));
  run("detect " + clip + " --config tbd --out " + test::ShellQuote(det_on));
  run("detect " + clip + " --out " + test::ShellQuote(det_off));
  run("track x --from-detect " + test::ShellQuote(det_on) + " --config tbd --out " +
      test::ShellQuote(replay_on));
  run("track x --from-detect " + test::ShellQuote(det_on) + " --out " +
      test::ShellQuote(replay_off));
  const std::string tracks_on = ReadFileText(live_on + "/tracks.csv");
  ASSERT_NE(tracks_on, ReadFileText(live_off + "/tracks.csv")) << "the channel changes nothing";
  // The log names the channel that fed each track: some frames by the channel.
  const std::string log_on = ReadFileText(live_on + "/track_log.csv");
  EXPECT_NE(log_on.find(",tbd\n"), std::string::npos);
  EXPECT_NE(log_on.find(",difference\n"), std::string::npos);
  EXPECT_GT(test::ReadCsvRecords(det_on + "/" + kTbdDetectionsCsv).size(), 10u);
  EXPECT_FALSE(std::filesystem::exists(det_off + "/" + kTbdDetectionsCsv));
  EXPECT_EQ(ReadFileText(replay_on + "/tracks.csv"), tracks_on);
  EXPECT_EQ(ReadFileText(replay_off + "/tracks.csv"), ReadFileText(live_off + "/tracks.csv"));

  const std::string refused = dir / "refused";
  const auto r = test::RunAerowatch("track x --from-detect " + test::ShellQuote(det_off) +
                                    " --config tbd --out " + test::ShellQuote(refused));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find(std::string("no ") + kTbdDetectionsCsv), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(refused + "/tracks.csv"));
}

TEST(TrackCli, BadInputsGiveOneLineErrors) {
  test::TempDir dir("track_cli_bad");
  auto r = test::RunAerowatch("track " + test::ShellQuote(dir / "missing.mp4") + " --out " +
                              test::ShellQuote(dir / "o"));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("missing.mp4"), std::string::npos);
  r = test::RunAerowatch("eval --gt " + test::ShellQuote(dir.path()) + " --run " +
                         test::ShellQuote(dir.path()));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("gt.csv"), std::string::npos);
  r = test::RunAerowatch("track x --out " + test::ShellQuote(dir / "o") +
                         " --set warning.decision=sometimes");
  EXPECT_EQ(r.exit_code, 3) << r.output;
}

}  // namespace
}  // namespace aw
