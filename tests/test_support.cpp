#include "tests/test_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/synth/scenario.hpp"
#include "core/synth/synth_clip.hpp"

namespace aw::test {

TempDir::TempDir(const std::string& tag) {
  std::random_device rd;
  const auto base = std::filesystem::temp_directory_path() / "aerowatch-tests";
  std::filesystem::create_directories(base);
  path_ = (base / (tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd()))).string();
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string AerowatchBinary() {
  return AW_BINARY;
}

CommandResult RunAerowatch(const std::string& args) {
  return RunShell(ShellQuote(AW_BINARY) + " " + args);
}

CommandResult RunShell(const std::string& command) {
  CommandResult result;
  const std::string cmd = command + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) result.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.exit_code = 128 + WTERMSIG(status);
  }
  return result;
}

std::string TestDataDir() {
  return AW_TEST_DATA_DIR;
}
std::string SourceDir() {
  return AW_SOURCE_DIR;
}
std::string RealClipsDir() {
  return SourceDir() + "/assets/clips/real";
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << text;
}

void RenderBundledScenario(const std::string& name, const std::string& out_dir, int width_px,
                           int height_px, int max_frames) {
  synth::Scenario s = synth::LoadScenario(SourceDir() + "/assets/scenarios/" + name + ".json");
  s.width_px = width_px;
  s.height_px = height_px;
  synth::SynthOptions so;
  so.out_dir = out_dir;
  so.max_frames = max_frames;
  synth::WriteSyntheticClip(s, so);
}

std::vector<std::filesystem::path> CppSourceFiles(const std::filesystem::path& root) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const auto ext = entry.path().extension().string();
    if (ext == ".hpp" || ext == ".cpp" || ext == ".h" || ext == ".cc")
      files.push_back(entry.path());
  }
  return files;
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  for (char ch : line) {
    if (ch == ',')
      cells.emplace_back();
    else if (ch != '\r')
      cells.back() += ch;
  }
  return cells;
}

std::string WithoutTimingColumns(const std::string& csv_text) {
  std::istringstream in(csv_text);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsvLine(line);
    if (keep.empty())
      for (const std::string& c : cells)
        keep.push_back(c.size() < 3 || c.compare(c.size() - 3, 3, "_ms") != 0);
    for (size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

std::vector<std::map<std::string, std::string>> ReadCsvRecords(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::map<std::string, std::string>> rows;
  if (!std::getline(in, line)) return rows;
  const std::vector<std::string> header = SplitCsvLine(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsvLine(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size(); ++i) row[header[i]] = i < cells.size() ? cells[i] : "";
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace aw::test
