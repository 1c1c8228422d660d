// `aerowatch eval-warning --run DIR --gt DIR`: replays the collision decision
// (core/warning/collision.hpp) over the tracks of a `track --log` run and scores it beside the
// run's own warnings (its events.json) with the same rule (EvaluateEvents): approaching objects
// warned, lead before closest approach, false warnings.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/track_eval.hpp"
#include "core/eval/warning_replay.hpp"
#include "core/io/mot_io.hpp"
#include "core/pipeline/detect_io.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string run;
  std::string gt;
  std::string frame_size;
  std::vector<std::string> overrides;
  std::string json;
  std::string estimates;
};

aw::CollisionParams ResolveCollisionParams(const std::vector<std::string>& overrides) {
  aw::CollisionParams p;
  const std::string prefix = std::string(aw::CollisionParams::kStage) + ".";
  for (const std::string& o : overrides) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || o.compare(0, prefix.size(), prefix) != 0)
      throw aw::Error(aw::ExitCode::kBadParams,
                      "--set " + o + ": expected " + prefix + "FIELD=VALUE");
    const std::string key = o.substr(prefix.size(), eq - prefix.size());
    const std::string value = o.substr(eq + 1);
    bool found = false;
    for (const auto& f : aw::CollisionParams::Fields()) {
      if (f.key != key) continue;
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0')
        throw aw::Error(aw::ExitCode::kBadParams, "--set " + o + ": not a number");
      f.set(p, v);
      found = true;
    }
    if (!found)
      throw aw::Error(aw::ExitCode::kBadParams, "--set " + o + ": no parameter " + prefix + key);
  }
  std::vector<std::string> errors;
  if (!p.Check(&errors)) throw aw::Error(aw::ExitCode::kBadParams, errors.front());
  return p;
}

cv::Size ResolveFrameSize(const Opts& o) {
  namespace fs = std::filesystem;
  if (!o.frame_size.empty()) {
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(o.frame_size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
      throw aw::Error(aw::ExitCode::kUsage,
                      "--frame-size " + o.frame_size + ": expected WIDTHxHEIGHT in px");
    return {w, h};
  }
  for (const std::string& dir : {o.run, o.gt}) {
    const std::string path = dir + "/run.json";
    if (!fs::exists(path)) continue;
    const cv::Size s = aw::ReadRunJsonFrameSize(path);
    if (s.width > 0) return s;
  }
  throw aw::Error(aw::ExitCode::kInputError,
                  "no frame size: neither --run nor --gt holds a run.json naming it; give "
                  "--frame-size WIDTHxHEIGHT");
}

nlohmann::ordered_json MetricsJson(const aw::EventMetrics& m) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::ordered_json j;
  j["approaching"] = m.approaching;
  j["approaching_warned"] = m.approaching_warned;
  j["false_warnings"] = m.false_warnings;
  j["duration_min"] = num(m.duration_min);
  nlohmann::ordered_json objs = nlohmann::ordered_json::array();
  for (const aw::ObjectEventResult& r : m.objects) {
    nlohmann::ordered_json oj;
    oj["id"] = r.gt_id;
    oj["approaching"] = r.approaching;
    oj["warned"] = r.warned;
    oj["first_warning_frame"] = r.warned ? nlohmann::json(r.first_warning_frame) : nlohmann::json();
    oj["lead_s"] = num(r.time_to_closest_at_warning_s);
    objs.push_back(oj);
  }
  j["objects"] = objs;
  return j;
}

void PrintRow(const char* name, const aw::EventMetrics& m) {
  std::string leads;
  for (const aw::ObjectEventResult& r : m.objects) {
    if (!r.approaching) continue;
    char b[48];
    if (r.warned)
      std::snprintf(b, sizeof b, "%s%.2f", leads.empty() ? "" : " ",
                    r.time_to_closest_at_warning_s);
    else
      std::snprintf(b, sizeof b, "%s-", leads.empty() ? "" : " ");
    leads += b;
  }
  std::printf("%-10s %3d/%-3d  %-24s %d\n", name, m.approaching_warned, m.approaching,
              leads.empty() ? "(none approaching)" : leads.c_str(), m.false_warnings);
}

int Run(const Opts& o) {
  namespace fs = std::filesystem;
  const aw::CollisionParams params = ResolveCollisionParams(o.overrides);
  for (const char* f : {"track_log.csv", "tracks.csv", "events.json", "frames.csv"})
    if (!fs::exists(o.run + "/" + f))
      throw aw::Error(aw::ExitCode::kInputError,
                      o.run + ": no " + f + " (give the folder of `aerowatch track --log`)");
  for (const char* f : {"gt.csv", "gt_objects.json"})
    if (!fs::exists(o.gt + "/" + f)) throw aw::Error(aw::ExitCode::kInputError, o.gt + ": no " + f);
  const cv::Size frame_px = ResolveFrameSize(o);

  const std::vector<aw::MotRow> gt = aw::ReadMotCsv(o.gt + "/gt.csv");
  const std::vector<aw::MotRow> tracks = aw::ReadMotCsv(o.run + "/tracks.csv");
  const aw::EventsFile today = aw::ReadEventsJson(o.run + "/events.json");
  const std::vector<aw::GtObject> objects = aw::ReadGtObjects(o.gt + "/gt_objects.json");
  aw::GtFrames gt_frames;
  if (fs::exists(o.gt + "/gt_frames.csv")) gt_frames = aw::ReadGtFrames(o.gt + "/gt_frames.csv");
  const std::vector<aw::ReplayFrame> frames = aw::ReadReplayFrames(o.run + "/frames.csv");
  const std::vector<aw::TrackLogRow> log = aw::ReadTrackLog(o.run + "/track_log.csv");
  std::set<std::pair<int, int>> shown;
  for (const aw::MotRow& r : tracks) shown.insert({r.frame, r.id});

  const aw::CollisionReplay replay =
      aw::ReplayCollisionDecision(frames, log, shown, params, frame_px, today.fps);
  const aw::EventMetrics m_today = aw::EvaluateEvents(objects, gt_frames, gt, tracks, today);
  const aw::EventMetrics m_new = aw::EvaluateEvents(objects, gt_frames, gt, tracks, replay.events);

  std::printf("decision   warned   lead before closest (s)  false warnings\n");
  PrintRow("today", m_today);
  PrintRow("collision", m_new);
  std::printf("(collision: p* %.2f, horizon %.1f s, miss bound %.1f sizes, fov %.1f deg)\n",
              params.p_star, params.alert_horizon_s, params.max_miss_sizes, params.hfov_deg);
  if (!o.json.empty()) {
    nlohmann::ordered_json j;
    nlohmann::ordered_json pj;
    for (const auto& f : aw::CollisionParams::Fields()) pj[std::string(f.key)] = f.get(params);
    j["params"] = pj;
    j["today"] = MetricsJson(m_today);
    j["collision"] = MetricsJson(m_new);
    aw::WriteFileAtomic(o.json, j.dump(2) + "\n");
  }
  if (!o.estimates.empty()) aw::WriteFileAtomic(o.estimates, aw::FormatCollisionLog(replay.rows));
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(52, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "eval-warning",
      "replay the collision decision over a `track --log` run and score it beside the run's own "
      "warnings");
  sub->add_option("--run", opts->run,
                  "output folder of `aerowatch track --log` (track_log.csv, tracks.csv, "
                  "events.json, frames.csv)")
      ->required();
  sub->add_option("--gt", opts->gt, "ground-truth folder (gt.csv, gt_objects.json [gt_frames.csv])")
      ->required();
  sub->add_option("--frame-size", opts->frame_size,
                  "frame size WIDTHxHEIGHT (px; default: run.json in --run or --gt)");
  sub->add_option("--set", opts->overrides, "collision.FIELD=VALUE (repeatable)");
  sub->add_option("--json", opts->json, "also write both decisions' metrics as JSON here");
  sub->add_option("--estimates", opts->estimates,
                  "also write every track row's τ, miss, their stds and probabilities as CSV here");
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
