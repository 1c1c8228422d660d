// The bundled parameter presets: params/NAME.json of the assets folder (core/common/assets.hpp),
// each a partial parameter file applied over the defaults (README, "Presets").
#pragma once

#include <string>
#include <vector>

namespace aw {

// The preset folder (params/ of the assets folder), or "" when no assets folder is found.
std::string PresetDir();

// The path of bundled preset `name`, or "" when there is none: "default" (the full default set,
// not a preset), an empty name, or one with characters outside [a-z0-9_] (no path tricks).
std::string PresetPath(const std::string& name);

// The bundled presets' names, sorted ("default" not among them).
std::vector<std::string> PresetNames();

}  // namespace aw
