#include "core/eval/track_eval.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/track/assignment.hpp"

namespace aw {
namespace {

cv::Rect2d Grow(const cv::Rect2d& r, double min_area) {
  const double area = r.width * r.height;
  if (area >= min_area) return r;
  const double cx = r.x + r.width / 2, cy = r.y + r.height / 2;
  double w, h;
  if (r.width <= 0 || r.height <= 0) {
    w = h = std::sqrt(min_area);
  } else {
    const double s = std::sqrt(min_area / area);
    w = r.width * s;
    h = r.height * s;
  }
  return {cx - w / 2, cy - h / 2, w, h};
}

cv::Rect2d BoxOf(const MotRow& r) {
  return {r.x_px, r.y_px, r.w_px, r.h_px};
}

struct FrameRows {
  std::vector<const MotRow*> gt, ignored, tracks;
};

std::map<int, FrameRows> GroupByFrame(const std::vector<MotRow>& gt,
                                      const std::vector<MotRow>& tracks) {
  std::map<int, FrameRows> frames;
  for (const MotRow& r : gt)
    (r.conf != 0 ? frames[r.frame].gt : frames[r.frame].ignored).push_back(&r);
  for (const MotRow& r : tracks) frames[r.frame].tracks.push_back(&r);
  return frames;
}

bool MatchesAny(const MotRow& t, const std::vector<const MotRow*>& boxes, double thr) {
  for (const MotRow* g : boxes)
    if (ExtendedIoU(BoxOf(*g), BoxOf(t)) >= thr) return true;
  return false;
}

double NaN() {
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

double ExtendedIoU(const cv::Rect2d& a0, const cv::Rect2d& b0, double min_area_px2) {
  const cv::Rect2d a = Grow(a0, min_area_px2), b = Grow(b0, min_area_px2);
  const double ix = std::max(0.0, std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x));
  const double iy = std::max(0.0, std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y));
  const double inter = ix * iy;
  const double uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0 ? inter / uni : 0.0;
}

MotMetrics EvaluateMot(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                       double thr) {
  MotMetrics m;
  std::map<int, int> last_id;                            // gt id -> track id at its last match
  std::map<std::pair<int, int>, long long> pair_frames;  // (gt id, track id) -> frames matched
  std::set<int> gt_ids, track_ids;
  for (const auto& [frame, fr] : GroupByFrame(gt, tracks)) {
    (void)frame;
    m.gt_boxes += static_cast<long long>(fr.gt.size());
    CostMatrix cm;
    cm.rows = static_cast<int>(fr.gt.size());
    cm.cols = static_cast<int>(fr.tracks.size());
    cm.cost.assign(fr.gt.size() * fr.tracks.size(), kForbiddenCost);
    for (size_t i = 0; i < fr.gt.size(); ++i) {
      gt_ids.insert(fr.gt[i]->id);
      for (size_t j = 0; j < fr.tracks.size(); ++j) {
        const double iou = ExtendedIoU(BoxOf(*fr.gt[i]), BoxOf(*fr.tracks[j]));
        if (iou < thr) continue;
        ++pair_frames[{fr.gt[i]->id, fr.tracks[j]->id}];
        const auto it = last_id.find(fr.gt[i]->id);
        const bool same = it != last_id.end() && it->second == fr.tracks[j]->id;
        cm.at(static_cast<int>(i), static_cast<int>(j)) = 11.0 - (iou + (same ? 10.0 : 0.0));
      }
    }
    const std::vector<int> sol = SolveAssignment(cm);
    std::vector<char> track_used(fr.tracks.size(), 0);
    for (size_t i = 0; i < fr.gt.size(); ++i) {
      const int j = sol[i];
      if (j < 0) continue;
      track_used[static_cast<size_t>(j)] = 1;
      ++m.matches;
      const int gid = fr.gt[i]->id, tid = fr.tracks[static_cast<size_t>(j)]->id;
      const auto it = last_id.find(gid);
      if (it != last_id.end() && it->second != tid) ++m.id_switches;
      last_id[gid] = tid;
    }
    for (size_t j = 0; j < fr.tracks.size(); ++j) {
      if (track_used[j]) continue;
      if (MatchesAny(*fr.tracks[j], fr.ignored, thr)) continue;  // on an ignored object
      ++m.false_positives;
    }
    for (const MotRow* t : fr.tracks)
      if (!MatchesAny(*t, fr.ignored, thr) || MatchesAny(*t, fr.gt, thr)) {
        ++m.track_boxes;
        track_ids.insert(t->id);
      }
  }
  m.misses = m.gt_boxes - m.matches;
  m.mota = m.gt_boxes > 0
               ? 1.0 - static_cast<double>(m.misses + m.false_positives + m.id_switches) /
                           static_cast<double>(m.gt_boxes)
               : 0.0;
  // IDF1: global assignment of gt ids to track ids maximising matched frames.
  const std::vector<int> g(gt_ids.begin(), gt_ids.end()), t(track_ids.begin(), track_ids.end());
  CostMatrix cm;
  cm.rows = static_cast<int>(g.size());
  cm.cols = static_cast<int>(t.size());
  long long max_count = 0;
  for (const auto& [key, n] : pair_frames) max_count = std::max(max_count, n);
  // Every pair allowed with cost max - n (pairs that never match cost max): a min-cost
  // assignment of size min(G, T) then maximises the total matched frames.
  cm.cost.assign(g.size() * t.size(), static_cast<double>(max_count));
  for (size_t i = 0; i < g.size(); ++i)
    for (size_t j = 0; j < t.size(); ++j) {
      const auto it = pair_frames.find({g[i], t[j]});
      if (it != pair_frames.end())
        cm.at(static_cast<int>(i), static_cast<int>(j)) =
            static_cast<double>(max_count - it->second);
    }
  const std::vector<int> sol = SolveAssignment(cm);
  for (size_t i = 0; i < g.size(); ++i) {
    if (sol[i] < 0) continue;
    const auto it = pair_frames.find({g[i], t[static_cast<size_t>(sol[i])]});
    if (it != pair_frames.end()) m.idtp += it->second;
  }
  m.idfn = m.gt_boxes - m.idtp;
  m.idfp = m.track_boxes - m.idtp;
  const long long denom = m.gt_boxes + m.track_boxes;
  m.idf1 = denom > 0 ? 2.0 * static_cast<double>(m.idtp) / static_cast<double>(denom) : 0.0;
  return m;
}

std::vector<GtObject> ReadGtObjects(const std::string& path) {
  const std::string text = ReadFileText(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw Error(ExitCode::kInputError, path + ": not valid JSON (" + e.what() + ")");
  }
  const nlohmann::json& arr = j.is_array() ? j : j.value("objects", nlohmann::json::array());
  if (!arr.is_array()) throw Error(ExitCode::kInputError, path + ": \"objects\" is not a list");
  std::vector<GtObject> out;
  try {
    for (const auto& o : arr) {
      GtObject g;
      g.id = o.at("id").get<int>();
      g.cls = o.value("class", 0);
      g.approaching = o.value("approaching", false);
      const nlohmann::json& ca = o.contains("closest_approach") ? o.at("closest_approach") : o;
      g.closest_time_s = ca.at("time_s").is_number() ? ca.at("time_s").get<double>() : NaN();
      g.closest_range_m = ca.at("range_m").is_number() ? ca.at("range_m").get<double>() : NaN();
      out.push_back(g);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(ExitCode::kInputError, path + ": bad object entry (" + e.what() + ")");
  }
  return out;
}

GtFrames ReadGtFrames(const std::string& path) {
  const CsvTable t = ParseCsvTable(ReadFileText(path), path);
  const int fc = t.Column("frame"), tc = t.Column("time_s");
  if (fc < 0 || tc < 0)
    throw Error(ExitCode::kInputError, path + ": needs frame and time_s columns");
  GtFrames g;
  std::map<int, int> range_col, tca_col;
  for (size_t c = 0; c < t.header.size(); ++c) {
    const std::string& h = t.header[c];
    auto id_after = [&](const std::string& prefix) -> int {
      if (h.rfind(prefix, 0) != 0) return -1;
      try {
        return std::stoi(h.substr(prefix.size()));
      } catch (...) {
        return -1;
      }
    };
    if (const int id = id_after("range_m_"); id >= 0) range_col[id] = static_cast<int>(c);
    if (const int id = id_after("tca_s_"); id >= 0) tca_col[id] = static_cast<int>(c);
  }
  for (const auto& row : t.rows) {
    g.frame.push_back(static_cast<int>(std::lround(row[static_cast<size_t>(fc)])));
    g.time_s.push_back(row[static_cast<size_t>(tc)]);
    for (const auto& [id, c] : range_col) g.range_m[id].push_back(row[static_cast<size_t>(c)]);
    for (const auto& [id, c] : tca_col) g.tca_s[id].push_back(row[static_cast<size_t>(c)]);
  }
  return g;
}

std::string FormatEventsJson(const EventsFile& e) {
  nlohmann::ordered_json j;
  j["video"] = e.video;
  j["fps"] = e.fps;
  j["frames"] = e.frames;
  nlohmann::ordered_json w = nlohmann::ordered_json::array();
  for (const WarningEvent& ev : e.warnings) {
    nlohmann::ordered_json o;
    o["track_id"] = ev.track_id;
    o["frame"] = ev.frame;
    o["time_s"] = std::round(ev.time_s * 1e4) / 1e4;
    o["probability"] = std::round(ev.probability * 1e4) / 1e4;
    o["box"] = {std::round(ev.box_px.x * 100) / 100, std::round(ev.box_px.y * 100) / 100,
                std::round(ev.box_px.width * 100) / 100, std::round(ev.box_px.height * 100) / 100};
    if (std::isfinite(ev.ttc_s))
      o["ttc_s"] = std::round(ev.ttc_s * 1e3) / 1e3;
    else
      o["ttc_s"] = nullptr;
    w.push_back(o);
  }
  j["warnings"] = w;
  return j.dump(2) + "\n";
}

EventsFile ReadEventsJson(const std::string& path) {
  const std::string text = ReadFileText(path);
  EventsFile e;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    e.video = j.value("video", "");
    e.fps = j.value("fps", 0.0);
    e.frames = j.value("frames", 0);
    for (const auto& o : j.at("warnings")) {
      WarningEvent w;
      w.track_id = o.at("track_id").get<int>();
      w.frame = o.at("frame").get<int>();
      w.time_s = o.at("time_s").get<double>();
      w.probability = o.value("probability", 0.0);
      const auto& b = o.at("box");
      w.box_px = {b.at(0).get<double>(), b.at(1).get<double>(), b.at(2).get<double>(),
                  b.at(3).get<double>()};
      w.ttc_s =
          o.contains("ttc_s") && o.at("ttc_s").is_number() ? o.at("ttc_s").get<double>() : NaN();
      e.warnings.push_back(w);
    }
  } catch (const std::exception& ex) {
    throw Error(ExitCode::kInputError, path + ": not a valid events file (" + ex.what() + ")");
  }
  return e;
}

namespace {

// The gt object a warned track is on in the most frames of `tracks` (EvaluateEvents' rule), -1
// when it is on none.
int WarnedObject(const WarningEvent& w,
                 const std::map<int, std::vector<const MotRow*>>& gt_by_frame,
                 const std::vector<MotRow>& tracks) {
  std::map<int, int> overlap;  // gt id -> frames
  for (const MotRow& t : tracks) {
    if (t.id != w.track_id) continue;
    const auto it = gt_by_frame.find(t.frame);
    if (it == gt_by_frame.end()) continue;
    double best = 0;
    int best_id = -1;
    for (const MotRow* g : it->second) {
      const double iou = ExtendedIoU(BoxOf(*g), BoxOf(t));
      if (iou >= kMatchIoU && iou > best) {
        best = iou;
        best_id = g->id;
      }
    }
    if (best_id < 0) {  // a piece of an object: the smallest gt box that holds the track box
      const cv::Rect2d tb = BoxOf(t);
      double smallest = 0;
      for (const MotRow* g : it->second) {
        const cv::Rect2d gb = BoxOf(*g);
        if (tb.area() > 0 && (gb & tb).area() >= kPieceInsideFraction * tb.area() &&
            (best_id < 0 || gb.area() < smallest)) {
          smallest = gb.area();
          best_id = g->id;
        }
      }
    }
    if (best_id >= 0) ++overlap[best_id];
  }
  int gid = -1, most = 0;
  for (const auto& [id, n] : overlap)
    if (n > most) {
      most = n;
      gid = id;
    }
  return gid;
}

std::map<int, std::vector<const MotRow*>> GtByFrame(const std::vector<MotRow>& gt) {
  std::map<int, std::vector<const MotRow*>> by_frame;
  for (const MotRow& r : gt) by_frame[r.frame].push_back(&r);
  return by_frame;
}

}  // namespace

EventMetrics EvaluateEvents(const std::vector<GtObject>& objects, const GtFrames& frames,
                            const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                            const EventsFile& events) {
  EventMetrics m;
  const std::map<int, std::vector<const MotRow*>> gt_by_frame = GtByFrame(gt);
  std::map<int, size_t> index_of;
  for (const GtObject& o : objects) {
    index_of[o.id] = m.objects.size();
    ObjectEventResult r;
    r.gt_id = o.id;
    r.cls = o.cls;
    r.approaching = o.approaching;
    r.time_to_closest_at_warning_s = NaN();
    r.range_at_warning_m = NaN();
    m.objects.push_back(r);
    if (o.approaching) ++m.approaching;
  }
  for (const WarningEvent& w : events.warnings) {
    const int gid = WarnedObject(w, gt_by_frame, tracks);
    const auto oi = index_of.find(gid);
    if (gid < 0 || oi == index_of.end() || !objects[oi->second].approaching) {
      ++m.false_warnings;
      continue;
    }
    ObjectEventResult& r = m.objects[oi->second];
    if (r.warned && r.first_warning_frame <= w.frame) continue;
    r.warned = true;
    r.first_warning_frame = w.frame;
    r.time_to_closest_at_warning_s = objects[oi->second].closest_time_s - w.time_s;
    const auto rr = frames.range_m.find(gid);
    r.range_at_warning_m = NaN();
    if (rr != frames.range_m.end())
      for (size_t i = 0; i < frames.frame.size(); ++i)
        if (frames.frame[i] == w.frame) r.range_at_warning_m = rr->second[i];
  }
  for (const ObjectEventResult& r : m.objects)
    if (r.approaching && r.warned) ++m.approaching_warned;
  double duration_s = 0;
  if (!frames.time_s.empty()) {
    const double dt = frames.time_s.size() > 1 ? (frames.time_s.back() - frames.time_s.front()) /
                                                     static_cast<double>(frames.time_s.size() - 1)
                                               : 0.0;
    duration_s = frames.time_s.back() - frames.time_s.front() + dt;
  } else if (events.fps > 0) {
    duration_s = events.frames / events.fps;
  }
  m.duration_min = duration_s / 60.0;
  m.false_warnings_per_min = m.duration_min > 0 ? m.false_warnings / m.duration_min : 0.0;
  return m;
}

void CountWarningsOnObjects(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                            const EventsFile& events, RealClipMetrics* m) {
  const std::map<int, std::vector<const MotRow*>> gt_by_frame = GtByFrame(gt);
  m->warnings_on_objects = m->warnings_on_clutter = 0;
  m->warning_gt_ids.clear();
  for (const WarningEvent& w : events.warnings) {
    const int gid = WarnedObject(w, gt_by_frame, tracks);
    m->warning_gt_ids.push_back(gid);
    ++(gid >= 0 ? m->warnings_on_objects : m->warnings_on_clutter);
  }
}

RealClipMetrics EvaluateRealClip(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                                 long long frames, double thr) {
  RealClipMetrics m;
  m.frames = frames;
  std::map<int, std::set<int>> ids;
  for (const auto& [frame, fr] : GroupByFrame(gt, tracks)) {
    (void)frame;
    for (const MotRow* g : fr.gt) {
      ++m.gt_frames;
      double best = 0;
      int best_id = -1;
      for (const MotRow* t : fr.tracks) {
        const double iou = ExtendedIoU(BoxOf(*g), BoxOf(*t));
        if (iou >= thr && iou > best) {
          best = iou;
          best_id = t->id;
        }
      }
      if (best_id >= 0) {
        ++m.recalled;
        ids[g->id].insert(best_id);
      }
    }
    for (const MotRow* t : fr.tracks)
      if (!MatchesAny(*t, fr.gt, thr) && !MatchesAny(*t, fr.ignored, thr)) ++m.false_boxes;
  }
  m.recall =
      m.gt_frames > 0 ? static_cast<double>(m.recalled) / static_cast<double>(m.gt_frames) : 0;
  if (frames <= 0 && !gt.empty()) m.frames = gt.back().frame;
  m.false_boxes_per_frame =
      m.frames > 0 ? static_cast<double>(m.false_boxes) / static_cast<double>(m.frames) : 0;
  double sum = 0;
  for (const auto& [id, s] : ids) sum += static_cast<double>(s.size());
  m.ids_per_object = ids.empty() ? 0.0 : sum / static_cast<double>(ids.size());
  return m;
}

}  // namespace aw

namespace aw {

RunEvaluation EvaluateRunDirs(const std::string& gt_dir, const std::string& run_dir) {
  namespace fs = std::filesystem;
  RunEvaluation e;
  const std::vector<MotRow> gt = ReadMotCsv(gt_dir + "/gt.csv");
  const std::vector<MotRow> tracks = ReadMotCsv(run_dir + "/tracks.csv");
  const EventsFile events = ReadEventsJson(run_dir + "/events.json");
  e.mot = EvaluateMot(gt, tracks);
  e.real = EvaluateRealClip(gt, tracks, events.frames);
  CountWarningsOnObjects(gt, tracks, events, &e.real);
  if (fs::exists(gt_dir + "/gt_objects.json")) {
    e.has_events = true;
    const std::vector<GtObject> objects = ReadGtObjects(gt_dir + "/gt_objects.json");
    GtFrames frames;
    if (fs::exists(gt_dir + "/gt_frames.csv")) frames = ReadGtFrames(gt_dir + "/gt_frames.csv");
    e.events = EvaluateEvents(objects, frames, gt, tracks, events);
  }
  return e;
}

std::string RunEvaluationJson(const RunEvaluation& e) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::ordered_json j;
  j["mota"] = num(e.mot.mota);
  j["idf1"] = num(e.mot.idf1);
  j["id_switches"] = e.mot.id_switches;
  j["matches"] = e.mot.matches;
  j["misses"] = e.mot.misses;
  j["false_positives"] = e.mot.false_positives;
  j["gt_boxes"] = e.mot.gt_boxes;
  j["track_boxes"] = e.mot.track_boxes;
  j["recall"] = num(e.real.recall);
  j["false_boxes_per_frame"] = num(e.real.false_boxes_per_frame);
  j["ids_per_object"] = num(e.real.ids_per_object);
  j["warnings_on_objects"] = e.real.warnings_on_objects;
  j["warnings_on_clutter"] = e.real.warnings_on_clutter;
  if (e.has_events) {
    nlohmann::ordered_json ev;
    ev["approaching"] = e.events.approaching;
    ev["approaching_warned"] = e.events.approaching_warned;
    ev["false_warnings"] = e.events.false_warnings;
    ev["false_warnings_per_min"] = num(e.events.false_warnings_per_min);
    ev["duration_min"] = num(e.events.duration_min);
    nlohmann::ordered_json objs = nlohmann::ordered_json::array();
    for (const ObjectEventResult& o : e.events.objects) {
      nlohmann::ordered_json oj;
      oj["id"] = o.gt_id;
      oj["class"] = o.cls;
      oj["approaching"] = o.approaching;
      oj["warned"] = o.warned;
      oj["first_warning_frame"] =
          o.warned ? nlohmann::json(o.first_warning_frame) : nlohmann::json();
      oj["time_to_closest_at_warning_s"] = num(o.time_to_closest_at_warning_s);
      oj["range_at_warning_m"] = num(o.range_at_warning_m);
      objs.push_back(oj);
    }
    ev["objects"] = objs;
    j["events"] = ev;
  }
  return j.dump(2) + "\n";
}

}  // namespace aw
