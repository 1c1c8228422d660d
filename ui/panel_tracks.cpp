// Tracks table and the probability-against-frame plot (paper Fig. 8), drawn with ImDrawList.
#include <algorithm>
#include <cstdio>

#include "ui/panels.hpp"
#include "ui/style.hpp"

namespace aw::ui {

void DrawTracksPanel(const ViewInput& in, CommandQueue* cmds) {
  (void)cmds;
  if (ImGui::BeginTable("tracks", 8,
                        ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY |
                            ImGuiTableFlags_SizingFixedFit,
                        ImVec2(0, 240))) {
    for (const char* h : {"id", "first", "last", "age", "growth", "p", "tau s", "warned"})
      ImGui::TableSetupColumn(h);
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableHeadersRow();
    ImGui::EndTable();
  }
  int detections = 0;
  if (in.summaries != nullptr)
    for (const FrameSummary& s : *in.summaries) detections += s.detections;
  ImGui::TextDisabled("No tracks: the tracker's output is not available in this build.");
  ImGui::Text("%d detections in the frames computed so far.", detections);
}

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
  // Probability grid 0, 0.5, 1.
  for (float v : {0.0f, 0.5f, 1.0f}) {
    const float y = b.y - v * plot_h;
    dl->AddLine(ImVec2(a.x, y), ImVec2(b.x, y), IM_COL32(45, 48, 53, 255));
    char buf[8];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    dl->AddText(ImVec2(p0.x + 6, y - 6), IM_COL32(140, 140, 140, 255), buf);
  }
  dl->AddText(ImVec2(a.x + 6, a.y + 2), IM_COL32(150, 150, 150, 255),
              "approach probability per track vs frame (Fig. 8)");
  if (s.frame_count > 0) {
    const float per = plot_w / static_cast<float>(s.frame_count);
    const float cx = a.x + (static_cast<float>(s.current_frame) + 0.5f) * per;
    dl->AddLine(ImVec2(cx, a.y), ImVec2(cx, b.y), colors::kCursor, 1.0f);
    // Frame ticks along the bottom: about every 100 px.
    const int step = std::max(1, static_cast<int>(100.0f / std::max(per, 1e-3f)));
    for (int k = 0; k < s.frame_count; k += step) {
      const float x = a.x + static_cast<float>(k) * per;
      char buf[16];
      std::snprintf(buf, sizeof buf, "%d", k + 1);
      dl->AddText(ImVec2(x, b.y + 1), IM_COL32(120, 120, 120, 255), buf);
    }
    if (ImGui::IsItemActive() ||
        (ImGui::IsItemHovered() && ImGui::IsMouseClicked(ImGuiMouseButton_Left))) {
      const int k = std::clamp(static_cast<int>((ImGui::GetIO().MousePos.x - a.x) / per), 0,
                               s.frame_count - 1);
      if (k != s.current_frame) cmds->push_back(cmd::Seek{k});
    }
  }
}

}  // namespace aw::ui
