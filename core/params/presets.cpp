#include "core/params/presets.hpp"

#include <algorithm>
#include <filesystem>

#include "core/common/assets.hpp"

namespace aw {

namespace fs = std::filesystem;

std::string PresetDir() {
  const std::string assets = FindAssetsDir();
  return assets.empty() ? "" : assets + "/params";
}

std::string PresetPath(const std::string& name) {
  if (name.empty() || name == "default" ||
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    return "";
  const std::string dir = PresetDir();
  if (dir.empty()) return "";
  const std::string path = dir + "/" + name + ".json";
  std::error_code ec;
  return fs::is_regular_file(path, ec) ? path : "";
}

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  const std::string dir = PresetDir();
  if (dir.empty()) return names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".json" && !PresetPath(it->path().stem().string()).empty())
      names.push_back(it->path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace aw
