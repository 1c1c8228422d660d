// The sweep: summary numbers on hand-made results, scoring a hand-made clip, parameter-set
// expansion and spec checks, and the CLI's failed-task, skip and retry behaviour.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/params/params_io.hpp"
#include "core/sweep/sweep.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Read(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

json OkResult(long long frames, json approaches, int false_alerts) {
  return {{"status", "ok"},
          {"frames", frames},
          {"fps", 30.0},
          {"approaches", approaches},
          {"false_alerts", false_alerts}};
}

// A 12-frame clip (clips/good) and two parameter sets (a, b) under `dir`, planned and begun in
// dir/out: what the worker tests share, with the run's id and this host's name.
struct TwoTaskRun {
  std::string out, run, host;
  aw::sweep::Plan plan;
};

TwoTaskRun BeginTwoTaskRun(const aw::test::TempDir& dir) {
  aw::test::RenderBundledScenario("approach_with_crossing", dir / "clips/good", 320, 240, 12);
  aw::test::WriteTextFile(dir / "spec.json", R"({"aerowatch_sweep": 1,
    "encounters": [{"name": "c", "clips": "clips"}],
    "param_sets": [{"name": "a"}, {"name": "b", "set": ["detect.threshold=30"]}]})");
  TwoTaskRun r;
  r.out = dir / "out";
  r.plan = aw::sweep::BuildPlan(dir / "spec.json", r.out);
  aw::sweep::BeginRun(r.out);
  std::ifstream(r.out + "/run_id") >> r.run;
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  r.host = host;
  return r;
}

json Approach(bool warned, double lead, double first_track) {
  return {{"id", 1},
          {"warned", warned},
          {"lead_s", warned ? json(lead) : json(nullptr)},
          {"first_track_s_before_cpa", first_track}};
}

TEST(Sweep, QuantileInterpolatesBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(aw::sweep::Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_NEAR(aw::sweep::Quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, 0.1), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(aw::sweep::Quantile({2, 4}, 0.1), 2.2);
  EXPECT_TRUE(std::isnan(aw::sweep::Quantile({}, 0.5)));
}

TEST(Sweep, SummaryCountsApproachesLeadsAndFalseAlertsPerFlightHour) {
  aw::sweep::Plan plan;
  for (const char* k : {"s/a", "s/b", "s/c", "s/d", "s/e"}) {
    aw::sweep::ClipEntry c;
    c.key = k;
    plan.clips.push_back(c);
  }
  plan.param_sets.push_back({"p", "", "h"});
  std::vector<std::vector<json>> r(5, std::vector<json>(1));
  r[0][0] = OkResult(120, json::array({Approach(true, 2.0, 3.0)}), 0);
  r[1][0] = OkResult(120, json::array({Approach(true, 4.0, 5.0)}), 1);  // not counted: threat
  r[2][0] = OkResult(120, json::array({Approach(false, 0, 1.0)}), 0);
  // Two non-threat clips: 900 + 1800 frames at 30 fps = 90 s of flight, 3 false alerts.
  r[3][0] = OkResult(900, json::array(), 2);
  r[4][0] = OkResult(1800, json::array(), 1);
  r[3][0]["mot"] = {{"gt_boxes", 100}, {"track_boxes", 90}, {"false_positives", 10},
                    {"misses", 20},    {"id_switches", 2},  {"idtp", 60}};
  const auto s = aw::sweep::Summarize(plan, r);
  const auto& p = s["param_sets"][0];
  EXPECT_EQ(p["approaches"], 3);
  EXPECT_EQ(p["approaches_warned"], 2);
  EXPECT_NEAR(p["median_lead_s"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(p["lead_p10_s"].get<double>(), 2.2, 1e-9);
  EXPECT_NEAR(p["first_track_s_before_cpa"].get<double>(), 3.0, 1e-9);
  EXPECT_EQ(p["false_alerts"], 3);
  EXPECT_NEAR(p["flight_hours"].get<double>(), 90.0 / 3600, 1e-6);
  EXPECT_NEAR(p["false_alerts_per_hour"].get<double>(), 3 / (90.0 / 3600), 1e-3);
  EXPECT_NEAR(p["mota"].get<double>(), 1 - 32.0 / 100, 1e-9);
  EXPECT_NEAR(p["idf1"].get<double>(), 120.0 / 190, 1e-6);
  EXPECT_EQ(s["missing"], 0);

  // A failed task is listed with its error and left out of the numbers; a missing one counted.
  r[0][0] = {{"status", "failed"}, {"error", "clip.mp4: no decodable frame"}};
  r[4][0] = nullptr;
  const auto s2 = aw::sweep::Summarize(plan, r);
  ASSERT_EQ(s2["failed"].size(), 1u);
  EXPECT_EQ(s2["failed"][0]["clip"], "s/a");
  EXPECT_EQ(s2["failed"][0]["error"], "clip.mp4: no decodable frame");
  EXPECT_EQ(s2["missing"], 1);
  EXPECT_EQ(s2["param_sets"][0]["approaches"], 2);
  EXPECT_NEAR(s2["param_sets"][0]["false_alerts_per_hour"].get<double>(), 2 / (30.0 / 3600), 1e-3);
}

TEST(Sweep, ScoresAHandMadeClip) {
  aw::test::TempDir dir("sweep_score");
  // Object 1 approaches, closest at 3.0 s; boxes on frames 1..90, tracked from frame 11, warned
  // at frame 31 (t = 1.0 s): lead 2.0 s, first track 3.0 - 10/30 s before the CPA.
  std::string gt, frames = "frame,time_s,h00,h01,h02,h10,h11,h12,h20,h21,h22,range_m_1,tca_s_1\n";
  std::vector<aw::MotRow> tracks;
  for (int f = 1; f <= 90; ++f) {
    gt += std::to_string(f) + ",1,100,100,10,10,1,1,1\n";
    const double t = (f - 1) / 30.0;
    frames += std::to_string(f) + "," + std::to_string(t) + ",1,0,0,0,1,0,0,0,1," +
              std::to_string(300 - 100 * t) + "," + std::to_string(3.0 - t) + "\n";
    if (f >= 11) {
      aw::MotRow r;
      r.frame = f;
      r.id = 7;
      r.x_px = 101, r.y_px = 100, r.w_px = 10, r.h_px = 10, r.conf = 0.9;
      tracks.push_back(r);
    }
  }
  aw::test::WriteTextFile(dir / "gt.csv", gt);
  aw::test::WriteTextFile(dir / "gt_frames.csv", frames);
  aw::test::WriteTextFile(dir / "gt_objects.json",
                          R"({"objects": [{"id": 1, "class": 1, "approaching": true,
             "closest_approach": {"time_s": 3.0, "range_m": 5.0}}]})");
  aw::EventsFile ev;
  ev.fps = 30;
  ev.frames = 90;
  aw::WarningEvent w;
  w.track_id = 7;
  w.frame = 31;
  w.time_s = 1.0;
  w.box_px = cv::Rect2d(101, 100, 10, 10);
  ev.warnings.push_back(w);
  const auto s = aw::sweep::ScoreTracks(dir.path(), tracks, ev, 90, 30);
  ASSERT_EQ(s["approaches"].size(), 1u);
  EXPECT_TRUE(s["approaches"][0]["warned"].get<bool>());
  EXPECT_NEAR(s["approaches"][0]["lead_s"].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(s["approaches"][0]["first_track_s_before_cpa"].get<double>(), 3.0 - 10 / 30.0, 1e-6);
  EXPECT_EQ(s["false_alerts"], 0);
  EXPECT_EQ(s["mot"]["gt_boxes"], 90);
  EXPECT_EQ(s["mot"]["matches"], 80);
  EXPECT_EQ(s["mot"]["misses"], 10);

  // The same warning on a track away from the object is a false alert and warns of nothing.
  for (auto& r : tracks) r.x_px = 400;
  const auto f = aw::sweep::ScoreTracks(dir.path(), tracks, ev, 90, 30);
  EXPECT_FALSE(f["approaches"][0]["warned"].get<bool>());
  EXPECT_TRUE(f["approaches"][0]["first_track_s_before_cpa"].is_null());
  EXPECT_EQ(f["false_alerts"], 1);

  // A track on a piece of the object (a 3x3 box inside its 10x10 box, IoU 0.09): the warning is
  // of the object, and so is the first track.
  for (auto& r : tracks) r.x_px = 103, r.y_px = 103, r.w_px = 3, r.h_px = 3;
  const auto piece = aw::sweep::ScoreTracks(dir.path(), tracks, ev, 90, 30);
  EXPECT_TRUE(piece["approaches"][0]["warned"].get<bool>());
  EXPECT_NEAR(piece["approaches"][0]["first_track_s_before_cpa"].get<double>(), 3.0 - 10 / 30.0,
              1e-6);
}

TEST(Sweep, PlanExpandsGridsAndRandomDrawsAndRejectsBadSpecs) {
  aw::test::TempDir dir("sweep_plan");
  aw::test::WriteTextFile(dir / "clips/one/clip.mp4", "x");
  aw::test::WriteTextFile(dir / "spec.json", R"({"aerowatch_sweep": 1,
    "encounters": [{"name": "c", "clips": "clips"}],
    "param_sets": [
      {"name": "g", "grid": {"detect.threshold": [10, 20], "warning.probability_threshold": [0.6, 0.8]}},
      {"name": "r", "random": {"count": 3, "seed": 4, "keys": ["detect.threshold"]}},
      {"name": "ff", "preset": "fast_flow", "set": ["detect.threshold=17"]}]})");
  const aw::sweep::Plan plan = aw::sweep::BuildPlan(dir / "spec.json", dir / "out");
  ASSERT_EQ(plan.clips.size(), 1u);
  EXPECT_EQ(plan.clips[0].key, "c/one");
  ASSERT_EQ(plan.param_sets.size(), 8u);
  EXPECT_EQ(plan.param_sets[0].name, "g+detect.threshold=10,warning.probability_threshold=0.6");
  EXPECT_EQ(plan.param_sets[3].name, "g+detect.threshold=20,warning.probability_threshold=0.8");
  const aw::Params g3 = aw::LoadParamsFile(plan.param_sets[3].file);
  EXPECT_DOUBLE_EQ(g3.detect.threshold, 20);
  EXPECT_DOUBLE_EQ(g3.warning.probability_threshold, 0.8);
  const aw::ParamInfo* thr = aw::FindParam("detect.threshold");
  std::set<double> drawn;
  for (int k = 4; k < 7; ++k) {
    const double v = thr->get(aw::LoadParamsFile(plan.param_sets[k].file));
    EXPECT_GE(v, thr->min);
    EXPECT_LE(v, thr->max);
    drawn.insert(v);
  }
  EXPECT_GE(drawn.size(), 2u);
  EXPECT_DOUBLE_EQ(aw::LoadParamsFile(plan.param_sets[7].file).detect.threshold, 17);
  // The plan reads back as written; the same spec gives the same hashes.
  const aw::sweep::Plan again = aw::sweep::LoadPlan(dir / "out");
  ASSERT_EQ(again.param_sets.size(), 8u);
  EXPECT_EQ(again.param_sets[5].hash, plan.param_sets[5].hash);

  auto rejects = [&](const std::string& spec, const std::string& needle) {
    aw::test::WriteTextFile(dir / "bad.json", spec);
    try {
      aw::sweep::BuildPlan(dir / "bad.json", dir / "bad_out");
      ADD_FAILURE() << "accepted: " << spec;
    } catch (const aw::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  rejects(R"({"aerowatch_sweep": 1, "encounters": [{"name": "c", "clips": "clips"}],
              "param_sets": [{"name": "x", "preset": "no_such"}]})",
          "unknown preset 'no_such'");
  rejects(R"({"aerowatch_sweep": 1, "encounters": [{"name": "c", "clips": "clips"}],
              "param_sets": [{"name": "x", "grid": {"detect.nope": [1]}}]})",
          "detect.nope");
  rejects(R"({"aerowatch_sweep": 1, "encounters": [{"name": "c", "clips": "nowhere"}],
              "param_sets": [{"name": "x"}]})",
          "does not exist");
  rejects(R"({"aerowatch_sweep": 1, "encounters": [{"name": "c", "clips": "clips"}],
              "param_sets": [{"name": "x"}, {"name": "x"}]})",
          "two parameter sets are named 'x'");
  rejects(R"({"aerowatch_sweep": 1, "encounters": [{"name": "c", "count": 2, "colour": 1}],
              "param_sets": [{"name": "x"}]})",
          "unknown key 'colour'");
}

TEST(Sweep, FailedTaskIsReportedRerunSkipsFinishedAndRetriesFailed) {
  aw::test::TempDir dir("sweep_cli");
  aw::test::RenderBundledScenario("approach_with_crossing", dir / "clips/good", 320, 240, 24);
  aw::test::WriteTextFile(dir / "clips/broken/clip.mp4", "not a video");
  aw::test::WriteTextFile(dir / "spec.json", R"({"aerowatch_sweep": 1,
    "encounters": [{"name": "c", "clips": "clips"}],
    "param_sets": [{"name": "default"}, {"name": "strict", "set": ["detect.threshold=30"]}]})");
  const std::string out = dir / "out";
  const auto r1 =
      aw::test::RunAerowatch("sweep " + dir / "spec.json" + " --out " + out + " --jobs 2");
  EXPECT_EQ(r1.exit_code, 6) << r1.output;  // partial: a task failed
  EXPECT_NE(r1.output.find("failed: c/broken x default"), std::string::npos) << r1.output;
  const json s1 = Read(out + "/summary.json");
  ASSERT_EQ(s1["failed"].size(), 2u);
  EXPECT_FALSE(s1["failed"][0]["error"].get<std::string>().empty());
  EXPECT_EQ(s1["param_sets"][0]["encounters"], 1);  // the good clip, scored
  EXPECT_EQ(Read(out + "/results/c/good/strict.json")["status"], "ok");
  EXPECT_EQ(Read(out + "/results/c/broken/strict.json")["status"], "failed");
  EXPECT_TRUE(fs::exists(out + "/index.html"));

  // A rerun keeps finished results (a marker survives) and retries the failed ones, which now
  // succeed with a playable clip.
  json good = Read(out + "/results/c/good/default.json");
  good["marker"] = 1;
  aw::test::WriteTextFile(out + "/results/c/good/default.json", good.dump());
  fs::copy(dir / "clips/good", dir / "clips/broken",
           fs::copy_options::overwrite_existing | fs::copy_options::recursive);
  const auto r2 =
      aw::test::RunAerowatch("sweep " + dir / "spec.json" + " --out " + out + " --jobs 2");
  EXPECT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_NE(r2.output.find("2 skipped"), std::string::npos) << r2.output;
  EXPECT_EQ(Read(out + "/results/c/good/default.json")["marker"], 1);
  EXPECT_EQ(Read(out + "/results/c/broken/default.json")["status"], "ok");
  const json s2 = Read(out + "/summary.json");
  EXPECT_TRUE(s2["failed"].empty());
  // Every result names the binary that made it; one build here.
  const std::string tool = good["tool"].get<std::string>();
  const std::string prefix = std::string("aerowatch ") + AW_VERSION + " exe ";
  ASSERT_EQ(tool.rfind(prefix, 0), 0u) << tool;
  EXPECT_EQ(tool.size(), prefix.size() + 16) << tool;
  EXPECT_EQ(tool.find_first_not_of("0123456789abcdef", prefix.size()), std::string::npos) << tool;
  EXPECT_EQ(Read(out + "/results/c/broken/default.json")["tool"], tool);
  ASSERT_EQ(s2["builds"].size(), 1u);
  EXPECT_EQ(s2["builds"][0]["tool"], tool);
  EXPECT_EQ(s2["builds"][0]["results"], 4);
  // A result kept from another build is reused, and the summary, its page and the command say
  // that the numbers mix builds.
  good["tool"] = "aerowatch 0.0.9 exe 0123456789abcdef";
  aw::test::WriteTextFile(out + "/results/c/good/default.json", good.dump());
  const auto mixed = aw::test::RunAerowatch("sweep " + dir / "spec.json" + " --out " + out);
  EXPECT_EQ(mixed.exit_code, 0) << mixed.output;
  EXPECT_NE(mixed.output.find("note: the results come from 2 builds: " + tool +
                              " (3) "
                              "aerowatch 0.0.9 exe 0123456789abcdef (1)"),
            std::string::npos)
      << mixed.output;
  EXPECT_EQ(Read(out + "/summary.json")["builds"].size(), 2u);
  EXPECT_NE(aw::ReadFileText(out + "/index.html").find("come from 2 different builds"),
            std::string::npos);
  // The same clip scores the same under both folder names (tasks are deterministic).
  json a = Read(out + "/results/c/good/strict.json"),
       b = Read(out + "/results/c/broken/strict.json");
  for (const char* k : {"clip", "track_wall_s", "track_cpu_s", "run"}) a.erase(k), b.erase(k);
  EXPECT_EQ(a.dump(), b.dump());

  // Changing a parameter set reruns only its tasks.
  aw::test::WriteTextFile(dir / "spec.json", R"({"aerowatch_sweep": 1,
    "encounters": [{"name": "c", "clips": "clips"}],
    "param_sets": [{"name": "default"}, {"name": "strict", "set": ["detect.threshold=31"]}]})");
  const auto r3 = aw::test::RunAerowatch("sweep " + dir / "spec.json" + " --out " + out);
  EXPECT_EQ(r3.exit_code, 0) << r3.output;
  EXPECT_NE(r3.output.find("2 skipped"), std::string::npos) << r3.output;
  EXPECT_EQ(Read(out + "/results/c/good/default.json")["marker"], 1);
}

TEST(Sweep, DeadWorkerLosesOnlyTheTaskItWasRunning) {
  aw::test::TempDir dir("sweep_dead");
  const TwoTaskRun t = BeginTwoTaskRun(dir);
  const std::string& out = t.out;
  const aw::sweep::Plan& plan = t.plan;
  // A worker (pid 999999 on this host) claimed the clip and died while running task (clip, a).
  const std::string claim = out + "/claims/" + t.run + "/c_good";
  aw::test::WriteTextFile(claim, t.host + " 999999\n");
  json cur = {{"path", plan.ResultPath(0, 0)},
              {"clip", "c/good"},
              {"param_set", "a"},
              {"params_hash", plan.param_sets[0].hash},
              {"claim", claim}};
  aw::test::WriteTextFile(out + "/logs/progress/" + t.host + "-999999.current", cur.dump());
  EXPECT_EQ(aw::sweep::RecordDeadWorker(out, 999999, "signal 9"), plan.ResultPath(0, 0));
  const json failed = Read(plan.ResultPath(0, 0));
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_NE(failed["error"].get<std::string>().find("signal 9"), std::string::npos);
  EXPECT_FALSE(fs::exists(claim));  // released
  // A new worker in the same run finishes the clip's other task and does not retry the one
  // its predecessor died on; the next run retries it.
  EXPECT_EQ(aw::sweep::RunShare(out, 0, 1), 0);
  EXPECT_EQ(Read(plan.ResultPath(0, 1))["status"], "ok");
  EXPECT_EQ(Read(plan.ResultPath(0, 0))["status"], "failed");
  EXPECT_EQ(aw::sweep::RunProgress(out), 1);
  aw::sweep::BeginRun(out);
  EXPECT_EQ(aw::sweep::RunShare(out, 0, 1), 0);
  EXPECT_EQ(Read(plan.ResultPath(0, 0))["status"], "ok");
}

// Processes whose command line holds both texts (/proc/PID/cmdline).
int ProcessesWith(const std::string& a, const std::string& b) {
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream f(e.path() / "cmdline", std::ios::binary);
    std::string cmd((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    n += cmd.find(a) != std::string::npos && cmd.find(b) != std::string::npos;
  }
  return n;
}

// Killing a local sweep's command ends its workers with it: none goes on writing into the folder
// (where a new run may be working) after the command is gone.
TEST(Sweep, KillingTheCommandEndsItsWorkers) {
  aw::test::TempDir dir("sweep_kill");
  aw::test::RenderBundledScenario("approach_with_crossing", dir / "clips/good", 320, 240, 150);
  std::string sets;
  for (int t = 10; t < 30; ++t)
    sets += std::string(sets.empty() ? "" : ", ") + R"({"name": "t)" + std::to_string(t) +
            R"(", "set": ["detect.threshold=)" + std::to_string(t) + R"("]})";
  aw::test::WriteTextFile(dir / "spec.json", R"({"aerowatch_sweep": 1,
    "encounters": [{"name": "c", "clips": "clips"}], "param_sets": [)" +
                                                 sets + "]}");
  const std::string out = dir / "out";
  const auto r = aw::test::RunShell(
      aw::test::ShellQuote(aw::test::AerowatchBinary()) + " sweep " +
      aw::test::ShellQuote(dir / "spec.json") + " --out " + aw::test::ShellQuote(out) +
      " --jobs 2 >/dev/null 2>&1 & pid=$!; i=0; while ! ls " + aw::test::ShellQuote(out) +
      "/logs/progress/*.current >/dev/null 2>&1 && [ $i -lt 6000 ]; do sleep 0.01; i=$((i+1)); "
      "done; kill -9 $pid; wait $pid; echo rc=$?");
  EXPECT_NE(r.output.find("rc=137"), std::string::npos) << r.output;
  int left = -1;
  for (int i = 0; i < 30 && left != 0; ++i) {
    left = ProcessesWith("--run-share", out);
    if (left) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(left, 0) << "workers still running 3 s after the command was killed";
  int results = 0;
  if (fs::exists(out + "/results"))
    for (const auto& e : fs::recursive_directory_iterator(out + "/results"))
      results += e.path().extension() == ".json";
  EXPECT_LT(results, 20) << "the sweep ended before the kill: the test says nothing";
}

// Workers claim tasks, not whole clips: while another worker runs one parameter set of a clip, a
// second worker takes the clip's other one instead of leaving it queued behind the first.
TEST(Sweep, WorkerTakesTheOtherTaskOfAClipAnotherWorkerIsOn) {
  aw::test::TempDir dir("sweep_share");
  const TwoTaskRun t = BeginTwoTaskRun(dir);
  const std::string& out = t.out;
  const aw::sweep::Plan& plan = t.plan;
  // Task (clip, a) is held by a live worker (this process).
  aw::test::WriteTextFile(out + "/claims/" + t.run + "/c_good#0",
                          t.host + " " + std::to_string(getpid()) + "\n");
  EXPECT_EQ(aw::sweep::RunShare(out, 1, 2), 0);
  EXPECT_FALSE(fs::exists(plan.ResultPath(0, 0)));
  EXPECT_EQ(Read(plan.ResultPath(0, 1))["status"], "ok");
}

TEST(Sweep, BadSpecFailsBeforeAnyWork) {
  aw::test::TempDir dir("sweep_bad");
  aw::test::WriteTextFile(dir / "spec.json",
                          R"({"aerowatch_sweep": 1, "encounters": [{"name": "m", "count": 2,
    "model": "missing_model.json"}], "param_sets": [{"name": "d"}]})");
  const auto r = aw::test::RunAerowatch("sweep " + dir / "spec.json" + " --out " + dir / "out");
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("missing_model.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out/results"));
}

// Every bundled spec (assets/sweeps/*.json) names only keys, presets and models that exist: its
// dry run checks it completely (every parameter set is built and checked) and plans tasks.
TEST(Sweep, EveryBundledSpecPassesItsDryRun) {
  aw::test::TempDir dir("sweep_bundled");
  int specs = 0;
  for (const auto& e : fs::directory_iterator(aw::test::SourceDir() + "/assets/sweeps")) {
    if (e.path().extension() != ".json") continue;
    ++specs;
    const std::string out = dir / e.path().stem().string();
    const auto r =
        aw::test::RunAerowatch("sweep " + e.path().string() + " --out " + out + " --dry-run");
    EXPECT_EQ(r.exit_code, 0) << e.path() << ": " << r.output;
    EXPECT_NE(r.output.find(" tasks, "), std::string::npos) << e.path() << ": " << r.output;
    EXPECT_FALSE(fs::exists(out + "/results")) << e.path() << ": a dry run ran tasks";
  }
  EXPECT_GE(specs, 2);
}

}  // namespace
