// Tracks table and the probability-against-frame plot (paper Fig. 8), drawn with ImDrawList.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ui/panels.hpp"
#include "ui/style.hpp"

namespace aw::ui {

void SortTrackRows(std::vector<const TrackSummary*>* rows, int column, bool ascending) {
  // Warned tracks first (earliest warning first), then the longest: the order without a sort.
  const auto age = [](const TrackSummary* t) { return t->last_frame - t->first_frame + 1; };
  std::stable_sort(rows->begin(), rows->end(), [&](const TrackSummary* x, const TrackSummary* y) {
    const bool wx = x->first_warning_frame >= 0, wy = y->first_warning_frame >= 0;
    if (wx != wy) return wx;
    if (wx) return x->first_warning_frame < y->first_warning_frame;
    return age(x) > age(y);
  });
  if (column < 0 || column >= kTrackColumns) return;
  // Unknown values (no time to collision, no warning) sort last either way.
  const auto key = [&](const TrackSummary* t) -> double {
    switch (column) {
      case 0:
        return t->id;
      case 1:
        return t->first_frame;
      case 2:
        return t->last_frame;
      case 3:
        return age(t);
      case 4:
        return t->area_growth;
      case 5:
        return t->max_probability;
      case 6:
        return std::isfinite(t->ttc_s) && t->ttc_s > 0 ? t->ttc_s : NAN;
      default:
        return t->first_warning_frame >= 0 ? t->first_warning_frame : NAN;
    }
  };
  std::stable_sort(rows->begin(), rows->end(), [&](const TrackSummary* x, const TrackSummary* y) {
    const double a = key(x), b = key(y);
    if (std::isnan(a) || std::isnan(b)) return !std::isnan(a) && std::isnan(b);
    return ascending ? a < b : a > b;
  });
}

std::vector<int> FrameAxisTicks(int frame_count, float plot_w_px, float min_gap_px) {
  std::vector<int> ticks;
  if (frame_count <= 0) return ticks;
  const double per_px = std::max(1e-3, static_cast<double>(plot_w_px) / frame_count);
  const double gap_frames = std::max(1.0, static_cast<double>(min_gap_px) / per_px);
  int step = 1;
  for (int scale = 1; step < gap_frames; scale *= 10) {
    for (const int m : {1, 2, 5}) {
      step = m * scale;
      if (step >= gap_frames) break;
    }
  }
  ticks.push_back(1);
  for (int n = step; n < frame_count; n += step)
    if (n - ticks.back() >= gap_frames && frame_count - n >= gap_frames) ticks.push_back(n);
  if (frame_count > 1) {
    if (frame_count - ticks.back() < gap_frames) ticks.pop_back();  // only frame 1 can be
    ticks.push_back(frame_count);
  }
  return ticks;
}

void DrawTracksPanel(const ViewInput& in, CommandQueue* cmds) {
  const UiState& s = *in.state;
  if (in.history == nullptr) {
    ImGui::TextDisabled("No tracking pass for this source.");
    return;
  }
  const ClipHistory& h = *in.history;
  ImGui::Text("%zu tracks in frames 1..%d of %d%s", h.tracks.size(), h.frames_done, h.frame_count,
              in.history_stale ? "  (recomputing)" : "");
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped(
      "Click a row: select the track and jump to its warning (or first) frame. Click a header: "
      "sort by it (again: reverse; a third time: warned first).");
  ImGui::PopStyleColor();
  // Room below the table for the hidden-tracks line and the A/B section (its lines).
  const float line = ImGui::GetTextLineHeightWithSpacing();
  int ab_lines = 0;
  if (in.ab_text != nullptr)
    ab_lines = static_cast<int>(std::count(in.ab_text->begin(), in.ab_text->end(), '\n'));
  const float reserve = line * static_cast<float>(3 + std::min(ab_lines, 12)) + 8;
  int hidden = 0;
  if (ImGui::BeginTable(
          "tracks", 8,
          ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY |
              ImGuiTableFlags_ScrollX | ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_Sortable |
              ImGuiTableFlags_SortTristate,
          ImVec2(0, std::max(6 * line, ImGui::GetContentRegionAvail().y - reserve)))) {
    for (const char* name : {"id", "first", "last", "age", "growth", "p max", "tau s", "warned"})
      ImGui::TableSetupColumn(name);
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableHeadersRow();
    // Tracks shorter than kMinAge frames are noise for an analyst and are counted, not listed.
    constexpr int kMinAge = 5;
    std::vector<const TrackSummary*> rows;
    for (const TrackSummary& t : h.tracks)
      if (t.first_warning_frame >= 0 || t.id == s.selected_track ||
          t.last_frame - t.first_frame + 1 >= kMinAge)
        rows.push_back(&t);
    int column = -1;
    bool ascending = true;
    if (const ImGuiTableSortSpecs* spec = ImGui::TableGetSortSpecs();
        spec != nullptr && spec->SpecsCount > 0) {
      column = spec->Specs[0].ColumnIndex;
      ascending = spec->Specs[0].SortDirection == ImGuiSortDirection_Ascending;
    }
    SortTrackRows(&rows, column, ascending);
    hidden = static_cast<int>(h.tracks.size() - rows.size());
    for (const TrackSummary* tp : rows) {
      const TrackSummary& t = *tp;
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      char id[24];
      std::snprintf(id, sizeof id, "%d", t.id);
      const bool warned = t.first_warning_frame >= 0;
      if (warned)
        ImGui::PushStyleColor(ImGuiCol_Text, ImGui::ColorConvertU32ToFloat4(colors::kWarningText));
      if (ImGui::Selectable(id, t.id == s.selected_track, ImGuiSelectableFlags_SpanAllColumns)) {
        cmds->push_back(cmd::SelectTrack{t.id});
        cmds->push_back(cmd::Seek{warned ? t.first_warning_frame : t.first_frame});
      }
      if (warned) ImGui::PopStyleColor();
      ImGui::TableNextColumn();
      ImGui::Text("%d", t.first_frame + 1);
      ImGui::TableNextColumn();
      ImGui::Text("%d", t.last_frame + 1);
      ImGui::TableNextColumn();
      ImGui::Text("%d", t.last_frame - t.first_frame + 1);
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", t.area_growth);
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", t.max_probability);
      ImGui::TableNextColumn();
      if (std::isfinite(t.ttc_s) && t.ttc_s > 0)
        ImGui::Text("%.1f", t.ttc_s);
      else
        ImGui::TextDisabled("-");
      ImGui::TableNextColumn();
      if (warned)
        ImGui::Text("%d", t.first_warning_frame + 1);
      else
        ImGui::TextDisabled("-");
    }
    ImGui::EndTable();
  }
  if (hidden > 0) ImGui::TextDisabled("%d tracks shorter than 5 frames not listed", hidden);
  // A/B: the pinned parameters (A) against the current ones (B).
  ImGui::Separator();
  if (ImGui::Button("Pin as A")) cmds->push_back(cmd::PinA{});
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("keep this pass as A; change parameters (B) to see tracks gained and lost");
  ImGui::SameLine();
  if (!in.ab_pinned)
    ImGui::TextDisabled("A/B: nothing pinned");
  else if (in.ab_text == nullptr)
    ImGui::TextDisabled("A/B: B is being computed");
  else
    ImGui::TextUnformatted("A/B: A (pinned) -> B (current)");
  if (in.ab_text != nullptr) {
    // Its own scrolling region: a long list never pushes the section off the panel. A line
    // wider than the panel wraps under its own start (after the bullet).
    ImGui::BeginChild("ab", ImVec2(0, 0), false);
    ImGui::PushTextWrapPos(0.0f);
    const std::string& text = *in.ab_text;
    for (size_t i = 0; i < text.size();) {
      size_t end = text.find('\n', i);
      if (end == std::string::npos) end = text.size();
      ImGui::Bullet();
      ImGui::TextUnformatted(text.data() + i, text.data() + end);
      i = end + 1;
    }
    ImGui::PopTextWrapPos();
    ImGui::EndChild();
  }
}

namespace {

// A polyline's points (in time order) reduced to at most four per pixel column: the first, the
// lowest, the highest and the last of each column, in their order. The same picture, with a
// vertex count bounded by the plot's width instead of the clip's length.
void KeepFourPerColumn(std::vector<ImVec2>* pts) {
  size_t out = 0;
  for (size_t i = 0; i < pts->size();) {
    const float column = std::floor((*pts)[i].x);
    size_t j = i, lo = i, hi = i;
    for (; j < pts->size() && std::floor((*pts)[j].x) == column; ++j) {
      if ((*pts)[j].y < (*pts)[lo].y) lo = j;
      if ((*pts)[j].y > (*pts)[hi].y) hi = j;
    }
    const size_t keep[4] = {i, std::min(lo, hi), std::max(lo, hi), j - 1};
    for (size_t n = 0; n < 4; ++n)
      if (n == 0 || keep[n] > keep[n - 1]) (*pts)[out++] = (*pts)[keep[n]];
    i = j;
  }
  pts->resize(out);
}

}  // namespace

void DrawProbabilityPlot(const ViewInput& in, ImVec2 size, CommandQueue* cmds) {
  const UiState& s = *in.state;
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("probplot", size);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float left = 34, right = 8, top = 6, bottom = 14;
  const ImVec2 a(p0.x + left, p0.y + top);
  const ImVec2 b(p0.x + size.x - right, p0.y + size.y - bottom);
  dl->AddRectFilled(p0, ImVec2(p0.x + size.x, p0.y + size.y), IM_COL32(20, 22, 25, 255));
  dl->AddRect(a, b, IM_COL32(70, 74, 80, 255));
  const float plot_h = b.y - a.y;
  const float plot_w = b.x - a.x;
  for (float v : {0.0f, 0.5f, 1.0f}) {
    const float y = b.y - v * plot_h;
    dl->AddLine(ImVec2(a.x, y), ImVec2(b.x, y), IM_COL32(45, 48, 53, 255));
    char buf[8];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    dl->AddText(ImVec2(p0.x + 6, y - 6), IM_COL32(140, 140, 140, 255), buf);
  }
  if (s.frame_count <= 0) return;
  const float per = plot_w / static_cast<float>(s.frame_count);
  auto X = [&](int k) { return a.x + (static_cast<float>(k) + 0.5f) * per; };
  auto Y = [&](double p) { return b.y - static_cast<float>(std::clamp(p, 0.0, 1.0)) * plot_h; };
  // Each track's series is the probability its warning decision thresholds: the paper's
  // approach probability against warning.probability_threshold, or the collision decision's
  // p_warn against collision.p_star (only on frames with an estimate). The dashed line is that
  // threshold.
  const WarningDecision decision = s.params.warning.decision;
  const bool paper = decision == WarningDecision::kPaper;
  const double thr = DecisionThreshold(s.params);
  for (float x = a.x; x < b.x; x += 8)
    dl->AddLine(ImVec2(x, Y(thr)), ImVec2(std::min(x + 4, b.x), Y(thr)), colors::kWarning, 1.0f);
  dl->PushClipRect(a, b, true);
  if (in.history != nullptr) {
    const ImU32 dim = in.history_stale ? IM_COL32(90, 110, 130, 160) : IM_COL32(110, 170, 230, 220);
    for (int pass = 0; pass < 2; ++pass) {  // selected track last, on top
      for (const TrackSummary& t : in.history->tracks) {
        const bool selected = t.id == s.selected_track;
        if ((pass == 1) != selected) continue;
        const ImU32 col = selected                     ? IM_COL32(255, 255, 255, 255)
                          : t.first_warning_frame >= 0 ? IM_COL32(255, 110, 90, 230)
                                                       : dim;
        if (t.probability.size() < 3 && !selected) continue;  // one-frame blips: noise
        std::vector<ImVec2> run;
        auto flush = [&] {
          if (per < 1.0f) KeepFourPerColumn(&run);  // more frames than pixels
          if (run.size() >= 2)
            dl->AddPolyline(run.data(), static_cast<int>(run.size()), col, 0,
                            selected ? 2.5f : 1.3f);
          run.clear();
        };
        const std::vector<std::pair<int, float>>& series = t.DecisionSeries(decision);
        for (size_t i = 0; i < series.size(); ++i) {
          const auto& [k, v] = series[i];
          if (i > 0 && k - series[i - 1].first > 1) flush();  // a gap: do not join
          run.emplace_back(X(k), Y(v));
        }
        flush();
      }
    }
  }
  dl->PopClipRect();
  char title[112];
  if (paper)
    std::snprintf(title, sizeof title,
                  "approach probability per track vs frame (Fig. 8), threshold %.2f", thr);
  else
    std::snprintf(title, sizeof title, "warning probability p_warn per track vs frame, p* %.2f",
                  thr);
  // The title on a translucent patch of the background, so a threshold line near 1 (p* 0.9)
  // does not run through it.
  const ImVec2 title_at(a.x + 6, a.y + 2);
  const ImVec2 title_size = ImGui::CalcTextSize(title);
  dl->AddRectFilled(ImVec2(title_at.x - 3, title_at.y),
                    ImVec2(title_at.x + title_size.x + 3, title_at.y + title_size.y),
                    IM_COL32(20, 22, 25, 235));
  dl->AddText(title_at, IM_COL32(150, 150, 150, 255), title);
  const float cx = X(s.current_frame);
  dl->AddLine(ImVec2(cx, a.y), ImVec2(cx, b.y), colors::kCursor, 1.0f);
  // Frame numbers under their ticks, centred, kept inside the plot: the last is the clip's last.
  char buf[16];
  std::snprintf(buf, sizeof buf, "%d", s.frame_count);
  const float label_w = ImGui::CalcTextSize(buf).x;
  for (const int n : FrameAxisTicks(s.frame_count, plot_w, label_w + 28)) {
    std::snprintf(buf, sizeof buf, "%d", n);
    const float w = ImGui::CalcTextSize(buf).x;
    const float x = std::clamp(X(n - 1) - w * 0.5f, a.x, b.x - w);
    dl->AddLine(ImVec2(X(n - 1), b.y), ImVec2(X(n - 1), b.y + 2), IM_COL32(90, 94, 100, 255));
    dl->AddText(ImVec2(x, b.y + 1), IM_COL32(120, 120, 120, 255), buf);
  }
  if (ImGui::IsItemActive() ||
      (ImGui::IsItemHovered() && ImGui::IsMouseClicked(ImGuiMouseButton_Left))) {
    const int k =
        std::clamp(static_cast<int>((ImGui::GetIO().MousePos.x - a.x) / per), 0, s.frame_count - 1);
    if (k != s.current_frame) cmds->push_back(cmd::Seek{k});
  }
}

}  // namespace aw::ui
