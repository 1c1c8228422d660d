#include "core/sweep/sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "core/common/error.hpp"
#include "core/common/file_hash.hpp"
#include "core/common/fs_util.hpp"
#include "core/params/params_io.hpp"
#include "core/params/presets.hpp"
#include "core/run/track_run.hpp"
#include "core/synth/encounter_model.hpp"

namespace aw::sweep {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

[[noreturn]] void Bad(const std::string& where, const std::string& what) {
  throw Error(ExitCode::kInputError, where + ": " + what);
}

std::string Fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// File-name safe: letters, digits and . _ = - + , kept; anything else becomes '_'.
std::string SafeName(const std::string& s) {
  std::string o;
  for (char c : s)
    o += (std::isalnum(static_cast<unsigned char>(c)) || std::strchr("._=-+,", c)) ? c : '_';
  return o.empty() ? "_" : o;
}

json ReadJson(const std::string& path) {
  const std::string text = ReadFileText(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    Bad(path, "not valid JSON (" + what + ")");
  }
}

void CheckKeys(const json& j, const std::string& where, const std::set<std::string>& known) {
  if (!j.is_object()) Bad(where, "must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) Bad(where, "unknown key '" + it.key() + "'");
}

std::string Resolve(const std::string& base_dir, const std::string& p) {
  if (fs::path(p).is_absolute()) return p;
  return fs::weakly_canonical(fs::path(base_dir) / p).string();
}

std::string FindVideo(const std::string& dir) {
  if (fs::exists(dir + "/clip.mp4")) return dir + "/clip.mp4";
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string x = e.path().extension().string();
    if (x == ".mp4" || x == ".avi" || x == ".mov" || x == ".mkv")
      found.push_back(e.path().string());
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? "" : found.front();
}

struct NamedParams {
  std::string name;
  Params params;
};

// The base of a parameter-set entry: defaults, then preset, then file, then set.
Params BaseParams(const json& e, const std::string& where, const std::string& spec_dir) {
  Params p;
  if (e.contains("preset")) {
    if (!e["preset"].is_string()) Bad(where, "'preset' must be a string");
    const std::string name = e["preset"].get<std::string>();
    if (name != "default") {
      const std::string path = PresetPath(name);
      if (path.empty()) {
        std::string names;
        for (const auto& n : PresetNames()) names += (names.empty() ? "" : ", ") + n;
        Bad(where, "unknown preset '" + name + "' (default, " + names + ")");
      }
      ApplyParamsFile(path, &p);
    }
  }
  if (e.contains("file")) {
    if (!e["file"].is_string()) Bad(where, "'file' must be a string");
    ApplyParamsFile(Resolve(spec_dir, e["file"].get<std::string>()), &p);
  }
  if (e.contains("set")) {
    if (!e["set"].is_array()) Bad(where, "'set' must be an array of \"stage.field=value\"");
    std::vector<std::string> ov;
    for (const auto& s : e["set"]) {
      if (!s.is_string()) Bad(where, "'set' must be an array of \"stage.field=value\"");
      ov.push_back(s.get<std::string>());
    }
    ApplyOverrides(ov, &p);
  }
  RequireValid(p, where);
  return p;
}

void ExpandParamSet(const json& e, const std::string& where, const std::string& spec_dir,
                    std::vector<NamedParams>* out) {
  CheckKeys(e, where, {"name", "preset", "file", "set", "grid", "random"});
  if (!e.contains("name") || !e["name"].is_string()) Bad(where, "'name' (a string) is required");
  const std::string name = e["name"].get<std::string>();
  const Params base = BaseParams(e, where, spec_dir);
  if (e.contains("grid") && e.contains("random")) Bad(where, "give 'grid' or 'random', not both");
  if (e.contains("grid")) {
    const json& g = e["grid"];
    if (!g.is_object() || g.empty()) Bad(where, "'grid' must map \"stage.field\" to value lists");
    std::vector<std::pair<const ParamInfo*, std::vector<std::string>>> axes;
    for (auto it = g.begin(); it != g.end(); ++it) {
      const ParamInfo* info = FindParam(it.key());
      if (!info) Bad(where, "grid: unknown parameter '" + it.key() + "'");
      if (!it.value().is_array() || it.value().empty())
        Bad(where, "grid: '" + it.key() + "' must be a non-empty array of values");
      std::vector<std::string> vals;
      for (const auto& v : it.value())
        vals.push_back(v.is_string() ? v.get<std::string>() : v.dump());
      axes.push_back({info, vals});
    }
    std::vector<size_t> idx(axes.size(), 0);
    while (true) {
      std::vector<std::string> ov;
      std::string label;
      for (size_t a = 0; a < axes.size(); ++a) {
        ov.push_back(axes[a].first->key + "=" + axes[a].second[idx[a]]);
        label += (a ? "," : "") + ov.back();
      }
      Params p = base;
      ApplyOverrides(ov, &p);
      out->push_back({name + "+" + label, p});
      size_t a = 0;
      while (a < axes.size() && ++idx[a] == axes[a].second.size()) idx[a++] = 0;
      if (a == axes.size()) break;
    }
    return;
  }
  if (e.contains("random")) {
    const json& r = e["random"];
    CheckKeys(r, where + ".random", {"count", "seed", "keys"});
    if (!r.contains("count") || !r["count"].is_number_integer() || r["count"].get<int>() < 1)
      Bad(where, "random: 'count' must be a positive integer");
    if (!r.contains("keys") || !r["keys"].is_array() || r["keys"].empty())
      Bad(where, "random: 'keys' must list \"stage.field\" names");
    std::vector<const ParamInfo*> keys;
    for (const auto& k : r["keys"]) {
      const ParamInfo* info = k.is_string() ? FindParam(k.get<std::string>()) : nullptr;
      if (!info) Bad(where, "random: unknown parameter " + k.dump());
      keys.push_back(info);
    }
    const uint64_t seed = r.value("seed", 1ull);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0, 1);
    for (int i = 0; i < r["count"].get<int>(); ++i) {
      Params p = base;
      bool ok = false;
      for (int attempt = 0; attempt < 200 && !ok; ++attempt) {
        p = base;
        for (const ParamInfo* info : keys) {
          double v = info->min + (info->max - info->min) * u01(rng);
          if (info->kind != ParamKind::kFloat)
            v = std::round(v);
          else if (info->step > 0)
            v = info->min + std::round((v - info->min) / info->step) * info->step;
          info->set(p, std::clamp(v, info->min, info->max));
        }
        ok = p.Check().empty();
      }
      if (!ok) Bad(where, "random: no valid draw in 200 tries (the keys constrain each other)");
      out->push_back({name + "+" + std::to_string(i), p});
    }
    return;
  }
  out->push_back({name, base});
}

ojson PlanJson(const Plan& p) {
  ojson j;
  j["aerowatch_sweep_plan"] = 1;
  j["clips"] = ojson::array();
  for (const ClipEntry& c : p.clips) {
    ojson o;
    o["key"] = c.key;
    o["dir"] = c.dir;
    o["video"] = c.video;
    o["sampled"] = c.sampled;
    o["cost"] = c.cost;
    if (c.sampled) {
      o["model"] = c.model;
      o["seed"] = c.seed;
      o["index"] = c.index;
    }
    j["clips"].push_back(o);
  }
  j["param_sets"] = ojson::array();
  for (const ParamSetEntry& s : p.param_sets)
    j["param_sets"].push_back({{"name", s.name}, {"file", s.file}, {"hash", s.hash}});
  return j;
}

ojson NumOrNull(double v) {
  return std::isfinite(v) ? ojson(std::round(v * 1e6) / 1e6) : ojson(nullptr);
}

double ProcessCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

std::string Plan::ResultPath(size_t clip, size_t pset) const {
  return dir + "/results/" + clips[clip].key + "/" + param_sets[pset].name + ".json";
}

Plan BuildPlan(const std::string& spec_path, const std::string& out_dir) {
  const json spec = ReadJson(spec_path);
  const std::string spec_dir = fs::absolute(spec_path).parent_path().string();
  CheckKeys(spec, spec_path, {"aerowatch_sweep", "description", "encounters", "param_sets"});
  if (!spec.contains("aerowatch_sweep") || spec["aerowatch_sweep"] != 1)
    Bad(spec_path, "'aerowatch_sweep': 1 is required");
  if (!spec.contains("encounters") || !spec["encounters"].is_array() || spec["encounters"].empty())
    Bad(spec_path, "'encounters' must be a non-empty array");
  if (!spec.contains("param_sets") || !spec["param_sets"].is_array() || spec["param_sets"].empty())
    Bad(spec_path, "'param_sets' must be a non-empty array");
  Plan plan;
  plan.dir = fs::absolute(out_dir).lexically_normal().string();
  std::set<std::string> set_names;
  for (size_t i = 0; i < spec["encounters"].size(); ++i) {
    const json& e = spec["encounters"][i];
    const std::string where = spec_path + ": encounters[" + std::to_string(i) + "]";
    CheckKeys(e, where, {"name", "model", "count", "seed", "clips"});
    if (!e.contains("name") || !e["name"].is_string()) Bad(where, "'name' (a string) is required");
    const std::string set = SafeName(e["name"].get<std::string>());
    if (!set_names.insert(set).second) Bad(where, "duplicate encounter set name '" + set + "'");
    if (e.contains("clips") == e.contains("count"))
      Bad(where, "give either 'count' (sampled) or 'clips' (a folder of clips)");
    if (e.contains("count")) {
      if (!e["count"].is_number_integer() || e["count"].get<int>() < 1)
        Bad(where, "'count' must be a positive integer");
      const std::string model = e.contains("model")
                                    ? Resolve(spec_dir, e["model"].get<std::string>())
                                    : synth::DefaultEncounterModelPath();
      const synth::EncounterModel m = synth::LoadEncounterModel(model);  // checked now
      const uint64_t seed = e.value("seed", 1ull);
      for (int k = 0; k < e["count"].get<int>(); ++k) {
        const synth::Scenario sc = synth::SampleEncounter(m, seed, k).scenario;
        char name[32];
        std::snprintf(name, sizeof name, "enc_%04d", k);
        ClipEntry c;
        c.key = set + "/" + name;
        c.dir = plan.dir + "/clips/" + c.key;
        c.video = c.dir + "/clip.mp4";
        c.sampled = true;
        c.model = model;
        c.seed = seed;
        c.index = k;
        c.cost = double(sc.frame_count()) * sc.width_px * sc.height_px;
        plan.clips.push_back(c);
      }
    } else {
      if (e.contains("model") || e.contains("seed"))
        Bad(where, "'model' and 'seed' go with 'count', not 'clips'");
      const std::string root = Resolve(spec_dir, e["clips"].get<std::string>());
      if (!fs::is_directory(root)) Bad(where, "clips folder " + root + " does not exist");
      std::vector<std::string> dirs;
      if (!FindVideo(root).empty()) {
        dirs.push_back(root);
      } else {
        for (const auto& d : fs::directory_iterator(root))
          if (d.is_directory() && !FindVideo(d.path().string()).empty())
            dirs.push_back(d.path().string());
      }
      std::sort(dirs.begin(), dirs.end());
      if (dirs.empty()) Bad(where, "no clip (a folder with a video) in " + root);
      for (const std::string& d : dirs) {
        ClipEntry c;
        c.key = set + "/" + SafeName(fs::path(d).filename().string());
        c.dir = d;
        c.video = FindVideo(d);
        if (fs::exists(d + "/info.json")) {
          try {
            const json info = json::parse(ReadFileText(d + "/info.json"));
            c.cost =
                info.value("frames", 0.0) * info.value("width", 0.0) * info.value("height", 0.0);
          } catch (const std::exception&) {
            c.cost = 0;  // unknown
          }
        }
        plan.clips.push_back(c);
      }
    }
  }
  std::vector<NamedParams> sets;
  for (size_t i = 0; i < spec["param_sets"].size(); ++i)
    ExpandParamSet(spec["param_sets"][i], spec_path + ": param_sets[" + std::to_string(i) + "]",
                   spec_dir, &sets);
  std::set<std::string> names;
  EnsureOutputDir(plan.dir + "/params");
  for (const NamedParams& np : sets) {
    ParamSetEntry s;
    s.name = SafeName(np.name);
    if (!names.insert(s.name).second)
      Bad(spec_path, "two parameter sets are named '" + s.name + "'");
    s.file = plan.dir + "/params/" + s.name + ".json";
    const std::string text = ParamsToJson(np.params).dump(2) + "\n";
    s.hash = Fnv1a(text);
    WriteFileAtomic(s.file, text);
    plan.param_sets.push_back(s);
  }
  WriteFileAtomic(plan.dir + "/plan.json", PlanJson(plan).dump(1) + "\n");
  return plan;
}

Plan LoadPlan(const std::string& out_dir) {
  const std::string path = out_dir + "/plan.json";
  if (!fs::exists(path)) Bad(out_dir, "not a sweep folder (no plan.json)");
  const json j = ReadJson(path);
  Plan p;
  p.dir = fs::absolute(out_dir).lexically_normal().string();
  try {
    for (const json& c : j.at("clips")) {
      ClipEntry e;
      e.key = c.at("key").get<std::string>();
      e.dir = c.at("dir").get<std::string>();
      e.video = c.at("video").get<std::string>();
      e.sampled = c.at("sampled").get<bool>();
      e.cost = c.value("cost", 0.0);
      if (e.sampled) {
        e.model = c.at("model").get<std::string>();
        e.seed = c.at("seed").get<uint64_t>();
        e.index = c.at("index").get<int>();
      }
      p.clips.push_back(e);
    }
    for (const json& s : j.at("param_sets"))
      p.param_sets.push_back({s.at("name").get<std::string>(), s.at("file").get<std::string>(),
                              s.at("hash").get<std::string>()});
  } catch (const json::exception& e) {
    Bad(path, std::string("malformed (") + e.what() + ")");
  }
  return p;
}

const std::string& ToolBuild() {
  static const std::string id = [] {
    std::string digest = "unknown";
    try {
      digest = Sha256FileHex("/proc/self/exe").substr(0, 16);
    } catch (const std::exception&) {
    }
    return std::string("aerowatch ") + AW_VERSION + " exe " + digest;
  }();
  return id;
}

bool TaskDone(const Plan& plan, size_t clip, size_t pset) {
  const std::string path = plan.ResultPath(clip, pset);
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  try {
    const json j = json::parse(ReadFileText(path));
    return j.value("status", "") == "ok" &&
           j.value("params_hash", "") == plan.param_sets[pset].hash;
  } catch (const std::exception&) {
    return false;
  }
}

void EnsureClip(const ClipEntry& clip) {
  if (!clip.sampled || fs::exists(clip.dir + "/encounter.json")) return;
  const synth::EncounterModel m = synth::LoadEncounterModel(clip.model);
  synth::WriteEncounter(synth::SampleEncounter(m, clip.seed, clip.index), clip.dir);
}

ojson ScoreTracks(const std::string& gt_dir, const std::vector<MotRow>& tracks,
                  const EventsFile& events, long long frames, double fps) {
  ojson r;
  r["frames"] = frames;
  r["fps"] = fps;
  const bool has_gt = fs::exists(gt_dir + "/gt.csv");
  const std::vector<MotRow> gt = has_gt ? ReadMotCsv(gt_dir + "/gt.csv") : std::vector<MotRow>{};
  const bool synthetic = fs::exists(gt_dir + "/gt_objects.json");
  r["synthetic"] = synthetic;
  ojson approaches = ojson::array();
  int false_alerts = 0;
  if (synthetic) {
    const std::vector<GtObject> objs = ReadGtObjects(gt_dir + "/gt_objects.json");
    const GtFrames gf = fs::exists(gt_dir + "/gt_frames.csv")
                            ? ReadGtFrames(gt_dir + "/gt_frames.csv")
                            : GtFrames{};
    EventsFile ev = events;
    if (ev.frames == 0) ev.frames = static_cast<int>(frames);
    if (ev.fps <= 0) ev.fps = fps;
    const EventMetrics em = EvaluateEvents(objs, gf, gt, tracks, ev);
    false_alerts = em.false_warnings;
    for (const ObjectEventResult& o : em.objects) {
      if (!o.approaching) continue;
      double cpa_s = NAN;
      for (const GtObject& g : objs)
        if (g.id == o.gt_id) cpa_s = g.closest_time_s;
      // First frame a track box is on this object's gt box, as a warning's track is
      // (EvaluateEvents): extended IoU >= kMatchIoU, or a piece of it (at least
      // kPieceInsideFraction of the track box inside the gt box).
      int first = 0;
      for (const MotRow& g : gt) {
        if (g.id != o.gt_id || (first && g.frame >= first)) continue;
        const cv::Rect2d gb(g.x_px, g.y_px, g.w_px, g.h_px);
        for (const MotRow& t : tracks) {
          if (t.frame != g.frame) continue;
          const cv::Rect2d tb(t.x_px, t.y_px, t.w_px, t.h_px);
          if (ExtendedIoU(gb, tb) >= kMatchIoU ||
              (tb.area() > 0 && (gb & tb).area() >= kPieceInsideFraction * tb.area())) {
            first = g.frame;
            break;
          }
        }
      }
      ojson a;
      a["id"] = o.gt_id;
      a["warned"] = o.warned;
      a["lead_s"] = o.warned ? NumOrNull(o.time_to_closest_at_warning_s) : ojson(nullptr);
      a["range_at_warning_m"] = o.warned ? NumOrNull(o.range_at_warning_m) : ojson(nullptr);
      a["cpa_time_s"] = NumOrNull(cpa_s);
      a["first_track_s_before_cpa"] = first ? NumOrNull(cpa_s - (first - 1) / fps) : ojson(nullptr);
      approaches.push_back(a);
    }
  } else if (has_gt) {
    RealClipMetrics rm = EvaluateRealClip(gt, tracks, frames);
    CountWarningsOnObjects(gt, tracks, events, &rm);
    false_alerts = rm.warnings_on_clutter;
  } else {
    false_alerts = static_cast<int>(events.warnings.size());
  }
  r["threat_clip"] = !approaches.empty();
  r["approaches"] = approaches;
  r["warnings"] = events.warnings.size();
  r["false_alerts"] = false_alerts;
  if (!gt.empty()) {
    const MotMetrics m = EvaluateMot(gt, tracks);
    r["mot"] = {{"gt_boxes", m.gt_boxes}, {"track_boxes", m.track_boxes},
                {"matches", m.matches},   {"false_positives", m.false_positives},
                {"misses", m.misses},     {"id_switches", m.id_switches},
                {"idtp", m.idtp},         {"idfp", m.idfp},
                {"idfn", m.idfn}};
  }
  return r;
}

bool RunTask(const Plan& plan, size_t clip, size_t pset, const std::string& run_id) {
  const ClipEntry& c = plan.clips[clip];
  const ParamSetEntry& s = plan.param_sets[pset];
  ojson r;
  r["status"] = "ok";
  r["clip"] = c.key;
  r["param_set"] = s.name;
  r["params_hash"] = s.hash;
  auto t0 = std::chrono::steady_clock::now();
  double c0 = ProcessCpuS();
  bool ok = true;
  double render_wall_s = 0, render_cpu_s = 0;
  try {
    if (c.sampled && !fs::exists(c.dir + "/encounter.json")) {
      EnsureClip(c);
      render_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      render_cpu_s = ProcessCpuS() - c0;
      t0 = std::chrono::steady_clock::now();
      c0 = ProcessCpuS();
    }
    const Params params = LoadParamsFile(s.file);
    TrackRun run;
    RunTrackOnVideo(c.video, params, &run);
    const long long frames = static_cast<long long>(run.batch.frames.size());
    if (frames == 0) throw Error(ExitCode::kInputError, c.video + ": no decodable frame");
    double fps = run.recorder.events.fps;
    if (!(fps > 0)) fps = 30;
    ojson scored = ScoreTracks(c.dir, run.recorder.rows, run.recorder.events, frames, fps);
    for (auto it = scored.begin(); it != scored.end(); ++it) r[it.key()] = it.value();
  } catch (const std::exception& e) {
    ok = false;
    r = ojson();
    r["status"] = "failed";
    r["clip"] = c.key;
    r["param_set"] = s.name;
    r["params_hash"] = s.hash;
    r["error"] = e.what();
  }
  r["track_wall_s"] =
      std::round(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() *
                 1e3) /
      1e3;
  r["track_cpu_s"] = std::round((ProcessCpuS() - c0) * 1e3) / 1e3;
  if (!run_id.empty()) r["run"] = run_id;
  r["tool"] = ToolBuild();
  if (render_wall_s > 0) {  // this task rendered the clip (timed apart from tracking)
    r["render_wall_s"] = std::round(render_wall_s * 1e3) / 1e3;
    r["render_cpu_s"] = std::round(render_cpu_s * 1e3) / 1e3;
  }
  const std::string path = plan.ResultPath(clip, pset);
  EnsureOutputDir(fs::path(path).parent_path().string());
  WriteFileAtomic(path, r.dump(1) + "\n");
  return ok;
}

void BeginRun(const std::string& dir) {
  char id[64];
  std::snprintf(id, sizeof id, "%lld-%d",
                static_cast<long long>(std::chrono::system_clock::now().time_since_epoch().count()),
                static_cast<int>(getpid()));
  std::error_code ec;
  fs::remove_all(dir + "/claims", ec);
  fs::remove_all(dir + "/logs/progress", ec);
  EnsureOutputDir(dir + "/claims/" + std::string(id));
  EnsureOutputDir(dir + "/logs/progress");
  WriteFileAtomic(dir + "/run_id", std::string(id) + "\n");
}

long long RunProgress(const std::string& dir, long long* failed) {
  long long done = 0, bad = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir + "/logs/progress", ec)) {
    long long d = 0, f = 0;
    if (FILE* fp = std::fopen(e.path().c_str(), "r")) {
      if (std::fscanf(fp, "%lld %lld", &d, &f) != 2) d = f = 0;
      std::fclose(fp);
    }
    done += d, bad += f;
  }
  if (failed) *failed = bad;
  return done;
}

namespace {

bool FailedInRun(const std::string& result_path, const std::string& run) {
  std::error_code ec;
  if (!fs::exists(result_path, ec)) return false;
  try {
    const json j = json::parse(ReadFileText(result_path));
    return j.value("status", "") == "failed" && j.value("run", "") == run;
  } catch (const std::exception&) {
    return false;
  }
}

std::string ReadRunId(const std::string& dir) {
  std::string id = ReadFileText(dir + "/run_id");
  while (!id.empty() && (id.back() == '\n' || id.back() == ' ')) id.pop_back();
  return id;
}

}  // namespace

std::string RecordDeadWorker(const std::string& dir, int pid, const std::string& how) {
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  const std::string base = dir + "/logs/progress/" + std::string(host) + "-" + std::to_string(pid);
  const std::string run = ReadRunId(dir);
  std::string path;
  std::error_code ec;
  if (fs::exists(base + ".current", ec)) {
    try {
      const json cur = json::parse(ReadFileText(base + ".current"));
      path = cur.at("path").get<std::string>();
      ojson r;
      r["status"] = "failed";
      r["clip"] = cur.at("clip");
      r["param_set"] = cur.at("param_set");
      r["params_hash"] = cur.at("params_hash");
      r["error"] = "the worker process died during this task (" + how + ")";
      r["run"] = run;
      EnsureOutputDir(fs::path(path).parent_path().string());
      WriteFileAtomic(path, r.dump(1) + "\n");
      fs::remove(cur.at("claim").get<std::string>(), ec);
    } catch (const std::exception&) {
      path.clear();
    }
    fs::remove(base + ".current", ec);
  }
  // Release every clip this worker claimed (the claim file names host and pid).
  const std::string me = std::string(host) + " " + std::to_string(pid) + "\n";
  for (const auto& e : fs::directory_iterator(dir + "/claims/" + run, ec)) {
    std::string who;
    try {
      who = ReadFileText(e.path().string());
    } catch (const std::exception&) {
      continue;
    }
    if (who == me) fs::remove(e.path(), ec);
  }
  return path;
}

namespace {

// Creates `path` exclusively, holding "HOST PID\n"; false when it exists (another worker has it).
bool TakeClaim(const std::string& path, const std::string& who) {
  const int fd = ::open(path.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
  if (fd < 0) return false;
  if (::write(fd, who.data(), who.size()) < 0) { /* the claim is the file itself */
  }
  ::close(fd);
  return true;
}

// Whether the claim at `path` is held by a live process of this host (a claim of another host
// cannot be checked and counts as not live).
bool ClaimLiveHere(const std::string& path, const std::string& host) {
  std::string who;
  try {
    who = ReadFileText(path);
  } catch (const std::exception&) {
    return false;
  }
  char h[256] = {0};
  int pid = 0;
  if (std::sscanf(who.c_str(), "%255s %d", h, &pid) != 2 || host != h || pid <= 0) return false;
  return ::kill(pid, 0) == 0 || errno == EPERM;
}

}  // namespace

int RunShare(const std::string& dir, int share, int shares) {
  const Plan plan = LoadPlan(dir);
  const std::string run_id = ReadRunId(dir);
  const std::string claims = dir + "/claims/" + run_id;
  EnsureOutputDir(claims);
  EnsureOutputDir(dir + "/logs/progress");
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  const std::string counter =
      dir + "/logs/progress/" + std::string(host) + "-" + std::to_string(getpid()) + ".txt";
  const std::string current =
      dir + "/logs/progress/" + std::string(host) + "-" + std::to_string(getpid()) + ".current";
  const std::string who = std::string(host) + " " + std::to_string(getpid()) + "\n";
  const size_t n = plan.clips.size();
  long long done = 0, failed = 0;
  std::fprintf(stderr, "sweep: worker %d/%d (pid %d on %s), run %s\n", share, shares,
               static_cast<int>(getpid()), host, run_id.c_str());
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return plan.clips[a].cost > plan.clips[b].cost; });
  // Tasks are claimed one by one (claims/RUN/CLIP#K), so workers share a clip's parameter sets
  // and none idles while another tracks the last clips. A sampled clip not yet rendered is
  // rendered once, by the worker holding its render claim (claims/RUN/CLIP.render); the others
  // take other work meanwhile and wait only when the rest of the run hangs on renders under way
  // (of live processes of this host).
  std::vector<char> finished(n, 0), rendering(n, 0);  // rendering: this worker holds the claim
  while (true) {
    bool ran = false, waiting = false;
    for (const size_t ci : order) {
      if (finished[ci]) continue;
      const ClipEntry& c = plan.clips[ci];
      const std::string base = claims + "/" + SafeName(c.key);
      std::vector<size_t> todo;
      for (size_t p = 0; p < plan.param_sets.size(); ++p)
        if (!fs::exists(base + "#" + std::to_string(p)) && !TaskDone(plan, ci, p) &&
            !FailedInRun(plan.ResultPath(ci, p), run_id))
          todo.push_back(p);
      if (todo.empty()) {
        finished[ci] = 1;
        continue;
      }
      if (c.sampled && !rendering[ci] && !fs::exists(c.dir + "/encounter.json")) {
        if (!TakeClaim(base + ".render", who)) {
          if (!fs::exists(c.dir + "/encounter.json") && ClaimLiveHere(base + ".render", host))
            waiting = true;
          continue;
        }
        rendering[ci] = 1;
      }
      for (size_t p : todo) {
        const std::string claim = base + "#" + std::to_string(p);
        if (!TakeClaim(claim, who)) continue;                       // another worker has it
        if (FailedInRun(plan.ResultPath(ci, p), run_id)) continue;  // its worker died on it
        ojson cur;
        cur["path"] = plan.ResultPath(ci, p);
        cur["clip"] = c.key;
        cur["param_set"] = plan.param_sets[p].name;
        cur["params_hash"] = plan.param_sets[p].hash;
        cur["claim"] = claim;
        WriteFileAtomic(current, cur.dump() + "\n");
        const bool ok = RunTask(plan, ci, p, run_id);
        ++done;
        failed += !ok;
        if (!ok)
          std::fprintf(stderr, "sweep: task %s x %s failed (see %s)\n", c.key.c_str(),
                       plan.param_sets[p].name.c_str(), plan.ResultPath(ci, p).c_str());
        WriteFileAtomic(counter, std::to_string(done) + " " + std::to_string(failed) + "\n");
        ran = true;
        break;  // rescan from the costliest clip: its remaining tasks come first
      }
      if (ran) break;
    }
    if (ran) continue;
    if (!waiting) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  std::error_code ec;
  fs::remove(current, ec);
  return static_cast<int>(failed);
}

double Quantile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

ojson Summarize(const Plan& plan, const std::vector<std::vector<json>>& results) {
  ojson out;
  out["tasks"] = plan.clips.size() * plan.param_sets.size();
  out["clips"] = plan.clips.size();
  ojson failed = ojson::array();
  long long missing = 0;
  std::map<std::string, long long> builds;  // "tool" -> results
  ojson sets = ojson::array();
  for (size_t p = 0; p < plan.param_sets.size(); ++p) {
    int encounters = 0, threat_clips = 0, approaches = 0, warned = 0, false_alerts = 0;
    int failed_here = 0;
    long long nonthreat_frames = 0;
    double nonthreat_s = 0;
    std::vector<double> leads, first_track;
    long long gtb = 0, trb = 0, fp = 0, miss = 0, ids = 0, idtp = 0;
    bool has_mot = false;
    for (size_t c = 0; c < plan.clips.size(); ++c) {
      const json& r = results[c][p];
      if (r.is_null()) {
        ++missing;
        continue;
      }
      ++builds[r.value("tool", "unrecorded")];
      if (r.value("status", "") != "ok") {
        ++failed_here;
        failed.push_back({{"clip", plan.clips[c].key},
                          {"param_set", plan.param_sets[p].name},
                          {"error", r.value("error", "")}});
        continue;
      }
      ++encounters;
      const json& ap = r["approaches"];
      if (ap.empty()) {
        nonthreat_frames += r["frames"].get<long long>();
        nonthreat_s += r["frames"].get<double>() / r["fps"].get<double>();
        false_alerts += r["false_alerts"].get<int>();
      } else {
        ++threat_clips;
      }
      for (const json& a : ap) {
        ++approaches;
        if (a["warned"].get<bool>()) {
          ++warned;
          if (a["lead_s"].is_number()) leads.push_back(a["lead_s"].get<double>());
        }
        if (a["first_track_s_before_cpa"].is_number())
          first_track.push_back(a["first_track_s_before_cpa"].get<double>());
      }
      if (r.contains("mot")) {
        has_mot = true;
        const json& m = r["mot"];
        gtb += m["gt_boxes"].get<long long>();
        trb += m["track_boxes"].get<long long>();
        fp += m["false_positives"].get<long long>();
        miss += m["misses"].get<long long>();
        ids += m["id_switches"].get<long long>();
        idtp += m["idtp"].get<long long>();
      }
    }
    std::sort(leads.begin(), leads.end());
    const double hours = nonthreat_s / 3600.0;
    ojson s;
    s["name"] = plan.param_sets[p].name;
    s["encounters"] = encounters;
    s["failed"] = failed_here;
    s["threat_encounters"] = threat_clips;
    s["approaches"] = approaches;
    s["approaches_warned"] = warned;
    s["warned_share"] = approaches ? NumOrNull(double(warned) / approaches) : ojson(nullptr);
    s["median_lead_s"] = NumOrNull(Quantile(leads, 0.5));
    s["lead_p10_s"] = NumOrNull(Quantile(leads, 0.1));
    s["first_track_s_before_cpa"] = NumOrNull(Quantile(first_track, 0.5));
    s["false_alerts"] = false_alerts;
    s["non_threat_frames"] = nonthreat_frames;
    s["flight_hours"] = NumOrNull(hours);
    s["false_alerts_per_hour"] = hours > 0 ? NumOrNull(false_alerts / hours) : ojson(nullptr);
    if (has_mot && gtb > 0) {
      s["mota"] = NumOrNull(1.0 - double(miss + fp + ids) / double(gtb));
      s["idf1"] = NumOrNull(2.0 * double(idtp) / double(gtb + trb));
    } else {
      s["mota"] = nullptr;
      s["idf1"] = nullptr;
    }
    ojson lj = ojson::array();
    for (double l : leads) lj.push_back(NumOrNull(l));
    s["leads_s"] = lj;
    sets.push_back(s);
  }
  out["missing"] = missing;
  out["failed"] = failed;
  std::vector<std::pair<std::string, long long>> by_count(builds.begin(), builds.end());
  std::stable_sort(by_count.begin(), by_count.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  ojson bj = ojson::array();
  for (const auto& [tool, n] : by_count) bj.push_back({{"tool", tool}, {"results", n}});
  out["builds"] = bj;
  out["param_sets"] = sets;
  return out;
}

namespace {

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string F(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string Cell(const ojson& v, const char* fmt) {
  return v.is_number() ? F(fmt, v.get<double>()) : std::string("–");
}

// Histogram of the leads (0.5 s bins), one small SVG.
std::string LeadHistogram(const ojson& leads, double max_s) {
  const int bins = std::max(1, static_cast<int>(std::ceil(max_s / 0.5)));
  std::vector<int> n(static_cast<size_t>(bins), 0);
  for (const auto& l : leads) {
    if (!l.is_number()) continue;
    const int b = std::clamp(static_cast<int>(l.get<double>() / 0.5), 0, bins - 1);
    ++n[static_cast<size_t>(b)];
  }
  const int top = std::max(1, *std::max_element(n.begin(), n.end()));
  const double w = 320, h = 80, bw = w / bins;
  std::string s = "<svg width='340' height='100' xmlns='http://www.w3.org/2000/svg'>";
  for (int b = 0; b < bins; ++b) {
    const double bh = h * n[static_cast<size_t>(b)] / top;
    s += "<rect x='" + F("%.1f", 10 + b * bw) + "' y='" + F("%.1f", 5 + h - bh) + "' width='" +
         F("%.1f", std::max(1.0, bw - 1)) + "' height='" + F("%.1f", bh) + "' fill='#4a7'><title>" +
         F("%.1f", b * 0.5) + "-" + F("%.1f", b * 0.5 + 0.5) +
         " s: " + std::to_string(n[static_cast<size_t>(b)]) + "</title></rect>";
  }
  s += "<text x='10' y='98' font-size='10'>0 s</text><text x='300' y='98' font-size='10'>" +
       F("%.1f", max_s) + " s</text></svg>";
  return s;
}

}  // namespace

std::string IndexHtml(const Plan& plan, const ojson& summary) {
  std::string h =
      "<!DOCTYPE html><html><head><meta charset='utf-8'><title>aerowatch sweep</title><style>"
      "body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
      "td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}th{background:#eee}"
      "td:first-child{text-align:left}</style></head><body><h1>Sweep</h1>";
  h += "<p>" + std::to_string(plan.clips.size()) + " clips × " +
       std::to_string(plan.param_sets.size()) + " parameter sets; " +
       std::to_string(summary["failed"].size()) + " failed, " +
       std::to_string(summary["missing"].get<long long>()) + " missing tasks.</p>";
  const ojson& builds = summary["builds"];
  if (builds.size() > 1) {
    h += "<p><b>These results come from " + std::to_string(builds.size()) +
         " different builds</b> (a rerun keeps finished tasks whatever binary made them; remove "
         "DIR/results to redo them with one):";
    for (const auto& b : builds)
      h += " " + Esc(b["tool"].get<std::string>()) + " (" +
           std::to_string(b["results"].get<long long>()) + ")";
    h += ".</p>";
  } else if (builds.size() == 1) {
    h += "<p>Made by " + Esc(builds[0]["tool"].get<std::string>()) + ".</p>";
  }
  h += "<table><tr><th>parameter set</th><th>approaches</th><th>warned</th><th>median lead "
       "s</th><th>lead p10 s</th><th>first track s before CPA</th><th>false alerts / h</th>"
       "<th>flight h</th><th>MOTA</th><th>IDF1</th><th>lead distribution</th></tr>";
  double max_lead = 1;
  for (const auto& s : summary["param_sets"])
    for (const auto& l : s["leads_s"])
      if (l.is_number()) max_lead = std::max(max_lead, l.get<double>());
  for (const auto& s : summary["param_sets"]) {
    h += "<tr><td>" + Esc(s["name"].get<std::string>()) + "</td><td>" +
         std::to_string(s["approaches"].get<int>()) + "</td><td>" +
         std::to_string(s["approaches_warned"].get<int>()) + "</td><td>" +
         Cell(s["median_lead_s"], "%.2f") + "</td><td>" + Cell(s["lead_p10_s"], "%.2f") +
         "</td><td>" + Cell(s["first_track_s_before_cpa"], "%.2f") + "</td><td>" +
         Cell(s["false_alerts_per_hour"], "%.1f") + "</td><td>" + Cell(s["flight_hours"], "%.3f") +
         "</td><td>" + Cell(s["mota"], "%.3f") + "</td><td>" + Cell(s["idf1"], "%.3f") +
         "</td><td>" + LeadHistogram(s["leads_s"], max_lead) + "</td></tr>";
  }
  h += "</table>";

  // Pareto front: more median lead, fewer false alerts per hour.
  struct Pt {
    std::string name;
    double fa, lead;
  };
  std::vector<Pt> pts;
  for (const auto& s : summary["param_sets"])
    if (s["median_lead_s"].is_number())
      pts.push_back(
          {s["name"].get<std::string>(),
           s["false_alerts_per_hour"].is_number() ? s["false_alerts_per_hour"].get<double>() : 0.0,
           s["median_lead_s"].get<double>()});
  h += "<h2>Lead against false alerts</h2>";
  if (pts.empty()) {
    h += "<p>No parameter set warned of an approach.</p>";
  } else {
    double fa_max = 1, lead_max = 1;
    for (const Pt& p : pts) fa_max = std::max(fa_max, p.fa), lead_max = std::max(lead_max, p.lead);
    const double W = 480, H = 300, L = 50, B = 30;
    h += "<svg width='" + F("%.0f", W + L + 20) + "' height='" + F("%.0f", H + B + 20) +
         "' xmlns='http://www.w3.org/2000/svg'><rect x='" + F("%.0f", L) + "' y='10' width='" +
         F("%.0f", W) + "' height='" + F("%.0f", H) + "' fill='none' stroke='#888'/>";
    h += "<text x='" + F("%.0f", L) + "' y='" + F("%.0f", H + B + 15) +
         "' font-size='11'>false alerts per hour (0 .. " + F("%.1f", fa_max) +
         ")</text><text x='2' y='20' font-size='11'>lead " + F("%.1f", lead_max) + " s</text>";
    std::vector<std::pair<double, double>> fa_lead;
    for (const Pt& p : pts) fa_lead.push_back({p.fa, p.lead});
    const std::vector<bool> front = ParetoFront(fa_lead);
    for (size_t i = 0; i < pts.size(); ++i) {
      const Pt& p = pts[i];
      const bool dominated = !front[i];
      const double x = L + W * p.fa / fa_max, y = 10 + H - H * p.lead / lead_max;
      h += "<circle cx='" + F("%.1f", x) + "' cy='" + F("%.1f", y) + "' r='5' fill='" +
           (dominated ? "#bbb" : "#c33") + "'><title>" + Esc(p.name) + ": lead " +
           F("%.2f", p.lead) + " s, " + F("%.1f", p.fa) + " false alerts/h" +
           (dominated ? "" : " (Pareto front)") + "</title></circle><text x='" + F("%.1f", x + 7) +
           "' y='" + F("%.1f", y + 4) + "' font-size='10'>" + Esc(p.name) + "</text>";
    }
    h += "</svg><p>Red: the Pareto front (no other set has both a longer median lead and fewer "
         "false alerts per hour).</p>";
  }
  h += "</body></html>\n";
  return h;
}

std::vector<std::vector<json>> LoadResults(const Plan& plan) {
  std::vector<std::vector<json>> results(plan.clips.size(),
                                         std::vector<json>(plan.param_sets.size()));
  for (size_t c = 0; c < plan.clips.size(); ++c)
    for (size_t p = 0; p < plan.param_sets.size(); ++p) {
      const std::string path = plan.ResultPath(c, p);
      std::error_code ec;
      if (!fs::exists(path, ec)) continue;
      try {
        json j = json::parse(ReadFileText(path));
        if (j.value("params_hash", "") == plan.param_sets[p].hash) results[c][p] = std::move(j);
      } catch (const std::exception&) {
        // unreadable: counted as missing
      }
    }
  return results;
}

std::vector<bool> ParetoFront(const std::vector<std::pair<double, double>>& fa_per_h_lead_s) {
  std::vector<bool> front(fa_per_h_lead_s.size(), true);
  for (size_t i = 0; i < fa_per_h_lead_s.size(); ++i) {
    const auto [fa, lead] = fa_per_h_lead_s[i];
    for (const auto& [qfa, qlead] : fa_per_h_lead_s)
      if (qfa <= fa && qlead >= lead && (qfa < fa || qlead > lead)) front[i] = false;
  }
  return front;
}

std::string EncounterDescription(const ClipEntry& clip) {
  if (!clip.sampled || !fs::exists(clip.dir + "/encounter.json")) return "";
  try {
    const json e = json::parse(ReadFileText(clip.dir + "/encounter.json"));
    return e.value("geometry", "") + " " + e.value("target", "") + ", miss " +
           F("%.0f", e.value("miss_m", 0.0)) + " m";
  } catch (const std::exception&) {
    return "";
  }
}

ojson Collect(const std::string& dir) {
  const Plan plan = LoadPlan(dir);
  const std::vector<std::vector<json>> results = LoadResults(plan);
  ojson s = Summarize(plan, results);
  // Worst encounters per parameter set: threats not warned, then the shortest leads.
  std::string worst = "<h2>Worst encounters</h2>";
  for (size_t p = 0; p < plan.param_sets.size(); ++p) {
    std::vector<std::pair<double, std::string>> rows;
    for (size_t c = 0; c < plan.clips.size(); ++c) {
      const json& r = results[c][p];
      if (r.is_null() || r.value("status", "") != "ok") continue;
      for (const json& a : r["approaches"]) {
        const double lead =
            a["warned"].get<bool>() && a["lead_s"].is_number() ? a["lead_s"].get<double>() : -1e9;
        const std::string info = EncounterDescription(plan.clips[c]);
        const std::string rel = fs::relative(plan.clips[c].video, plan.dir).string();
        rows.push_back({lead, "<tr><td><a href='" + Esc(rel) + "'>" + Esc(plan.clips[c].key) +
                                  "</a></td><td>" + Esc(info) + "</td><td>" +
                                  (lead > -1e8 ? F("%.2f", lead) : std::string("not warned")) +
                                  "</td></tr>"});
      }
    }
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    worst += "<h3>" + Esc(plan.param_sets[p].name) +
             "</h3><table><tr><th>clip</th><th>encounter</th><th>lead s</th></tr>";
    for (size_t i = 0; i < rows.size() && i < 10; ++i) worst += rows[i].second;
    worst += "</table>";
  }
  WriteFileAtomic(dir + "/summary.json", s.dump(2) + "\n");
  std::string html = IndexHtml(plan, s);
  html.insert(html.rfind("</body>"), worst);
  WriteFileAtomic(dir + "/index.html", html);
  return s;
}

}  // namespace aw::sweep
