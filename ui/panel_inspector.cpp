// Stage inspector: what each stage did on the shown frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/eval/detect_eval.hpp"
#include "core/track/tracker.hpp"
#include "ui/panels.hpp"

namespace aw::ui {

namespace {
void Section(const char* title) {
  ImGui::Spacing();
  ImGui::TextColored(ImVec4(0.55f, 0.75f, 1.0f, 1), "%s", title);
  ImGui::Separator();
}

// The statistics of the track-before-detect candidates that held track `id`, over the whole-clip
// pass: how many frames, their range, and the series in frame order.
void DrawTbdHistory(const ViewInput& in, int id) {
  if (!in.state->params.tbd.enabled || in.history == nullptr) return;
  const auto& tracks = in.history->tracks;
  const auto it =
      std::find_if(tracks.begin(), tracks.end(), [&](const TrackSummary& t) { return t.id == id; });
  if (it == tracks.end()) return;
  const auto& series = it->tbd_statistic;
  if (series.empty()) {
    ImGui::TextDisabled("no track-before-detect candidate has held this track%s",
                        in.history_stale ? " (pass not finished)" : "");
    return;
  }
  std::vector<float> values;
  values.reserve(series.size());
  float lo = series.front().second, hi = lo;
  for (const auto& [frame, s] : series) {
    values.push_back(s);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  ImGui::TextWrapped(
      "track-before-detect candidates held it on %zu frames (%d-%d), statistic %.1f-%.1f:",
      series.size(), series.front().first + 1, series.back().first + 1, static_cast<double>(lo),
      static_cast<double>(hi));
  ImGui::PlotLines("##tbdhistory", values.data(), static_cast<int>(values.size()), 0, nullptr, 0.0f,
                   std::max(hi, static_cast<float>(in.state->params.tbd.threshold)) * 1.1f,
                   ImVec2(-1, 48));
}

}  // namespace

std::string TruthSummary(const TruthObject& t, const std::vector<Detection>& detections) {
  const MotRow& g = t.box;
  const cv::Rect2d box(g.x_px, g.y_px, g.w_px, g.h_px);
  double best = 0;
  for (const Detection& d : detections) best = std::max(best, ExtendedIou(box, d.bbox_px));
  const auto fmt = [](const char* f, double v) {
    char b[48];
    std::snprintf(b, sizeof b, f, v);
    return std::string(b);
  };
  std::string s = "gt " + std::to_string(g.id) + fmt("  %.0f", g.w_px) + fmt("x%.0f px", g.h_px);
  if (std::isfinite(t.contrast_gl)) s += fmt("  contrast %.1f gl", t.contrast_gl);
  if (std::isfinite(t.ground_share)) s += fmt("  textured ground %.0f %%", 100 * t.ground_share);
  if (best >= DetectEvalOptions{}.match_iou)
    s += fmt("  found (IoU %.2f)", best);
  else if (best > 0)
    s += fmt("  missed (best IoU %.2f)", best);
  else
    s += "  missed";
  if (g.conf == 0) s += " (not scored)";
  return s;
}

std::string FlowSummary(const FeatureFrame& f) {
  const FlowStats& fl = f.flow;
  char buf[160];
  if (f.kept_curr_px.empty() && f.discarded.empty())
    std::snprintf(buf, sizeof buf, "flow: nothing tracked into this frame");
  else if (fl.predicted)
    std::snprintf(buf, sizeof buf,
                  "flow: %d guides predicted the other %d; %d of those searched again in full",
                  fl.guides, fl.guided, fl.retried);
  else if (fl.guides > 0)
    std::snprintf(buf, sizeof buf, "flow: full search, the %d guides gave no prediction",
                  fl.guides);
  else
    std::snprintf(buf, sizeof buf, "flow: full search of every feature (no guides)");
  return buf;
}

void DrawInspector(const ViewInput& in) {
  if (in.frame == nullptr || !in.frame->result) {
    ImGui::TextDisabled("no frame computed yet");
    return;
  }
  const FrameResult& r = *in.frame->result;
  ImGui::Text("frame %d   t = %.3f s%s", r.frame_index + 1, r.time_s, in.stale ? "   (stale)" : "");
  if (r.decode_error) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "decode error: nothing ran");

  Section("homography  curr_from_prev");
  const HomographyResult& h = r.homography;
  ImGui::Text("status: %s", HomographyStatusName(h.status));
  if (!h.reason.empty()) ImGui::TextWrapped("%s", h.reason.c_str());
  if (ImGui::BeginTable("H", 3, ImGuiTableFlags_Borders)) {
    for (int i = 0; i < 3; ++i) {
      ImGui::TableNextRow();
      for (int j = 0; j < 3; ++j) {
        ImGui::TableNextColumn();
        ImGui::Text("%+.5f", h.curr_from_prev(i, j));
      }
    }
    ImGui::EndTable();
  }
  ImGui::TextWrapped("inliers %d / %d matches   residual %.3f px   %d iterations", h.inliers,
                     h.matches, h.residual_px, h.iterations);
  if (h.photometric_refined)
    ImGui::TextWrapped("refined by direct alignment: corners moved %.3f px",
                       h.photometric_shift_px);
  else if (!h.photometric_note.empty())
    ImGui::TextWrapped("direct alignment not applied: %s", h.photometric_note.c_str());

  Section("features");
  const FeatureFrame& f = r.features;
  ImGui::TextWrapped("kept %zu   new %zu   discarded %zu   alive %d", f.kept_curr_px.size(),
                     f.new_px.size(), f.discarded.size(), f.total());
  int reasons[3] = {0, 0, 0};
  for (const DiscardedFeature& d : f.discarded)
    ++reasons[std::min<int>(2, static_cast<int>(d.reason))];
  ImGui::TextWrapped("discarded: lost %d  forward-backward %d  border %d", reasons[0], reasons[1],
                     reasons[2]);
  ImGui::TextWrapped("%s", FlowSummary(f).c_str());
  if (ImGui::BeginTable("quad", 2, ImGuiTableFlags_Borders)) {
    const char* names[4] = {"top-left", "top-right", "bottom-left", "bottom-right"};
    for (int row = 0; row < 2; ++row) {
      ImGui::TableNextRow();
      for (int col = 0; col < 2; ++col) {
        const int q = row * 2 + col;
        ImGui::TableNextColumn();
        ImGui::Text("%-12s %4d%s", names[q], f.per_quadrant[static_cast<size_t>(q)],
                    (f.replenished_quadrants >> q) & 1 ? "  +new" : "");
      }
    }
    ImGui::EndTable();
  }

  Section("detection");
  const DetectionFrame& d = r.detection;
  if (!d.ran) {
    ImGui::TextDisabled("did not run on this frame");
  } else {
    ImGui::TextWrapped("threshold %.1f   noise sigma %.2f   gain %.3f  offset %+.2f",
                       d.threshold_used, d.noise_sigma, d.gain, d.offset);
    if (d.edge_allowance_used > 0)
      ImGui::TextWrapped("edge allowance %.3f x edge strength%s", d.edge_allowance_used,
                         d.edge_eroded ? " (above its bound: eroded)" : "");
    else if (in.state->params.detect.edge_allowance > 0 && !r.homography.ok &&
             r.homography.fallback)
      ImGui::TextDisabled("edge allowance off: homography-fallback frame (smooth part only)");
    ImGui::Text("%zu detections", d.detections.size());
    if (!d.weak_detections.empty())
      ImGui::TextWrapped("%zu weak candidates (erased by erosion, strong in the difference)",
                         d.weak_detections.size());
  }
  if (r.tbd.ran) {
    Section("track-before-detect");
    ImGui::TextWrapped("%zu candidates (statistic >= threshold %.1f), strongest first",
                       r.tbd.detections.size(), r.tbd.threshold);
    if (!r.tbd.detections.empty() &&
        ImGui::BeginTable("tbd", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
      ImGui::TableSetupColumn("statistic");
      ImGui::TableSetupColumn("response gl");
      ImGui::TableSetupColumn("box x, y, w x h px");
      ImGui::TableHeadersRow();
      for (size_t i = 0; i < r.tbd.detections.size() && i < 8; ++i) {
        const Detection& c = r.tbd.detections[i];
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::Text("%.1f", i < r.tbd.statistic.size() ? r.tbd.statistic[i] : 0.0);
        ImGui::TableNextColumn();
        ImGui::Text("%.0f", c.mean_diff);
        ImGui::TableNextColumn();
        ImGui::Text("%.0f, %.0f, %.0f x %.0f", c.bbox_px.x, c.bbox_px.y, c.bbox_px.width,
                    c.bbox_px.height);
      }
      ImGui::EndTable();
      if (r.tbd.detections.size() > 8)
        ImGui::TextDisabled("... %zu more", r.tbd.detections.size() - 8);
    }
  }
  if (in.truth != nullptr && !in.truth->empty()) {
    Section("ground truth (truth layer)");
    for (const TruthObject& t : *in.truth)
      ImGui::TextWrapped("%s", TruthSummary(t, d.detections).c_str());
  }

  if (r.tracks && in.state->selected_track >= 0) {
    const auto& tracks = r.tracks->tracks;
    const auto it = std::find_if(tracks.begin(), tracks.end(), [&](const TrackReport& t) {
      return t.id == in.state->selected_track;
    });
    char title[64];
    std::snprintf(title, sizeof title, "track #%d: the warning decision", in.state->selected_track);
    Section(title);
    if (it == tracks.end()) {
      ImGui::TextDisabled("not alive in this frame");
    } else {
      ImGui::TextWrapped("%s   %d detections   l %.2f   %s", TrackStateName(it->state),
                         it->detections, it->log_likelihood,
                         it->warning ? "WARNING" : "no warning");
      if (it->detection_tbd && std::isfinite(it->tbd_statistic))
        ImGui::TextDisabled(
            "held by a track-before-detect candidate of statistic %.1f (threshold %.1f): a hit, "
            "no size evidence this frame",
            it->tbd_statistic, r.tbd.threshold);
      else if (it->detection_tbd)
        ImGui::TextDisabled(
            "held by a track-before-detect candidate: a hit, no size evidence this frame");
      else if (it->detection_weak)
        ImGui::TextDisabled("held by a weak candidate: a hit, no size evidence this frame");
      // Each test against its bound; the ones the configured decision does not use are dim.
      ImGui::PushTextWrapPos(0.0f);
      for (const WarningTestLine& line : DescribeWarningTests(*it, in.state->params)) {
        const ImVec4 col = !line.used   ? ImVec4(0.5f, 0.5f, 0.5f, 1)
                           : line.holds ? ImVec4(0.5f, 0.9f, 0.5f, 1)
                                        : ImVec4(1.0f, 0.5f, 0.4f, 1);
        ImGui::TextColored(col, "%-4s %-11s %s",
                           !line.used   ? "--"
                           : line.holds ? "ok"
                                        : "FAIL",
                           line.name, line.text.c_str());
      }
      ImGui::PopTextWrapPos();
    }
    DrawTbdHistory(in, in.state->selected_track);
  }

  Section("stage timings (ms)");
  const StageTimings& t = r.timings;
  const struct {
    const char* name;
    double ms;
  } rows[] = {{"decode", t.decode_ms},
              {"pyramid", t.pyramid_ms},
              {"flow", t.flow_ms},
              {"features", t.features_ms},
              {"homography", t.homography_ms},
              {"warp", t.warp_ms},
              {"difference", t.difference_ms},
              {"threshold", t.threshold_ms},
              {"morphology", t.morphology_ms},
              {"blobs", t.blobs_ms},
              {"tbd", t.tbd_ms}};
  double total = 0;
  for (const auto& row : rows) total += row.ms;
  if (ImGui::BeginTable("timings", 3, ImGuiTableFlags_RowBg)) {
    ImGui::TableSetupColumn("stage");
    ImGui::TableSetupColumn("ms", ImGuiTableColumnFlags_WidthFixed, 60);
    ImGui::TableSetupColumn("share");
    for (const auto& row : rows) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row.name);
      ImGui::TableNextColumn();
      ImGui::Text("%7.2f", row.ms);
      ImGui::TableNextColumn();
      ImGui::ProgressBar(total > 0 ? static_cast<float>(row.ms / total) : 0.0f, ImVec2(-1, 10), "");
    }
    ImGui::EndTable();
  }
  ImGui::Text("total %.2f ms", total);
}

}  // namespace aw::ui
