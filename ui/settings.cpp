#include "ui/settings.hpp"

#include <algorithm>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"

namespace aw::ui {

nlohmann::json SettingsToJson(const UiState& s) {
  nlohmann::json j;
  j["aerowatch_gui_settings"] = 1;
  nlohmann::json layers = nlohmann::json::object();
  for (int i = 0; i < kLayerCount; ++i) {
    const LayerState& l = s.layers[static_cast<size_t>(i)];
    layers[LayerName(static_cast<Layer>(i))] = {{"visible", l.visible}, {"opacity", l.opacity}};
  }
  j["layers"] = layers;
  j["speed"] = s.speed;
  j["side_by_side"] = s.side_by_side;
  j["color"] = s.color;
  j["side_layer"] = LayerName(s.side_layer);
  j["recent_files"] = s.recent_files;
  j["params_path"] = s.params_path;
  return j;
}

void ApplySettingsJson(const nlohmann::json& j, UiState* s) {
  if (!j.is_object()) return;
  auto layer_by_name = [](const std::string& name, Layer* out) {
    for (int i = 0; i < kLayerCount; ++i)
      if (name == LayerName(static_cast<Layer>(i))) {
        *out = static_cast<Layer>(i);
        return true;
      }
    return false;
  };
  if (auto it = j.find("layers"); it != j.end() && it->is_object()) {
    for (const auto& [name, v] : it->items()) {
      Layer layer;
      if (!layer_by_name(name, &layer) || !v.is_object()) continue;
      LayerState& l = s->layers[static_cast<size_t>(layer)];
      if (auto vis = v.find("visible"); vis != v.end() && vis->is_boolean())
        l.visible = vis->get<bool>();
      if (auto op = v.find("opacity"); op != v.end() && op->is_number())
        l.opacity = std::clamp(op->get<float>(), 0.0f, 1.0f);
    }
  }
  if (auto it = j.find("speed"); it != j.end() && it->is_number())
    s->speed = std::clamp(it->get<double>(), 0.125, 8.0);
  if (auto it = j.find("color"); it != j.end() && it->is_boolean()) s->color = it->get<bool>();
  if (auto it = j.find("side_by_side"); it != j.end() && it->is_boolean())
    s->side_by_side = it->get<bool>();
  if (auto it = j.find("side_layer"); it != j.end() && it->is_string()) {
    Layer layer;
    if (layer_by_name(it->get<std::string>(), &layer)) s->side_layer = layer;
  }
  if (auto it = j.find("recent_files"); it != j.end() && it->is_array()) {
    s->recent_files.clear();
    for (const auto& f : *it)
      if (f.is_string() && s->recent_files.size() < 8)
        s->recent_files.push_back(f.get<std::string>());
  }
  if (auto it = j.find("params_path"); it != j.end() && it->is_string())
    s->params_path = it->get<std::string>();
}

void LoadSettingsFile(const std::string& path, UiState* state) {
  try {
    const nlohmann::json j =
        nlohmann::json::parse(ReadFileText(path), nullptr, /*allow_exceptions=*/false);
    if (!j.is_discarded()) ApplySettingsJson(j, state);
  } catch (const Error&) {
    // missing or unreadable: keep the defaults
  }
}

bool SaveSettingsFile(const std::string& path, const UiState& state) {
  try {
    WriteFileAtomic(path, SettingsToJson(state).dump(2) + "\n");
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace aw::ui
