// The bundled parameter presets: assets/params/NAME.json of the source tree this binary was built
// from, each a partial parameter file applied over the defaults (README, "Presets").
#pragma once

#include <string>
#include <vector>

namespace aw {

// The preset folder (assets/params of the source tree).
std::string PresetDir();

// The path of bundled preset `name`, or "" when there is none: "default" (the full default set,
// not a preset), an empty name, or one with characters outside [a-z0-9_] (no path tricks).
std::string PresetPath(const std::string& name);

// The bundled presets' names, sorted ("default" not among them).
std::vector<std::string> PresetNames();

}  // namespace aw
