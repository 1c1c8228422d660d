// SIGINT/SIGTERM during `aerowatch track` and `detect`: the run stops at the next frame, writes
// what it computed as a complete set (every file, the frames so far) and exits 6 as a truncated
// input does, leaving no temporary file; a later run into the folder removes the temporaries of
// processes that have died and keeps every other file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/common/fs_util.hpp"
#include "core/common/live_temporaries.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;

std::string BundledClip() {
  return test::SourceDir() + "/assets/clips/default/clip.mp4";
}

int TemporaryFiles(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

// Starts `aerowatch ARGS` in the background, waits until its run has started (its frames.csv
// temporary exists), holds it (SIGSTOP) so that it cannot finish meanwhile, sends `sig`, lets it
// go on, and returns its exit status and output.
test::CommandResult Interrupt(const std::string& args, const std::string& out,
                              const std::string& sig) {
  const std::string q = test::ShellQuote(out);
  return test::RunShell(
      // A background job of a shell without job control starts with SIGINT ignored: undone.
      "mkdir -p " + q + "; env --default-signal=INT " + test::ShellQuote(test::AerowatchBinary()) +
      " " + args + " 2>" + q +
      "/stderr.txt & pid=$!; "
      "i=0; while [ ! -e " +
      q +
      "/frames.csv.tmp.$pid ] && [ $i -lt 6000 ]; do sleep 0.01; i=$((i+1)); done; "
      "kill -STOP $pid; kill -" +
      sig + " $pid; kill -CONT $pid; wait $pid; echo rc=$?; cat " + q + "/stderr.txt");
}

int CsvRows(const std::string& path) {
  return static_cast<int>(test::ReadCsvRecords(path).size());
}

TEST(Signals, SigintDuringTrackWritesTheFramesSoFarAsACompleteSetAndExits6) {
  test::TempDir dir("signal_track");
  const std::string out = dir / "out";
  const test::CommandResult r = Interrupt(
      "track " + test::ShellQuote(BundledClip()) + " --out " + test::ShellQuote(out), out, "INT");
  ASSERT_NE(r.output.find("rc=6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("interrupted by SIGINT: stopped after frame "), std::string::npos)
      << r.output;
  for (const char* f : {"tracks.csv", "events.json", "frames.csv"})
    EXPECT_TRUE(fs::is_regular_file(out + "/" + f)) << f;
  EXPECT_EQ(TemporaryFiles(out), 0);
  const int frames = CsvRows(out + "/frames.csv");
  EXPECT_LT(frames, 300);  // stopped early
  EXPECT_NE(r.output.find("stopped after frame " + std::to_string(frames) + ";"), std::string::npos)
      << r.output;
  // events.json counts the same frames.
  EXPECT_NE(ReadFileText(out + "/events.json").find("\"frames\": " + std::to_string(frames)),
            std::string::npos);
}

TEST(Signals, SigtermDuringDetectWritesTheFramesSoFarAndExits6) {
  test::TempDir dir("signal_detect");
  const std::string out = dir / "out";
  const test::CommandResult r = Interrupt(
      "detect " + test::ShellQuote(BundledClip()) + " --out " + test::ShellQuote(out), out, "TERM");
  ASSERT_NE(r.output.find("rc=6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("interrupted by SIGTERM"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_regular_file(out + "/frames.csv"));
  EXPECT_TRUE(fs::is_regular_file(out + "/detections.csv"));
  EXPECT_EQ(TemporaryFiles(out), 0);
  EXPECT_LT(CsvRows(out + "/frames.csv"), 300);
}

TEST(Signals, ARunRemovesTheTemporariesOfDeadProcessesOnly) {
  test::TempDir dir("signal_stale");
  // A process that has ended: its pid names no process any more.
  const test::CommandResult dead = test::RunShell("sh -c 'echo $$'");
  const std::string dead_pid = dead.output.substr(0, dead.output.find('\n'));
  const std::string live_pid = std::to_string(::getpid());
  const std::string stale = dir / ("tracks.csv.tmp." + dead_pid);
  const std::string live = dir / ("frames.csv.tmp." + live_pid);
  const std::string other = dir / "notes.tmp.txt";
  for (const std::string& p : {stale, live, other}) std::ofstream(p) << "x";
  EXPECT_EQ(RemoveStaleTemporaries(dir.path()), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  // `track` does it for its --out folder.
  std::ofstream(stale) << "x";
  const std::string fixture = test::TestDataDir() + "/data/track_scenarios/bird_only";
  const test::CommandResult r =
      test::RunAerowatch("track x --from-detect " + test::ShellQuote(fixture) + " --out " +
                         test::ShellQuote(dir.path()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
}

}  // namespace
}  // namespace aw
