// Parameters: every field of every stage from the descriptor tables, grouped by stage, with
// range, help tooltip, reset per field and per stage, and a mark on fields changed from default.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/params/presets.hpp"
#include "ui/panels.hpp"

namespace aw::ui {
namespace {

// A slider for one row; emits SetParam when the user changes it (one drag = one undo step).
void ParamWidget(const ParamInfo& p, double value, CommandQueue* cmds) {
  const std::string id = "##" + p.key;
  ImGui::SetNextItemWidth(-1);
  switch (p.kind) {
    case ParamKind::kBool: {
      bool b = value != 0.0;
      if (ImGui::Checkbox(id.c_str(), &b)) cmds->push_back(cmd::SetParam{p.key, b ? 1.0 : 0.0});
      break;
    }
    case ParamKind::kChoice: {
      const int cur = static_cast<int>(std::lround(value));
      const std::string preview = cur >= 0 && cur < static_cast<int>(p.choices.size())
                                      ? std::string(p.choices[static_cast<size_t>(cur)])
                                      : "?";
      if (ImGui::BeginCombo(id.c_str(), preview.c_str())) {
        for (size_t i = 0; i < p.choices.size(); ++i) {
          const std::string name(p.choices[i]);
          if (ImGui::Selectable(name.c_str(), static_cast<int>(i) == cur))
            cmds->push_back(cmd::SetParam{p.key, static_cast<double>(i)});
        }
        ImGui::EndCombo();
      }
      break;
    }
    case ParamKind::kInt: {
      int v = static_cast<int>(std::lround(value));
      const int lo = static_cast<int>(p.min);
      const int hi = static_cast<int>(p.max);
      const ImGuiSliderFlags flags =
          ImGuiSliderFlags_AlwaysClamp |
          (p.min > 0 && p.max / p.min > 1000 ? ImGuiSliderFlags_Logarithmic : 0);
      if (ImGui::SliderInt(id.c_str(), &v, lo, hi, "%d", flags))
        cmds->push_back(cmd::SetParam{p.key, static_cast<double>(v), !ImGui::IsItemActivated()});
      break;
    }
    case ParamKind::kFloat: {
      float v = static_cast<float>(value);
      const ImGuiSliderFlags flags =
          ImGuiSliderFlags_AlwaysClamp |
          (p.min > 0 && p.max / p.min > 1000 ? ImGuiSliderFlags_Logarithmic : 0);
      const char* fmt = p.step >= 1      ? "%.0f"
                        : p.step >= 0.1  ? "%.1f"
                        : p.step >= 0.01 ? "%.2f"
                                         : "%.4f";
      if (ImGui::SliderFloat(id.c_str(), &v, static_cast<float>(p.min), static_cast<float>(p.max),
                             fmt, flags)) {
        double snapped = v;
        if (p.step > 0) snapped = p.min + std::round((v - p.min) / p.step) * p.step;
        cmds->push_back(cmd::SetParam{p.key, snapped, !ImGui::IsItemActivated()});
      }
      break;
    }
  }
}

// Whether `key` contains `needle`, ignoring case ("" matches everything).
bool KeyMatches(const std::string& key, const char* needle) {
  const std::string n(needle);
  if (n.empty()) return true;
  const auto lower = [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  };
  return std::search(key.begin(), key.end(), n.begin(), n.end(),
                     [&](char a, char b) { return lower(a) == lower(b); }) != key.end();
}

}  // namespace

void DrawParamsPanel(const ViewInput& in, ParamsPanelMemory* mem, CommandQueue* cmds) {
  const UiState& s = *in.state;
  const Params defaults;
  // The path field takes what the three buttons after it leave (none of them clipped).
  const ImGuiStyle& style = ImGui::GetStyle();
  float buttons = 0;
  for (const char* label : {"Load", "Save", "Reset all"})
    buttons += ImGui::CalcTextSize(label).x + 2 * style.FramePadding.x + style.ItemSpacing.x;
  ImGui::SetNextItemWidth(-buttons);
  ImGui::InputText("##ppath", mem->path, sizeof mem->path);
  ImGui::SameLine();
  if (ImGui::Button("Load")) cmds->push_back(cmd::LoadParams{mem->path});
  ImGui::SameLine();
  if (ImGui::Button("Save")) cmds->push_back(cmd::SaveParams{mem->path});
  ImGui::SameLine();
  if (ImGui::Button("Reset all")) cmds->push_back(cmd::ResetParams{"", ""});
  // The bundled presets (assets/params), listed once; choosing one loads it over the defaults.
  if (!mem->presets_listed) {
    for (const std::string& name : PresetNames()) mem->presets.emplace_back(name, PresetPath(name));
    mem->presets_listed = true;
  }
  const char* current = "-";
  for (const auto& [name, path] : mem->presets)
    if (path == s.params_path) current = name.c_str();
  ImGui::SetNextItemWidth(200);
  if (ImGui::BeginCombo("preset", current)) {
    for (const auto& [name, path] : mem->presets)
      if (ImGui::Selectable(name.c_str(), path == s.params_path))
        cmds->push_back(cmd::LoadParams{path});
    ImGui::EndCombo();
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "load a bundled preset (assets/params) over the defaults; Reset all undoes it");
  int changed_total = 0;
  for (const ParamInfo& p : ParamTable())
    changed_total += ParamDiffers(p, s.params, defaults) ? 1 : 0;
  if (changed_total > 0)
    ImGui::TextColored(ImVec4(1.0f, 0.78f, 0.3f, 1), "%d changed from default (marked *)",
                       changed_total);
  else
    ImGui::TextDisabled("all at defaults");

  // Search over the keys ("stage.field"): only matching rows, their stages opened.
  ImGui::SetNextItemWidth(-1);
  ImGui::InputTextWithHint("##psearch", "search parameters (e.g. ttc, area, detect.)", mem->search,
                           sizeof mem->search);
  const bool searching = mem->search[0] != '\0';
  int matches = 0;
  for (const ParamInfo& p : ParamTable()) matches += KeyMatches(p.key, mem->search) ? 1 : 0;
  if (searching) ImGui::TextDisabled("%d of %zu parameters match", matches, ParamTable().size());
  mem->rows_drawn.clear();

  ImGui::BeginChild("params", ImVec2(0, 0), false);
  for (const std::string& stage : ParamStages()) {
    int changed = 0, stage_matches = 0;
    for (const ParamInfo& p : ParamTable()) {
      if (p.stage != stage) continue;
      if (ParamDiffers(p, s.params, defaults)) ++changed;
      if (KeyMatches(p.key, mem->search)) ++stage_matches;
    }
    if (stage_matches == 0) continue;
    char header[96];
    std::snprintf(header, sizeof header, "%s%s###%s", stage.c_str(), changed ? "  *" : "",
                  stage.c_str());
    if (searching)
      ImGui::SetNextItemOpen(true);
    else
      ImGui::SetNextItemOpen(stage == "detect", ImGuiCond_Once);
    if (!ImGui::CollapsingHeader(header)) continue;
    ImGui::PushID(stage.c_str());
    if (changed > 0) {
      if (ImGui::SmallButton("reset stage")) cmds->push_back(cmd::ResetParams{stage, ""});
    }
    if (ImGui::BeginTable("fields", 3, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) {
      ImGui::TableSetupColumn("name", ImGuiTableColumnFlags_WidthStretch, 1.15f);
      ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch, 1.0f);
      ImGui::TableSetupColumn("reset", ImGuiTableColumnFlags_WidthFixed, 18.0f);
      for (const ParamInfo& p : ParamTable()) {
        if (p.stage != stage || !KeyMatches(p.key, mem->search)) continue;
        mem->rows_drawn.push_back(p.key);
        const double v = p.get(s.params);
        const bool differs = ParamDiffers(p, s.params, defaults);
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        const std::string name = std::string(p.field) + (differs ? " *" : "");
        if (differs)
          ImGui::TextColored(ImVec4(1.0f, 0.78f, 0.3f, 1), "%s", name.c_str());
        else
          ImGui::TextUnformatted(name.c_str());
        if (ImGui::IsItemHovered()) {
          ImGui::BeginTooltip();
          ImGui::TextUnformatted(p.key.c_str());
          ImGui::TextUnformatted(std::string(p.help).c_str());
          ImGui::TextDisabled("range %s .. %s, default %s", FormatParamValue(p, p.min).c_str(),
                              FormatParamValue(p, p.max).c_str(),
                              FormatParamValue(p, p.get(defaults)).c_str());
          ImGui::EndTooltip();
        }
        ImGui::TableNextColumn();
        ParamWidget(p, v, cmds);
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", std::string(p.help).c_str());
        ImGui::TableNextColumn();
        if (differs) {
          ImGui::PushID(p.key.c_str());
          if (ImGui::SmallButton("x")) cmds->push_back(cmd::ResetParams{"", p.key});
          if (ImGui::IsItemHovered())
            ImGui::SetTooltip("reset to %s", FormatParamValue(p, p.get(defaults)).c_str());
          ImGui::PopID();
        }
      }
      ImGui::EndTable();
    }
    ImGui::PopID();
  }
  ImGui::EndChild();
}

}  // namespace aw::ui
