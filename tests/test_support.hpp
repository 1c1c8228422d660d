// Helpers shared by the test suites: scratch folders, running the real binary, paths.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace aw::test {

// A fresh empty folder under the build's temp area, removed when the object dies.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

struct CommandResult {
  int exit_code = -1;  // the process exit status (128+N when killed by signal N)
  std::string output;  // stdout and stderr, interleaved
};

// Runs `aerowatch ARGS` (ARGS already shell-quoted where needed) and captures its output.
CommandResult RunAerowatch(const std::string& args);
// The path of the aerowatch binary the tests run.
std::string AerowatchBinary();
// Runs a /bin/sh command line and captures its stdout and stderr the same way.
CommandResult RunShell(const std::string& command);

// Quotes a string for /bin/sh.
std::string ShellQuote(const std::string& s);

// tests/ source folder, the repository root, and the real clips (assets/clips/real).
std::string TestDataDir();
std::string SourceDir();
std::string RealClipsDir();

// Writes `text` to `path`, creating its parent folders (test fixtures; no atomic rename).
void WriteTextFile(const std::string& path, const std::string& text);

// Renders the bundled scenario assets/scenarios/NAME.json at WIDTH_PX x HEIGHT_PX, its first
// MAX_FRAMES frames, into OUT_DIR (clip.mp4 beside its ground truth, as `aerowatch synth` does).
void RenderBundledScenario(const std::string& name, const std::string& out_dir, int width_px,
                           int height_px, int max_frames);

// Every C++ source or header (.cpp, .hpp, .cc, .h) under root, recursively, in directory order.
std::vector<std::filesystem::path> CppSourceFiles(const std::filesystem::path& root);

// The cells of one CSV line without quoting, empty ones (a trailing one too) kept as "".
std::vector<std::string> SplitCsvLine(const std::string& line);
// A CSV text without its *_ms columns (wall-clock stage times differ from run to run).
std::string WithoutTimingColumns(const std::string& csv_text);
// The rows of a CSV file with a header line (no quoting), each as column name -> cell; a row
// shorter than the header reads "" for the missing cells. Empty when the file is missing.
std::vector<std::map<std::string, std::string>> ReadCsvRecords(const std::string& path);

}  // namespace aw::test
