// `aerowatch track` and `info` on damaged copies of the bundled clip: frames lost inside the
// file keep their numbers (gaps flagged decode_error), so the warning stays at its frame.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "tests/test_support.hpp"

namespace aw {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The first warning's frame in DIR/events.json (-1 when none).
int FirstWarningFrame(const std::string& dir) {
  const auto j = nlohmann::json::parse(ReadAll(dir + "/events.json"));
  if (j["warnings"].empty()) return -1;
  return j["warnings"][0]["frame"].get<int>();
}

TEST(DamagedVideo, FramesLostMidFileKeepTheWarningAtItsFrame) {
  test::TempDir dir("damaged_video");
  const std::string clip = test::SourceDir() + "/assets/clips/default/clip.mp4";
  const std::string mkv = dir / "clip.mkv", bad = dir / "bad.mkv";
  const std::string remux =
      "ffmpeg -v error -y -i " + test::ShellQuote(clip) + " -c copy " + test::ShellQuote(mkv);
  ASSERT_EQ(std::system(remux.c_str()), 0) << remux;
  // 4 KiB of seeded random bytes at the middle: the demuxer skips the rest of that cluster.
  std::string bytes = ReadAll(mkv);
  std::mt19937 rng(1);
  for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 4096; ++i)
    bytes[i] = static_cast<char>(rng() & 0xFF);
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << bytes;

  const test::CommandResult info = test::RunAerowatch("info --json " + test::ShellQuote(bad));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const auto j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["frames"], 300);
  EXPECT_GT(j["lost_frames"].get<int>(), 10);

  const std::string out = dir / "out";
  const test::CommandResult r =
      test::RunAerowatch("track " + test::ShellQuote(bad) + " --out " + test::ShellQuote(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The warning comes at the frame it comes at on the undamaged clip, after the lost frames.
  const std::string whole = dir / "whole";
  ASSERT_EQ(
      test::RunAerowatch("track " + test::ShellQuote(clip) + " --out " + test::ShellQuote(whole))
          .exit_code,
      0);
  ASSERT_GT(FirstWarningFrame(whole), 150);
  EXPECT_EQ(FirstWarningFrame(out), FirstWarningFrame(whole)) << r.output;
  const auto rows = test::ReadCsvRecords(out + "/frames.csv");
  ASSERT_EQ(rows.size(), 300u);
  int flagged = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].at("frame"), std::to_string(i + 1));
    if (rows[i].at("decode_error") == "1") ++flagged;
  }
  EXPECT_GE(flagged, j["lost_frames"].get<int>());
  // The summary says how many frames were lost, and that they kept their numbers.
  EXPECT_NE(r.output.find(std::to_string(flagged) + " frames could not be decoded"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace aw
