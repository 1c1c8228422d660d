// The tool's own settings file (beside imgui.ini): layers, opacities, playback speed,
// side-by-side, recent files, the last parameter file. Read at start, written at exit.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "ui/ui_state.hpp"

namespace aw::ui {

nlohmann::json SettingsToJson(const UiState& state);
// Applies what it recognises; ignores unknown or malformed entries (a settings file from another
// version must never stop the tool).
void ApplySettingsJson(const nlohmann::json& j, UiState* state);

// File helpers: Load leaves *state alone when the file is missing or unreadable; Save writes
// atomically and returns false (no throw) when it cannot.
void LoadSettingsFile(const std::string& path, UiState* state);
bool SaveSettingsFile(const std::string& path, const UiState& state);

}  // namespace aw::ui
