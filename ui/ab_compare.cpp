#include "ui/ab_compare.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <tuple>

namespace aw::ui {
namespace {

std::map<int, TrackSpan> Spans(const std::vector<MotRow>& rows, const EventsFile& events) {
  std::map<int, TrackSpan> spans;
  for (const MotRow& r : rows) {
    TrackSpan& s = spans[r.id];
    if (s.rows == 0) {
      s.id = r.id;
      s.first_frame = s.last_frame = r.frame;
    }
    s.first_frame = std::min(s.first_frame, r.frame);
    s.last_frame = std::max(s.last_frame, r.frame);
    ++s.rows;
  }
  for (const WarningEvent& w : events.warnings) {
    auto it = spans.find(w.track_id);
    if (it == spans.end()) continue;  // a warning always belongs to a listed track
    if (it->second.warning_frame == 0 || w.frame < it->second.warning_frame)
      it->second.warning_frame = w.frame;
  }
  return spans;
}

double Iou(const MotRow& a, const MotRow& b) {
  const double x0 = std::max(a.x_px, b.x_px), y0 = std::max(a.y_px, b.y_px);
  const double x1 = std::min(a.x_px + a.w_px, b.x_px + b.w_px);
  const double y1 = std::min(a.y_px + a.h_px, b.y_px + b.h_px);
  const double inter = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0);
  const double uni = a.w_px * a.h_px + b.w_px * b.h_px - inter;
  return uni > 0 ? inter / uni : 0;
}

std::string Frames(const TrackSpan& s) {
  return std::to_string(s.first_frame) + "-" + std::to_string(s.last_frame);
}
std::string Warning(const TrackSpan& s) {
  return s.warning_frame > 0 ? std::to_string(s.warning_frame) : "none";
}

}  // namespace

TrackDiff CompareTrackRuns(const std::vector<MotRow>& a_rows, const EventsFile& a_events,
                           const std::vector<MotRow>& b_rows, const EventsFile& b_events) {
  const std::map<int, TrackSpan> a = Spans(a_rows, a_events), b = Spans(b_rows, b_events);
  std::map<int, std::vector<const MotRow*>> b_by_frame;
  for (const MotRow& r : b_rows) b_by_frame[r.frame].push_back(&r);
  std::map<std::pair<int, int>, int> overlap;  // (A id, B id) -> frames with IoU >= 0.5
  for (const MotRow& ra : a_rows) {
    const auto it = b_by_frame.find(ra.frame);
    if (it == b_by_frame.end()) continue;
    for (const MotRow* rb : it->second)
      if (Iou(ra, *rb) >= 0.5) ++overlap[{ra.id, rb->id}];
  }
  std::vector<std::tuple<int, int, int>> pairs;  // (-frames, A id, B id)
  for (const auto& [ids, n] : overlap) pairs.emplace_back(-n, ids.first, ids.second);
  std::sort(pairs.begin(), pairs.end());
  std::map<int, int> a_to_b, b_to_a;
  TrackDiff d;
  for (const auto& [neg, ia, ib] : pairs) {
    if (a_to_b.count(ia) || b_to_a.count(ib)) continue;
    a_to_b[ia] = ib;
    b_to_a[ib] = ia;
    d.matched.push_back({a.at(ia), b.at(ib), -neg});
  }
  std::sort(d.matched.begin(), d.matched.end(),
            [](const TrackMatch& x, const TrackMatch& y) { return x.a.id < y.a.id; });
  for (const auto& [id, s] : a) {
    const auto m = a_to_b.find(id);
    if (m == a_to_b.end()) d.lost.push_back(s);
    if (s.warning_frame > 0 && (m == a_to_b.end() || b.at(m->second).warning_frame == 0))
      d.warnings_lost.push_back(s);
  }
  for (const auto& [id, s] : b) {
    const auto m = b_to_a.find(id);
    if (m == b_to_a.end()) d.gained.push_back(s);
    if (s.warning_frame > 0 && (m == b_to_a.end() || a.at(m->second).warning_frame == 0))
      d.warnings_gained.push_back(s);
  }
  return d;
}

std::string FormatTrackDiff(const TrackDiff& d) {
  std::string out;
  for (const TrackSpan& s : d.lost)
    out += "lost A" + std::to_string(s.id) + " frames " + Frames(s) + "\n";
  for (const TrackSpan& s : d.gained)
    out += "gained B" + std::to_string(s.id) + " frames " + Frames(s) + "\n";
  for (const TrackSpan& s : d.warnings_lost)
    out += "warning lost A" + std::to_string(s.id) + " at frame " + Warning(s) + "\n";
  for (const TrackSpan& s : d.warnings_gained)
    out += "warning gained B" + std::to_string(s.id) + " at frame " + Warning(s) + "\n";
  for (const TrackMatch& m : d.matched)
    out += "matched A" + std::to_string(m.a.id) + " B" + std::to_string(m.b.id) + " frames " +
           Frames(m.a) + " -> " + Frames(m.b) + ", warning " + Warning(m.a) + " -> " +
           Warning(m.b) + "\n";
  return out;
}

}  // namespace aw::ui
