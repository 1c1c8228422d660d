#include "core/common/assets.hpp"

#include <cstdlib>
#include <filesystem>

#include "core/common/error.hpp"

namespace aw {

namespace fs = std::filesystem;

namespace {

std::string& Override() {
  static std::string dir;
  return dir;
}

bool IsDir(const std::string& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

}  // namespace

void SetAssetsDir(const std::string& dir) {
  if (!IsDir(dir)) throw Error(ExitCode::kUsage, "--assets: '" + dir + "' is not a folder");
  Override() = fs::absolute(dir).lexically_normal().string();
  ::setenv("AEROWATCH_ASSETS", Override().c_str(), 1);
}

std::vector<std::string> AssetsCandidates() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path();
  return {(dir / ".." / "share" / "aerowatch" / "assets").lexically_normal().string(),
          (dir / "share" / "aerowatch" / "assets").lexically_normal().string()};
}

std::string FindAssetsDir() {
  if (!Override().empty()) return Override();
  const char* env = std::getenv("AEROWATCH_ASSETS");
  if (env != nullptr && *env != '\0') {
    if (!IsDir(env))
      throw Error(ExitCode::kInputError,
                  std::string("AEROWATCH_ASSETS: '") + env + "' is not a folder");
    return env;
  }
  for (const std::string& c : AssetsCandidates())
    if (IsDir(c)) return c;
  return "";
}

std::string AssetsDir() {
  const std::string dir = FindAssetsDir();
  if (!dir.empty()) return dir;
  std::string looked;
  for (const std::string& c : AssetsCandidates()) looked += (looked.empty() ? "" : ", ") + c;
  throw Error(ExitCode::kInputError, "no assets folder (looked in " + looked +
                                         "): give --assets DIR or set AEROWATCH_ASSETS");
}

}  // namespace aw
