// `aerowatch eval-suite [--out DIR] [--real] [--config NAME...] [--seeds N...] [--perturb K]`:
// renders (or reuses) every bundled scenario of assets/scenarios (core/synth, as `aerowatch
// synth` does), and with --seeds also renders each again with every seed given (clip NAME@SEED,
// a second table summarising each scenario over its renders: one render's lead can be luck), runs
// detection once per clip and per distinct set of detection parameters, tracking per
// configuration, scores each run (core/eval/track_eval.hpp) and prints the table. Configurations:
// "default" (the shipped defaults) and the bundled profiles of assets/params: "paper" (the method
// as written), "beyond" (every beyond-the-paper part on), the presets; --params and --set apply
// over every configuration's profile, as with `track --config`.
//
// Detections are kept in DIR/detect/CLIP (the --params/--set detection parameters) and
// DIR/detect-CONFIG/CLIP (a configuration whose overrides change a detection parameter, e.g.
// paper's homography.fallback_model=off and detect.erode_reconstruct=false), each with
// detect_params.txt: the "stage.field=value" lines of every stage up to detection. A later
// run reuses a folder only when those lines match its own, so changing a detection parameter with
// --set detects again.
//
// --perturb K also runs every configuration NAME with K other RANSAC seeds (homography.seed + 1
// .. + K) as configurations NAME~1 .. NAME~K: a change that should not matter, so the spread of
// their rows is how far any number moves by chance, the yardstick for a change of parameters.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <utility>

#include "core/common/assets.hpp"
#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/suite.hpp"
#include "core/params/params_io.hpp"
#include "core/params/presets.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/run/track_run.hpp"
#include "src/command.hpp"

namespace {

namespace fs = std::filesystem;

struct Opts {
  std::string out = "eval-suite";
  bool real = false;
  std::vector<std::string> configs = {"paper", "beyond", "default"};
  std::vector<std::string> only;     // scenario names (empty = all)
  std::vector<std::uint64_t> seeds;  // extra renders of every scenario
  int perturb = 0;                   // RANSAC-seed variants of every configuration
  aw::cli::ParamsOptions params;
};

// The bundled presets' names joined by '|'.
std::string JoinedPresetNames() {
  std::string s;
  for (const std::string& n : aw::PresetNames()) s += (s.empty() ? "" : "|") + n;
  return s;
}

// A configuration's parameters: the defaults, its bundled profile (assets/params/NAME.json:
// paper, beyond, the presets; none for "default"), then --params and --set over it, as `track
// --config NAME --params ... --set ...` resolves them.
aw::Params ConfigParams(const std::string& name, const aw::cli::ParamsOptions& given) {
  if (name != "default" && aw::PresetPath(name).empty())
    throw aw::Error(aw::ExitCode::kUsage, "eval-suite: unknown configuration '" + name +
                                              "' (default|" + JoinedPresetNames() + ")");
  aw::cli::ParamsOptions o = given;
  o.config = name == "default" ? "" : name;
  return aw::cli::ResolveParams(o);
}

// The parameters that decide a clip's detections: every stage up to and including detect, one
// "stage.field=value" line each, in table order.
std::string DetectionParamsText(const aw::Params& p) {
  const std::vector<std::string>& stages = aw::ParamStages();
  const auto detect = std::find(stages.begin(), stages.end(), "detect");
  const int last = static_cast<int>(detect - stages.begin());
  std::string s;
  for (const aw::ParamInfo& r : aw::ParamTable())
    if (r.stage_index <= last) s += r.key + "=" + aw::FormatParamValue(r, r.get(p)) + "\n";
  return s;
}

struct Detected {
  std::vector<aw::FrameRow> frames;
  std::vector<aw::DetectionRow> dets;
  std::vector<aw::DetectionRow> weak;  // weak candidates (detect.weak_seed_ratio)
  std::vector<aw::DetectionRow> tbd;   // track-before-detect candidates (tbd.enabled)
  cv::Size frame_size_px;              // from run.json (TrackerInput::frame_size_px)
};

// Detection rows of a clip: reused from det_dir when it holds them for these exact detection
// parameters, else computed and saved (detect_params.txt last, so an interrupted run is redone).
Detected DetectClip(const std::string& name, const std::string& video, const std::string& det_dir,
                    const aw::Params& params) {
  Detected d;
  const std::string key = DetectionParamsText(params);
  const std::string key_path = det_dir + "/detect_params.txt";
  // run.json holds the frame size (the collision decision's camera): a folder without it is
  // redone.
  // With the channel on, so is tbd_detections.csv (folders from before it was kept are redone).
  const bool have = fs::exists(det_dir + "/frames.csv") &&
                    fs::exists(det_dir + "/detections.csv") && fs::exists(det_dir + "/run.json") &&
                    (!params.tbd.enabled || fs::exists(det_dir + "/" + aw::kTbdDetectionsCsv));
  if (have && fs::exists(key_path) && aw::ReadFileText(key_path) == key) {
    aw::ReadDetectRun(det_dir, &d.frames, &d.dets, &d.weak, &d.frame_size_px);
    aw::ReadTbdCandidates(det_dir, &d.tbd);
    return d;
  }
  if (have)
    std::fprintf(stderr, "%s: %s holds detections made with other parameters; detecting again\n",
                 name.c_str(), det_dir.c_str());
  aw::TrackRun run;
  aw::RunTrackOnVideo(video, params, &run);
  aw::EnsureOutputDir(det_dir);
  aw::WriteDetectRun(det_dir, video, run.frame_size_px, run.recorder.events.fps, run.batch.frames,
                     run.batch.detections, run.batch.weak_detections,
                     params.tbd.enabled ? &run.batch.tbd_detections : nullptr);
  aw::WriteFileAtomic(key_path, key);
  d.frames = std::move(run.batch.frames);
  d.dets = std::move(run.batch.detections);
  d.weak = std::move(run.batch.weak_detections);
  d.tbd = std::move(run.batch.tbd_detections);
  d.frame_size_px = run.frame_size_px;
  return d;
}

std::string Fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

int Run(const Opts& o) {
  const aw::Params base = ConfigParams("default", o.params);
  // Each configuration (with its --perturb variants): its row name, its parameters, resolved
  // (and its name validated) before any work, and the detection parameters that key its
  // detections.
  struct Config {
    std::string name;
    aw::Params params;
    std::string key;
  };
  std::vector<Config> configs;
  for (const std::string& c : o.configs) {
    const aw::Params p = ConfigParams(c, o.params);
    for (int k = 0; k <= o.perturb; ++k) {
      Config cfg{k == 0 ? c : c + "~" + std::to_string(k), p, ""};
      cfg.params.homography.seed = p.homography.seed + k;
      cfg.key = DetectionParamsText(cfg.params);
      configs.push_back(std::move(cfg));
    }
  }
  const std::string base_key = DetectionParamsText(base);
  aw::EnsureOutputDir(o.out);
  struct Clip {
    std::string name, video, gt_dir;
    bool synthetic;
    std::string scenario;  // synthetic: the scenario file's stem (name without @SEED)
  };
  std::vector<Clip> clips;
  std::vector<std::string> scenarios;  // synthetic scenario names, in clip order
  const std::string scen_dir = aw::BundledScenarioDir();
  for (const std::string& s : aw::ListScenarioFiles(scen_dir, o.only)) {
    const std::string scenario = fs::path(s).stem().string();
    scenarios.push_back(scenario);
    // The scenario's own render, then one per other seed.
    std::vector<std::optional<std::uint64_t>> seeds = {std::nullopt};
    if (!o.seeds.empty()) {
      const std::uint64_t own = aw::ScenarioSeed(s);
      for (const std::uint64_t seed : o.seeds)
        if (seed != own && std::find(seeds.begin(), seeds.end(), seed) == seeds.end())
          seeds.push_back(seed);
    }
    for (const auto& seed : seeds) {
      const std::string name = scenario + (seed ? "@" + std::to_string(*seed) : "");
      const std::string dir = o.out + "/scenes/" + name;
      if (!fs::exists(dir + "/clip.mp4") || !fs::exists(dir + "/gt_objects.json"))
        std::fprintf(stderr, "rendering %s\n", name.c_str());
      aw::EnsureScenarioClip(s, dir, seed);
      clips.push_back({name, dir + "/clip.mp4", dir, true, scenario});
    }
  }
  if (o.real) {
    const std::string real = aw::AssetsDir() + "/clips/real";
    if (!fs::is_directory(real))
      throw aw::Error(aw::ExitCode::kInputError, "--real: no folder " + real);
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(real))
      if (fs::exists(e.path() / "clip.mp4")) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& d : dirs)
      clips.push_back(
          {"real/" + d.filename().string(), (d / "clip.mp4").string(), d.string(), false, ""});
  }
  if (clips.empty())
    throw aw::Error(aw::ExitCode::kInputError,
                    scen_dir + ": no scenario to evaluate (and --real not given)");

  // The configuration column fits the longest name (8 wide for paper, beyond, default).
  int cw = 8;
  for (const Config& c : configs) cw = std::max(cw, static_cast<int>(c.name.size()));
  const std::string config_head = "config" + std::string(static_cast<size_t>(cw) - 5, ' ');
  std::string table = "clip                                " + config_head +
                      "warned  tca_s   range_m  false  false/min  MOTA     IDF1   IDSW\n";
  std::string real_table = "clip                                " + config_head +
                           "recall  false/frame  ids/object  MOTA     IDF1    warnings  clutter\n";
  // Synthetic scores by scenario and configuration, in render order (for the seeds table).
  std::map<std::pair<std::string, std::string>, std::vector<aw::SuiteScore>> by_scenario;
  for (const Clip& c : clips) {
    std::fprintf(stderr, "%s\n", c.name.c_str());
    std::map<std::string, Detected> detected;  // by DetectionParamsText
    for (const Config& config : configs) {
      const std::string& cfg = config.name;
      const aw::Params& params = config.params;
      const std::string& key = config.key;
      auto it = detected.find(key);
      if (it == detected.end()) {
        const std::string det_dir =
            o.out + (key == base_key ? "/detect/" : "/detect-" + cfg + "/") + c.name;
        it = detected.emplace(key, DetectClip(c.name, c.video, det_dir, params)).first;
      }
      const std::vector<aw::FrameRow>& frames = it->second.frames;
      aw::TrackRecorder rec;
      rec.keep_log = true;
      rec.events.video = c.video;
      aw::RunTrackOnDetections(frames, it->second.dets, params, &rec, &it->second.weak,
                               it->second.frame_size_px, &it->second.tbd);
      const std::string run_dir = o.out + "/runs/" + cfg + "/" + c.name;
      aw::EnsureOutputDir(run_dir);
      aw::WriteTrackOutputs(run_dir, frames, rec);
      const aw::RunEvaluation e = aw::EvaluateRunDirs(c.gt_dir, run_dir);
      aw::WriteFileAtomic(run_dir + "/eval.json", aw::RunEvaluationJson(e));
      char line[512];
      if (c.synthetic) {
        const aw::SuiteScore sc = aw::ScoreSyntheticRun(e);
        by_scenario[{c.scenario, cfg}].push_back(sc);
        std::snprintf(line, sizeof line, "%-35s %-*s %-7s %-7s %-8s %-6d %-10s %-8s %-6s %lld\n",
                      c.name.c_str(), cw, cfg.c_str(), sc.WarnedText().c_str(),
                      Fmt("%.2f", sc.lead_time_s).c_str(),
                      Fmt("%.0f", sc.range_at_warning_m).c_str(), sc.false_warnings,
                      Fmt("%.2f", sc.false_warnings_per_min).c_str(), Fmt("%.3f", sc.mota).c_str(),
                      Fmt("%.3f", sc.idf1).c_str(), sc.id_switches);
        table += line;
      } else {
        // A real clip's ground truth does not say which objects approach: its warnings (tracks
        // warned, events.json) are counted, not scored; those on no gt object ("clutter") are
        // false whatever the objects do.
        std::snprintf(line, sizeof line, "%-35s %-*s %-7s %-12s %-11s %-8s %-7s %-9zu %d\n",
                      c.name.c_str(), cw, cfg.c_str(), Fmt("%.3f", e.real.recall).c_str(),
                      Fmt("%.2f", e.real.false_boxes_per_frame).c_str(),
                      Fmt("%.2f", e.real.ids_per_object).c_str(), Fmt("%.3f", e.mot.mota).c_str(),
                      Fmt("%.3f", e.mot.idf1).c_str(), rec.events.warnings.size(),
                      e.real.warnings_on_clutter);
        real_table += line;
      }
    }
  }
  std::string all;
  if (table.find('\n') + 1 < table.size()) all += table;
  if (!o.seeds.empty() && !scenarios.empty()) {
    // Each scenario over its renders: warned (summed), the shortest lead of each render that
    // warned, min / median / max over those renders, false warnings (summed).
    std::string seeds_table = "scenario (all renders)              " + config_head +
                              "renders  warned  tca_s min  median  max     false\n";
    for (const std::string& scen : scenarios)
      for (const Config& config : configs) {
        const std::string& cfg = config.name;
        const aw::SeedSummary sm = aw::SummarizeRenders(by_scenario[{scen, cfg}]);
        char line[512];
        std::snprintf(line, sizeof line, "%-35s %-*s %-8d %-7s %-10s %-7s %-7s %d\n", scen.c_str(),
                      cw, cfg.c_str(), sm.renders, sm.WarnedText().c_str(),
                      Fmt("%.2f", sm.lead_min_s).c_str(), Fmt("%.2f", sm.lead_median_s).c_str(),
                      Fmt("%.2f", sm.lead_max_s).c_str(), sm.false_warnings);
        seeds_table += line;
      }
    all += (all.empty() ? "" : "\n") + seeds_table;
  }
  if (o.real) all += (all.empty() ? "" : "\n") + real_table;
  std::fputs(all.c_str(), stdout);
  aw::WriteFileAtomic(o.out + "/table.txt", all);
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(55, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "eval-suite", "render every bundled scenario, track it in each configuration, score it");
  sub->add_option("--out", opts->out, "working folder (renders, detections, runs, table.txt)");
  sub->add_flag("--real", opts->real, "also evaluate the real clips (clips/real of the assets)");
  sub->add_option("--config", opts->configs,
                  "configurations: paper, beyond, default, or a preset of assets/params by name")
      ->take_all();
  sub->add_option("--scenario", opts->only, "only these scenario names")->take_all();
  sub->add_option("--seeds", opts->seeds,
                  "also render every scenario with each of these seeds (clips NAME@SEED) and "
                  "summarise each scenario over its renders")
      ->take_all();
  sub->add_option("--perturb", opts->perturb,
                  "also run every configuration NAME with K other RANSAC seeds (homography.seed) "
                  "as NAME~1..NAME~K: how far each number moves by chance")
      ->check(CLI::Range(0, 20));
  aw::cli::AddParamsOptions(sub, &opts->params, false);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
