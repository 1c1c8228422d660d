// Scrubber: transport buttons, a slider over all frames, and the timeline strip marking frames
// with detections, warnings and no usable homography; click or drag on the strip to jump.
#include <algorithm>
#include <cstdio>

#include "ui/panels.hpp"
#include "ui/style.hpp"

namespace aw::ui {

void DrawScrubber(const ViewInput& in, CommandQueue* cmds) {
  const UiState& s = *in.state;
  const int last = std::max(0, s.frame_count - 1);
  if (ImGui::Button("|<")) cmds->push_back(cmd::Seek{0});
  ImGui::SameLine();
  if (ImGui::Button("<")) cmds->push_back(cmd::Step{-1});
  ImGui::SameLine();
  if (ImGui::Button(s.playing ? " pause " : " play  ")) cmds->push_back(cmd::TogglePlay{});
  ImGui::SameLine();
  if (ImGui::Button(">")) cmds->push_back(cmd::Step{1});
  ImGui::SameLine();
  if (ImGui::Button(">|")) cmds->push_back(cmd::Seek{last});
  ImGui::SameLine();
  if (ImGui::Button("<!")) cmds->push_back(cmd::JumpWarning{-1});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("previous frame where a track warns (Shift+N)");
  ImGui::SameLine();
  if (ImGui::Button("!>")) cmds->push_back(cmd::JumpWarning{1});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("next frame where a track warns (N)");
  ImGui::SameLine();
  // Go to a frame (1-based): typed, then Enter.
  int go = s.current_frame + 1;
  ImGui::SetNextItemWidth(64);
  if (ImGui::InputInt("##goto", &go, 0, 0, ImGuiInputTextFlags_EnterReturnsTrue))
    cmds->push_back(cmd::Seek{std::clamp(go, 1, std::max(1, s.frame_count)) - 1});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("go to frame: type a frame number, then Enter");
  ImGui::SameLine();
  const float rate_x = ImGui::GetCursorPosX();
  char rate[48];
  if (s.playing)
    std::snprintf(rate, sizeof rate, "%s %gx", s.shuttle > 0 ? ">>" : "<<",
                  s.speed * std::abs(s.shuttle));
  else
    std::snprintf(rate, sizeof rate, "speed %gx", s.speed);
  ImGui::TextUnformatted(rate);
  // What playback really shows against what the speed asks for ([ ] J L).
  const double target_fps = s.fps * s.speed * std::abs(s.shuttle);
  char fps[48];
  if (s.playing && in.playback_fps > 0)
    std::snprintf(fps, sizeof fps, "%.1f/%.0f fps", in.playback_fps, target_fps);
  else
    std::snprintf(fps, sizeof fps, "-/%.0f fps", target_fps);
  ImGui::SameLine();
  if (s.playing && in.playback_fps > 0 && in.playback_fps < 0.9 * target_fps)
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1), "%s", fps);
  else
    ImGui::TextDisabled("%s", fps);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("frames shown per second while playing / the rate asked for ([ ] J L)");
  ImGui::SameLine(rate_x + 190);  // a fixed slot: the slider does not move
  int shown = s.current_frame + 1;
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderInt("##frame", &shown, 1, std::max(1, s.frame_count), "frame %d",
                       ImGuiSliderFlags_AlwaysClamp))
    cmds->push_back(cmd::Seek{shown - 1});

  // Timeline strip.
  const float strip_h = 18;
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float width = std::max(ImGui::GetContentRegionAvail().x, 10.0f);
  ImGui::InvisibleButton("timeline", ImVec2(width, strip_h));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, ImVec2(p0.x + width, p0.y + strip_h), IM_COL32(30, 32, 36, 255));
  if (s.frame_count > 0 && in.summaries != nullptr) {
    const auto& sum = *in.summaries;
    const std::vector<FrameSummary>* hist = in.history ? &in.history->frames : nullptr;
    const float per = width / static_cast<float>(s.frame_count);
    // One mark per run of pixel columns in the same state (keeps the vertex count small).
    const int columns = std::max(1, static_cast<int>(width));
    auto column_state = [&](int c) {
      const int k0 =
          static_cast<int>(static_cast<float>(c) / width * static_cast<float>(s.frame_count));
      const int k1 = std::max(k0 + 1, static_cast<int>(static_cast<float>(c + 1) / width *
                                                       static_cast<float>(s.frame_count)));
      int bits = 0;
      for (int k = k0; k < k1 && k < static_cast<int>(sum.size()); ++k) {
        // The whole-clip pass where it has the frame, the worker's own result otherwise.
        FrameSummary f = sum[static_cast<size_t>(k)];
        if (hist != nullptr && k < static_cast<int>(hist->size()) &&
            (*hist)[static_cast<size_t>(k)].computed &&
            !(f.computed && !f.stale && in.history_stale))
          f = (*hist)[static_cast<size_t>(k)];
        bits |= (f.computed ? 1 : 0) | (f.detections > 0 ? 2 : 0) | (f.warning ? 4 : 0) |
                (f.no_homography || f.decode_error ? 8 : 0) | (f.stale ? 16 : 0);
      }
      return bits;
    };
    int run_start = 0;
    int run_bits = column_state(0);
    for (int c = 1; c <= columns; ++c) {
      const int bits = c < columns ? column_state(c) : -1;
      if (bits == run_bits) continue;
      const float x0 = p0.x + static_cast<float>(run_start);
      const float x1 = p0.x + static_cast<float>(c);
      if (run_bits & 1)
        dl->AddRectFilled(ImVec2(x0, p0.y + strip_h - 3), ImVec2(x1, p0.y + strip_h),
                          IM_COL32(90, 96, 104, 255));
      if (run_bits & 2)
        dl->AddRectFilled(ImVec2(x0, p0.y + 6), ImVec2(x1, p0.y + 12),
                          (run_bits & 16) ? IM_COL32(0, 120, 120, 255) : colors::kDetection);
      if (run_bits & 8)
        dl->AddRectFilled(ImVec2(x0, p0.y + 12), ImVec2(x1, p0.y + 15), colors::kNoHomography);
      if (run_bits & 4) dl->AddRectFilled(ImVec2(x0, p0.y), ImVec2(x1, p0.y + 6), colors::kWarning);
      run_start = c;
      run_bits = bits;
    }
    const float cx = p0.x + (static_cast<float>(s.current_frame) + 0.5f) * per;
    dl->AddLine(ImVec2(cx, p0.y - 1), ImVec2(cx, p0.y + strip_h + 1), colors::kCursor, 2.0f);
    if (ImGui::IsItemActive() ||
        (ImGui::IsItemHovered() && ImGui::IsMouseClicked(ImGuiMouseButton_Left))) {
      const float mx = ImGui::GetIO().MousePos.x - p0.x;
      const int k = std::clamp(static_cast<int>(mx / per), 0, last);
      if (k != s.current_frame) cmds->push_back(cmd::Seek{k});
    }
    if (ImGui::IsItemHovered()) {
      const int k = std::clamp(static_cast<int>((ImGui::GetIO().MousePos.x - p0.x) / per), 0, last);
      ImGui::SetTooltip("frame %d  (%.2f s)", k + 1, k / (s.fps > 0 ? s.fps : 30.0));
    }
  }
  if (in.history != nullptr && in.history->frames_done < in.history->frame_count) {
    char label[80];
    std::snprintf(label, sizeof label, "tracking pass %d / %d", in.history->frames_done,
                  in.history->frame_count);
    ImGui::ProgressBar(static_cast<float>(in.history->frames_done) /
                           static_cast<float>(std::max(1, in.history->frame_count)),
                       ImVec2(220, 14), label);
    ImGui::SameLine();
  }
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kWarningText), "| warning");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kDetection), "| detections");
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colors::kNoHomography),
                     "| no homography / decode error");
  if (in.history_stale) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1), "  tracks: pass running, shown where done");
  }
}

}  // namespace aw::ui
