#include "core/eval/warning_replay.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/pipeline/detect_io.hpp"

namespace aw {

namespace {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double ParseNumber(const std::string& s, const std::string& where) {
  if (s.empty()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0')
    throw Error(ExitCode::kInputError, where + ": not a number: '" + s + "'");
  return v;
}

}  // namespace

std::vector<TrackLogRow> ReadTrackLog(const std::string& path) {
  const std::string text = ReadFileText(path);
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw Error(ExitCode::kInputError, path + ": empty file");
  const std::vector<std::string> header = SplitCsvLine(line);
  auto col = [&](const char* name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw Error(ExitCode::kInputError, path + ": no column '" + name + "'");
  };
  const size_t cf = col("frame"), cid = col("id"), cdet = col("detected"), cx = col("x"),
               cy = col("y"), cw = col("w"), ch = col("h"), cp = col("probability"),
               cwarn = col("warning");
  std::vector<TrackLogRow> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> c = SplitCsvLine(line);
    const std::string where = path + ":" + std::to_string(line_no);
    if (c.size() < header.size() - 1)
      throw Error(ExitCode::kInputError, where + ": " + std::to_string(c.size()) +
                                             " fields, the header has " +
                                             std::to_string(header.size()));
    TrackLogRow r;
    const double frame = ParseNumber(c[cf], where), id = ParseNumber(c[cid], where);
    if (!(frame >= 1) || !std::isfinite(id))
      throw Error(ExitCode::kInputError, where + ": bad frame or id");
    r.frame = static_cast<int>(frame);
    r.id = static_cast<int>(id);
    r.detected = ParseNumber(c[cdet], where) == 1;
    r.box_px = cv::Rect2d(ParseNumber(c[cx], where), ParseNumber(c[cy], where),
                          ParseNumber(c[cw], where), ParseNumber(c[ch], where));
    r.probability = ParseNumber(c[cp], where);
    r.warning = ParseNumber(c[cwarn], where) == 1;
    rows.push_back(r);
  }
  return rows;
}

std::vector<ReplayFrame> ReadReplayFrames(const std::string& path) {
  const CsvTable t = ParseCsvTable(ReadFileText(path), path);
  auto need = [&](const char* name) {
    const int c = t.Column(name);
    if (c < 0) throw Error(ExitCode::kInputError, path + ": no column '" + name + "'");
    return static_cast<size_t>(c);
  };
  const size_t cf = need("frame"), ct = need("time_s"), cok = need("homography_ok"),
               ch = need("h00");
  if (ch + 9 > t.header.size())
    throw Error(ExitCode::kInputError, path + ": h00..h22 are not nine columns");
  std::vector<ReplayFrame> frames;
  for (const auto& r : t.rows) {
    ReplayFrame f;
    f.frame = static_cast<int>(r[cf]);
    f.time_s = r[ct];
    if (r[cok] == 1) {
      cv::Matx33d h;
      for (size_t i = 0; i < 9; ++i) h.val[i] = r[ch + i];
      bool finite = true;
      for (double v : h.val) finite = finite && std::isfinite(v);
      if (finite) f.curr_from_prev = h;
    }
    frames.push_back(f);
  }
  return frames;
}

CollisionReplay ReplayCollisionDecision(const std::vector<ReplayFrame>& frames,
                                        const std::vector<TrackLogRow>& log,
                                        const std::set<std::pair<int, int>>& shown,
                                        const CollisionParams& params, cv::Size frame_px,
                                        double fps) {
  const cv::Matx33d k = IntrinsicsFromFov(frame_px, params.hfov_deg);
  // The camera's orientation at every frame (by 1-based frame number).
  std::map<int, cv::Matx33d> ref_from_cam;
  std::map<int, double> time_s;
  std::map<int, cv::Matx33d> curr_from_prev;
  CameraOrientation orient;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0) orient.Advance(frames[i].curr_from_prev, k, frame_px);
    ref_from_cam[frames[i].frame] = orient.ref_from_cam();
    time_s[frames[i].frame] = frames[i].time_s;
    curr_from_prev[frames[i].frame] = frames[i].curr_from_prev;
  }
  struct TrackState {
    CollisionFilter filter;
    double last_time_s = 0;
    bool warned = false;
  };
  std::map<int, TrackState> tracks;
  CollisionReplay out;
  out.events.fps = fps;
  out.events.frames = static_cast<int>(frames.size());
  for (const TrackLogRow& r : log) {
    const auto rt = ref_from_cam.find(r.frame);
    if (rt == ref_from_cam.end())
      throw Error(ExitCode::kInputError,
                  "track_log.csv: frame " + std::to_string(r.frame) + " is not in frames.csv");
    const double t = time_s.at(r.frame);
    auto it = tracks.find(r.id);
    if (it == tracks.end())
      it = tracks.emplace(r.id, TrackState{CollisionFilter(params, k, frame_px), t, false}).first;
    TrackState& ts = it->second;
    ts.filter.Predict(t - ts.last_time_s);
    ts.last_time_s = t;
    if (r.detected) ts.filter.Update(r.box_px, rt->second, curr_from_prev.at(r.frame));
    CollisionLogRow row;
    row.frame = r.frame;
    row.id = r.id;
    row.shown = shown.count({r.frame, r.id}) > 0;
    row.estimate = ts.filter.Estimate();
    row.warns = CollisionWarns(row.estimate, r.probability, params, &row.p_warn) && row.shown;
    if (row.warns && !ts.warned) {
      ts.warned = true;
      WarningEvent w;
      w.track_id = r.id;
      w.frame = r.frame;
      w.time_s = t;
      w.probability = r.probability;
      w.box_px = r.box_px;
      w.ttc_s = row.estimate.ttc_s;
      out.events.warnings.push_back(w);
    }
    out.rows.push_back(row);
  }
  return out;
}

std::string FormatCollisionLog(const std::vector<CollisionLogRow>& rows) {
  auto num = [](double v) {
    if (!std::isfinite(v)) return std::string();
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return std::string(b);
  };
  std::string out =
      "frame,id,shown,measurements,ttc_s,ttc_sigma_s,miss_sizes,miss_sigma_sizes,range_sizes,"
      "p_collision,p_warn,warns\n";
  for (const CollisionLogRow& r : rows) {
    const CollisionEstimate& e = r.estimate;
    out += std::to_string(r.frame) + "," + std::to_string(r.id) + "," + (r.shown ? "1" : "0") +
           "," + std::to_string(e.measurements) + "," + num(e.ttc_s) + "," + num(e.ttc_sigma_s) +
           "," + num(e.miss_sizes) + "," + num(e.miss_sigma_sizes) + "," + num(e.range_sizes) +
           "," + num(e.p_collision) + "," + num(r.p_warn) + "," + (r.warns ? "1" : "0") + "\n";
  }
  return out;
}

}  // namespace aw
