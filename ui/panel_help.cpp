// The help overlay: every key binding, drawn from the one table in ui/key_bindings.cpp.
#include <string>

#include "ui/key_bindings.hpp"
#include "ui/panels.hpp"

namespace aw::ui {

void DrawHelpOverlay(const ViewInput& /*in*/, CommandQueue* cmds, std::vector<std::string>* drawn) {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.96f);
  bool open = true;
  if (ImGui::Begin("Keyboard (? or F1 to close)", &open,
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse |
                       ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoMove)) {
    if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
      ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthFixed, 110);
      ImGui::TableSetupColumn("action", ImGuiTableColumnFlags_WidthFixed, 340);
      for (const KeyBinding& b : KeyBindings()) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextColored(ImVec4(0.55f, 0.8f, 1.0f, 1), "%s", b.keys);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(b.what);
        if (drawn != nullptr) drawn->push_back(std::string(b.keys) + "  " + b.what);
      }
      ImGui::EndTable();
    }
    ImGui::Separator();
    ImGui::TextDisabled("Keys are ignored while a text field has focus.");
    ImGui::TextDisabled("Mouse: wheel zooms at the cursor, drag pans, double-click fits.");
  }
  ImGui::End();
  if (!open) cmds->push_back(cmd::CloseHelp{});
}

}  // namespace aw::ui
