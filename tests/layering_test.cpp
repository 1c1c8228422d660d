// core/ must stay free of GL, GLFW, ImGui and OSMesa: the GUI, the CLI and the headless report
// all stand on it, and a GL header there would tie the core to one of the two GL libraries.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/test_support.hpp"

namespace {

// The header named by an #include line, or "" when the line is not one.
std::string IncludedHeader(const std::string& line) {
  size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos || line[i] != '#') return "";
  i = line.find_first_not_of(" \t", i + 1);
  if (i == std::string::npos || line.compare(i, 7, "include") != 0) return "";
  i = line.find_first_of("<\"", i + 7);
  if (i == std::string::npos) return "";
  const size_t end = line.find_first_of(">\"", i + 1);
  return end == std::string::npos ? "" : line.substr(i + 1, end - i - 1);
}

bool IsForbidden(std::string header) {
  for (char& c : header) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* prefix : {"gl/", "glfw/", "imgui", "backends/", "osmesa", "gles", "egl/"})
    if (header.rfind(prefix, 0) == 0) return true;
  return false;
}

std::vector<std::string> ForbiddenIncludes(const std::filesystem::path& root) {
  std::vector<std::string> hits;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const auto ext = entry.path().extension().string();
    if (ext != ".hpp" && ext != ".cpp" && ext != ".h" && ext != ".cc") continue;
    std::ifstream in(entry.path());
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (IsForbidden(IncludedHeader(line)))
        hits.push_back(entry.path().string() + ":" + std::to_string(n) + ": " + line);
    }
  }
  return hits;
}

TEST(Layering, CoreIncludesNoGlGlfwImguiOrOsmesaHeader) {
  const auto core = std::filesystem::path(aw::test::SourceDir()) / "core";
  ASSERT_TRUE(std::filesystem::is_directory(core));
  const auto hits = ForbiddenIncludes(core);
  std::string report;
  for (const auto& h : hits) report += h + "\n";
  EXPECT_TRUE(hits.empty()) << report;
}

TEST(Layering, DetectorFindsAForbiddenInclude) {
  aw::test::TempDir dir("layering");
  std::ofstream(dir / "bad.hpp") << "#pragma once\n  #include <GLFW/glfw3.h>\n";
  std::ofstream(dir / "also_bad.cpp") << "#include \"imgui.h\"\n";
  std::ofstream(dir / "fine.cpp") << "#include <opencv2/core.hpp>\n// #include <GL/gl.h> no\n";
  EXPECT_EQ(ForbiddenIncludes(dir.path()).size(), 2u);
}

}  // namespace
