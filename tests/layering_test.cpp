// core/ must stay free of GL, GLFW, ImGui and OSMesa: the GUI, the CLI and the headless report
// all stand on it, and a GL header there would tie the core to one of the two GL libraries.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "tests/test_support.hpp"

namespace {

std::vector<std::string> ForbiddenIncludes(const std::filesystem::path& root) {
  const std::regex forbidden(
      R"(^\s*#\s*include\s*[<"](GL/|GLFW/|imgui|backends/|OSMesa|osmesa|GLES|EGL/)[^>"]*[>"])",
      std::regex::icase);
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
      if (std::regex_search(line, forbidden))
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
