// Runs every row of tests/bad_inputs.tsv against the real binary: the exit code must be the
// documented one, the output one line naming the problem, and nothing may crash or hang.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "tests/test_support.hpp"

namespace aw::test {
namespace {

struct Case {
  std::string name, args, message;
  int exit_code = 0;
};

std::vector<Case> LoadCases() {
  std::ifstream in(TestDataDir() + "/bad_inputs.tsv");
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '\t')) cols.push_back(col);
    if (cols.size() != 4) {
      ADD_FAILURE() << "bad_inputs.tsv: expected 4 tab-separated columns: " << line;
      continue;
    }
    cases.push_back({cols[0], cols[1], cols[3], std::stoi(cols[2])});
  }
  return cases;
}

// Fixture files named in the table, made fresh in `dir`.
void MakeFixtures(const std::string& dir) {
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name, std::ios::binary) << text;
  };
  write("not_json.json", "{detect: threshold=3");
  write("empty.json", "");
  write("wrong_type.json", R"({"detect": {"threshold": "high"}})");
  write("out_of_range.json", R"({"detect": {"threshold": 999}})");
  write("unknown_key.json", R"({"detect": {"bogus": 1}})");
  write("duplicate.json", R"({"detect": {"threshold": 10, "threshold": 20}})");
  write("inf.json", R"({"detect": {"threshold": 1e999}})");
  write("many_bad.json", R"({"features": {"lk_levels": 2.5}, "detect": {"bogus": 1}})");
  write("empty.mp4", "");
  write("text.mp4", "this is not a video\n");
  std::string noise(20000, '\0');
  unsigned state = 12345;
  for (char& c : noise) c = static_cast<char>((state = state * 1664525u + 1013904223u) >> 24);
  write("random.mp4", noise);
  std::filesystem::create_directories(dir + "/emptydir");
  // A WAV file: a valid container with one audio stream and no video.
  std::string wav = "RIFF";
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) wav.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  auto u16 = [&](uint16_t v) {
    for (int i = 0; i < 2; ++i) wav.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  const uint32_t samples = 8000;
  u32(36 + samples * 2);
  wav += "WAVEfmt ";
  u32(16);
  u16(1);
  u16(1);
  u32(8000);
  u32(16000);
  u16(2);
  u16(16);
  wav += "data";
  u32(samples * 2);
  wav.append(samples * 2, '\0');
  write("audio.wav", wav);
  // Image folders: two sizes; a broken image among good ones.
  std::filesystem::create_directories(dir + "/mixed");
  cv::imwrite(dir + "/mixed/frame_001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(10)));
  cv::imwrite(dir + "/mixed/frame_002.png", cv::Mat(24, 40, CV_8UC1, cv::Scalar(10)));
  std::filesystem::create_directories(dir + "/broken");
  cv::imwrite(dir + "/broken/frame_001.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(10)));
  write("broken/frame_002.png", "\x89PNG\r\n\x1a\n garbage");
}

std::string Expand(std::string args, const std::string& fixtures, const std::string& out) {
  for (size_t pos; (pos = args.find("{F:")) != std::string::npos;) {
    const size_t end = args.find('}', pos);
    args.replace(pos, end - pos + 1,
                 ShellQuote(fixtures + "/" + args.substr(pos + 3, end - pos - 3)));
  }
  for (size_t pos; (pos = args.find("{OUT}")) != std::string::npos;) args.replace(pos, 5, out);
  return args;
}

TEST(BadInputs, EveryTableRowFailsCleanlyWithItsExitCodeAndMessage) {
  const std::vector<Case> cases = LoadCases();
  ASSERT_GE(cases.size(), 15u);
  TempDir fixtures("bad-inputs");
  MakeFixtures(fixtures.path());
  for (const Case& c : cases) {
    TempDir out("bad-inputs-out");
    const std::string args = Expand(c.args, fixtures.path(), out.path());
    const CommandResult r = RunAerowatch(args);
    SCOPED_TRACE(c.name + ": aerowatch " + args + "\n" + r.output);
    EXPECT_EQ(r.exit_code, c.exit_code);
    EXPECT_NE(r.output.find(c.message), std::string::npos);
    // No crash report, no stack trace.
    EXPECT_EQ(r.output.find("Sanitizer"), std::string::npos);
    EXPECT_EQ(r.output.find("terminate called"), std::string::npos);
    if (c.exit_code != 2) {
      // Exactly one error line, and it carries the message (progress lines may precede it).
      std::vector<std::string> error_lines;
      std::stringstream lines(r.output);
      for (std::string l; std::getline(lines, l);)
        if (l.rfind("aerowatch: error: ", 0) == 0) error_lines.push_back(l);
      ASSERT_EQ(error_lines.size(), 1u);
      EXPECT_NE(error_lines[0].find(c.message), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace aw::test
