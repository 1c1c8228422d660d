// The Sweep tab: a sweep folder's parameter sets on lead against false alerts, and its
// encounters under one set (ui/sweep_view.hpp holds the data it shows).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "ui/panels.hpp"
#include "ui/style.hpp"

namespace aw::ui {
namespace {

constexpr ImU32 kFront = IM_COL32(235, 70, 70, 255);
constexpr ImU32 kDominated = IM_COL32(150, 150, 150, 255);
constexpr ImU32 kAxis = IM_COL32(120, 120, 120, 255);
constexpr ImU32 kAxisText = IM_COL32(160, 160, 160, 255);

std::string Num(const nlohmann::ordered_json& v, const char* fmt) {
  if (!v.is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, fmt, v.get<double>());
  return b;
}

// Median lead (y) against false alerts per hour (x); a click on a point applies its set.
void DrawParetoPlot(const SweepView& v, int selected, CommandQueue* cmds, SweepPanelReadout* out) {
  const std::vector<SweepPoint>& points = v.points;
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped(
      "Median lead (s) against false alerts per flight hour; red: the Pareto front. Click a "
      "point: apply its parameter set.");
  ImGui::PopStyleColor();
  const float w = ImGui::GetContentRegionAvail().x, h = 190.0f;
  const ImVec2 a = ImGui::GetCursorScreenPos(), b(a.x + w, a.y + h);
  ImGui::InvisibleButton("pareto", ImVec2(w, h));
  const bool clicked = ImGui::IsItemClicked(ImGuiMouseButton_Left);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float left = 34, bottom = 30, top = 8, right = 8;
  const ImVec2 p0(a.x + left, b.y - bottom), p1(b.x - right, a.y + top);
  dl->AddRect(ImVec2(p0.x, p1.y), ImVec2(p1.x, p0.y), kAxis);
  double fa_max = 1, lead_max = 1;
  for (const SweepPoint& p : points)
    fa_max = std::max(fa_max, p.false_alerts_per_h), lead_max = std::max(lead_max, p.median_lead_s);
  fa_max *= 1.1, lead_max *= 1.1;
  const auto at = [&](const SweepPoint& p) {
    return ImVec2(p0.x + static_cast<float>(p.false_alerts_per_h / fa_max) * (p1.x - p0.x),
                  p0.y - static_cast<float>(p.median_lead_s / lead_max) * (p0.y - p1.y));
  };
  char buf[64];
  dl->AddText(ImVec2(a.x, p0.y - 13), kAxisText, "0");
  std::snprintf(buf, sizeof buf, "%.1f", lead_max);
  dl->AddText(ImVec2(a.x, p1.y - 2), kAxisText, buf);
  dl->AddText(ImVec2(p0.x, p0.y + 2), kAxisText, "0");
  std::snprintf(buf, sizeof buf, "%.0f", fa_max);
  dl->AddText(ImVec2(p1.x - ImGui::CalcTextSize(buf).x, p0.y + 2), kAxisText, buf);
  const char* xlabel = "false alerts per flight hour";
  dl->AddText(ImVec2((p0.x + p1.x - ImGui::CalcTextSize(xlabel).x) * 0.5f, p0.y + 14), kAxisText,
              xlabel);
  if (points.empty()) {
    const char* none = "no parameter set warned of an approach";
    dl->AddText(ImVec2(p0.x + 8, p1.y + 8), kAxisText, none);
    return;
  }
  // The Pareto front as a step line through its points (fewest false alerts first).
  std::vector<ImVec2> front;
  for (const SweepPoint& p : points)
    if (p.pareto) front.push_back(at(p));
  std::sort(front.begin(), front.end(), [](ImVec2 x, ImVec2 y) { return x.x < y.x; });
  for (size_t i = 1; i < front.size(); ++i)
    dl->AddLine(front[i - 1], front[i], IM_COL32(235, 70, 70, 110), 1.5f);
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  int nearest = -1;
  float best = 9.0f * 9.0f;
  for (size_t i = 0; i < points.size(); ++i) {
    const ImVec2 c = at(points[i]);
    const float d2 = (c.x - mouse.x) * (c.x - mouse.x) + (c.y - mouse.y) * (c.y - mouse.y);
    if (d2 < best) best = d2, nearest = static_cast<int>(i);
  }
  // Points first, then names where they fit: the front's first, none over another name or the
  // axis title (the tooltip names every point).
  std::vector<size_t> order;
  for (size_t i = 0; i < points.size(); ++i) {
    const SweepPoint& p = points[i];
    const ImVec2 c = at(p);
    dl->AddCircleFilled(c, 5.0f, p.pareto ? kFront : kDominated);
    if (static_cast<int>(p.param_set) == selected) dl->AddCircle(c, 8.0f, colors::kCursor, 0, 1.5f);
    out->points.push_back({p.param_set, c});
    order.push_back(i);
  }
  std::stable_partition(order.begin(), order.end(), [&](size_t i) { return points[i].pareto; });
  std::vector<ImVec4> taken;
  for (const size_t i : order) {
    const SweepPoint& p = points[i];
    const ImVec2 c = at(p);
    const std::string& name = v.plan.param_sets[p.param_set].name;
    const ImVec2 ts = ImGui::CalcTextSize(name.c_str());
    // Right of the point, else left of it, above or below: the first place inside the plot
    // that no earlier name covers.
    const ImVec4 places[4] = {
        ImVec4(c.x + 8, c.y - ts.y * 0.5f, c.x + 8 + ts.x, c.y + ts.y * 0.5f),
        ImVec4(c.x - 8 - ts.x, c.y - ts.y * 0.5f, c.x - 8, c.y + ts.y * 0.5f),
        ImVec4(c.x - ts.x * 0.5f, c.y - 7 - ts.y, c.x + ts.x * 0.5f, c.y - 7),
        ImVec4(c.x - ts.x * 0.5f, c.y + 7, c.x + ts.x * 0.5f, c.y + 7 + ts.y)};
    const ImVec4* place = nullptr;
    for (const ImVec4& box : places) {
      bool free = box.x >= p0.x && box.z <= p1.x && box.y >= p1.y && box.w <= p0.y;
      for (const ImVec4& t : taken)
        free = free && (box.z < t.x || box.x > t.z || box.w < t.y || box.y > t.w);
      if (free) {
        place = &box;
        break;
      }
    }
    if (place == nullptr) continue;
    const ImVec4 box = *place;
    taken.push_back(box);
    dl->AddText(ImVec2(box.x, box.y), p.pareto ? IM_COL32(255, 170, 170, 255) : kAxisText,
                name.c_str());
  }
  if (hovered && nearest >= 0) {
    const SweepPoint& p = points[static_cast<size_t>(nearest)];
    const auto& s = v.summary["param_sets"][p.param_set];
    ImGui::SetTooltip(
        "%s: median lead %.2f s, %.1f false alerts/h, %d of %d approaches warned%s\n"
        "click: apply this parameter set",
        v.plan.param_sets[p.param_set].name.c_str(), p.median_lead_s, p.false_alerts_per_h,
        s["approaches_warned"].get<int>(), s["approaches"].get<int>(),
        p.pareto ? " (Pareto front)" : "");
    if (clicked) cmds->push_back(cmd::ApplySweepSet{static_cast<int>(p.param_set)});
  }
}

void DrawSetsTable(const SweepView& v, int selected, CommandQueue* cmds) {
  const auto& sets = v.summary["param_sets"];
  const float line = ImGui::GetTextLineHeightWithSpacing();
  const float height = line * static_cast<float>(std::min<size_t>(sets.size(), 8) + 1) + 6;
  if (!ImGui::BeginTable("sweep_sets", 5,
                         ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY |
                             ImGuiTableFlags_SizingFixedFit,
                         ImVec2(0, height)))
    return;
  for (const char* name : {"parameter set", "warned", "lead s", "p10 s", "false/h"})
    ImGui::TableSetupColumn(name, name[0] == 'p' && name[1] == 'a'
                                      ? ImGuiTableColumnFlags_WidthStretch
                                      : ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableHeadersRow();
  for (size_t p = 0; p < sets.size(); ++p) {
    const auto& s = sets[p];
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    if (ImGui::Selectable(v.plan.param_sets[p].name.c_str(), static_cast<int>(p) == selected,
                          ImGuiSelectableFlags_SpanAllColumns))
      cmds->push_back(cmd::SelectSweepSet{static_cast<int>(p)});
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("click: list the encounters under %s", v.plan.param_sets[p].name.c_str());
    ImGui::TableNextColumn();
    ImGui::Text("%d/%d", s["approaches_warned"].get<int>(), s["approaches"].get<int>());
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(Num(s["median_lead_s"], "%.2f").c_str());
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(Num(s["lead_p10_s"], "%.2f").c_str());
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(Num(s["false_alerts_per_hour"], "%.1f").c_str());
  }
  ImGui::EndTable();
}

void DrawEncounterList(const SweepView& v, int pset, CommandQueue* cmds, SweepPanelReadout* out) {
  const std::vector<SweepEncounterRow>& rows = v.rows[static_cast<size_t>(pset)];
  if (!ImGui::BeginTable("sweep_encounters", 3,
                         ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY |
                             ImGuiTableFlags_SizingFixedFit,
                         ImVec2(0, std::max(80.0f, ImGui::GetContentRegionAvail().y))))
    return;
  ImGui::TableSetupColumn("encounter", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableSetupColumn("result", ImGuiTableColumnFlags_WidthFixed);
  ImGui::TableSetupColumn("kind", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableHeadersRow();
  ImGuiListClipper clipper;
  clipper.Begin(static_cast<int>(rows.size()));
  while (clipper.Step()) {
    for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) {
      const SweepEncounterRow& r = rows[static_cast<size_t>(i)];
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      // The key without its set's name: the list is one set's clips.
      const size_t slash = r.key.find('/');
      const std::string label = slash == std::string::npos ? r.key : r.key.substr(slash + 1);
      ImGui::PushID(static_cast<int>(r.clip));
      ImGui::Selectable(
          label.c_str(), false,
          ImGuiSelectableFlags_SpanAllColumns | ImGuiSelectableFlags_AllowDoubleClick);
      if (ImGui::IsItemHovered()) {
        if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left))
          cmds->push_back(cmd::OpenSweepClip{static_cast<int>(r.clip), pset});
        ImGui::SetTooltip("%s: %s\n%s\ndouble-click: open it with %s", r.key.c_str(),
                          r.result.c_str(), r.description.c_str(),
                          v.plan.param_sets[static_cast<size_t>(pset)].name.c_str());
      }
      const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
      out->rows.push_back({r.clip, ImVec2(lo.x + 4, (lo.y + hi.y) * 0.5f)});
      ImGui::PopID();
      ImGui::TableNextColumn();
      const bool bad =
          r.result.rfind("missed", 0) == 0 || r.result.find("false alert") != std::string::npos;
      if (bad)
        ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kWarningText), "%s",
                           r.result.c_str());
      else
        ImGui::TextUnformatted(r.result.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(r.description.c_str());
    }
  }
  ImGui::EndTable();
}

}  // namespace

void DrawSweepPanel(const ViewInput& in, CommandQueue* cmds, SweepPanelReadout* out) {
  out->points.clear();
  out->rows.clear();
  if (in.sweep == nullptr) {
    ImGui::TextWrapped(
        "No sweep open. Type a sweep folder (the --out of `aerowatch sweep`) into the path box "
        "above and press Open, or drop the folder on the window.");
    return;
  }
  const SweepView& v = *in.sweep;
  const int pset = std::clamp(in.sweep_set, 0, static_cast<int>(v.plan.param_sets.size()) - 1);
  if (ImGui::SmallButton("Reload")) cmds->push_back(cmd::OpenSweep{v.dir});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("read the results again (a sweep still running)");
  ImGui::SameLine();
  ImGui::TextWrapped("%s: %zu encounters x %zu parameter sets, %zu tasks failed, %lld not run",
                     std::filesystem::path(v.dir).filename().c_str(), v.plan.clips.size(),
                     v.plan.param_sets.size(), v.summary["failed"].size(),
                     v.summary["missing"].get<long long>());
  if (v.plan.param_sets.empty()) return;
  DrawParetoPlot(v, pset, cmds, out);
  DrawSetsTable(v, pset, cmds);
  ImGui::TextWrapped("Encounters under %s, worst first (double-click: open)",
                     v.plan.param_sets[static_cast<size_t>(pset)].name.c_str());
  DrawEncounterList(v, pset, cmds, out);
}

}  // namespace aw::ui
