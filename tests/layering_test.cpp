// core/ must stay free of GL, GLFW, ImGui and OSMesa: the GUI, the CLI and the headless report
// all stand on it, and a GL header there would tie the core to one of the two GL libraries.
//
// core/'s modules (its first-level folders) form a strict order, bottom to top: a module may
// include its own headers and those of modules on lower levels, never one on its own level or
// above, so no two modules depend on each other (kModuleOrder below).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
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
  for (const std::filesystem::path& file : aw::test::CppSourceFiles(root)) {
    std::ifstream in(file);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (IsForbidden(IncludedHeader(line)))
        hits.push_back(file.string() + ":" + std::to_string(n) + ": " + line);
    }
  }
  return hits;
}

// core/'s modules, bottom level first. Modules on one level are independent of each other.
//   common   errors, files, statistics (the standard library only)
//   io       generic readers and writers (CSV, JSON, MOT rows)
//   types    values shared by the stages: FrameResult, Detection, ImagePool, parameter descriptors
//   video .. detect            the frame-local stages (§II of the paper)
//   tbd, warning               track-before-detect, the warning decision
//   params   the set of every stage's parameters, presets, params files
//   track    the track manager and filter (§III)
//   pipeline the frame-local pipeline and the batch drivers over it
//   synth    synthetic scenes;  eval  metrics and the evaluation suite
//   run      running the tracker over a clip and writing its files
//   bench    the benchmark;  sweep  parameter sweeps
const std::vector<std::vector<std::string>> kModuleOrder = {
    {"common"},   {"io"},         {"types"},    {"video"},
    {"features"}, {"homography"}, {"detect"},   {"tbd", "warning"},
    {"params"},   {"track"},      {"pipeline"}, {"synth"},
    {"eval"},     {"run"},        {"bench"},    {"sweep"}};

std::map<std::string, int> ModuleLevels() {
  std::map<std::string, int> level;
  for (size_t i = 0; i < kModuleOrder.size(); ++i)
    for (const auto& m : kModuleOrder[i]) level[m] = static_cast<int>(i);
  return level;
}

// The module of a path relative to core/ ("detect/detector.hpp" -> "detect"); "" for a file
// directly in core/.
std::string ModuleOf(const std::string& rel) {
  const size_t slash = rel.find('/');
  return slash == std::string::npos ? "" : rel.substr(0, slash);
}

// Every #include "core/..." under root (a core/ tree) that breaks kModuleOrder, as
// "FILE:LINE: why". A file outside every module, or a module missing from the order, is one too.
std::vector<std::string> LayeringViolations(const std::filesystem::path& root) {
  const auto level = ModuleLevels();
  std::vector<std::string> hits;
  for (const std::filesystem::path& file : aw::test::CppSourceFiles(root)) {
    const std::string rel = std::filesystem::relative(file, root).generic_string();
    const std::string from = ModuleOf(rel);
    const auto from_it = level.find(from);
    if (from_it == level.end()) {
      hits.push_back(file.string() + ":1: module '" + from +
                     "' is not in the module order (tests/layering_test.cpp)");
      continue;
    }
    std::ifstream in(file);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      const std::string header = IncludedHeader(line);
      if (header.rfind("core/", 0) != 0) continue;
      const std::string to = ModuleOf(header.substr(5));
      if (to == from) continue;
      const auto to_it = level.find(to);
      const std::string where = file.string() + ":" + std::to_string(n) + ": ";
      if (to_it == level.end())
        hits.push_back(where + "includes '" + header + "' of a module not in the order");
      else if (to_it->second >= from_it->second)
        hits.push_back(where + from + " includes " + header + ", but " + to + " is " +
                       (to_it->second == from_it->second ? "on the same level" : "above it"));
    }
  }
  return hits;
}

TEST(Layering, CoreModulesIncludeOnlyModulesBelowThem) {
  const auto core = std::filesystem::path(aw::test::SourceDir()) / "core";
  ASSERT_TRUE(std::filesystem::is_directory(core));
  const auto hits = LayeringViolations(core);
  std::string report;
  for (const auto& h : hits) report += h + "\n";
  EXPECT_TRUE(hits.empty()) << report;
}

TEST(Layering, OrderCheckReportsUpwardSameLevelAndUnknownIncludesWithTheirLine) {
  aw::test::TempDir tmp("layering_order");
  const std::filesystem::path dir = tmp.path();
  std::filesystem::create_directories(dir / "detect");
  std::filesystem::create_directories(dir / "tbd");
  std::filesystem::create_directories(dir / "warning");
  std::filesystem::create_directories(dir / "gadgets");
  // Downward and own-module includes are fine; a commented-out include is no include.
  std::ofstream(dir / "detect" / "ok.cpp")
      << "#include \"core/detect/ok.hpp\"\n#include \"core/types/frame_result.hpp\"\n"
         "// #include \"core/track/tracker.hpp\"\n";
  std::ofstream(dir / "detect" / "up.cpp")
      << "#include <vector>\n\n#include \"core/pipeline/pipeline.hpp\"\n";
  std::ofstream(dir / "warning" / "peer.hpp") << "#pragma once\n#include \"core/tbd/tbd.hpp\"\n";
  std::ofstream(dir / "tbd" / "stray.hpp") << "  #  include \"core/nowhere/x.hpp\"\n";
  std::ofstream(dir / "gadgets" / "g.hpp") << "#pragma once\n";
  auto hits = LayeringViolations(dir);
  std::sort(hits.begin(), hits.end());
  ASSERT_EQ(hits.size(), 4u);
  const std::string base = dir.string();
  EXPECT_EQ(hits[0].rfind(base + "/detect/up.cpp:3: detect includes core/pipeline/", 0), 0u)
      << hits[0];
  EXPECT_NE(hits[0].find("above it"), std::string::npos) << hits[0];
  EXPECT_EQ(
      hits[1].rfind(base + "/gadgets/g.hpp:1: module 'gadgets' is not in the module order", 0), 0u)
      << hits[1];
  EXPECT_EQ(hits[2].rfind(base + "/tbd/stray.hpp:1: includes 'core/nowhere/x.hpp'", 0), 0u)
      << hits[2];
  EXPECT_EQ(hits[3].rfind(base + "/warning/peer.hpp:2: warning includes core/tbd/tbd.hpp", 0), 0u)
      << hits[3];
  EXPECT_NE(hits[3].find("same level"), std::string::npos) << hits[3];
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
