// Detection measured on the bundled synthetic scenarios (rendered here, first 60 frames, by the
// real `aerowatch synth`), scored by the real `aerowatch eval-detect`.
#include <gtest/gtest.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "core/common/fs_util.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

nlohmann::json RenderDetectEval(const std::string& scenario, const test::TempDir& tmp,
                                const std::string& extra = "") {
  const std::string gt = tmp / scenario, run = tmp / (scenario + "_run");
  const auto s = test::RunAerowatch(
      "synth " + test::ShellQuote(test::SourceDir() + "/assets/scenarios/" + scenario + ".json") +
      " --frames 60 --out " + test::ShellQuote(gt));
  EXPECT_EQ(s.exit_code, 0) << s.output;
  const auto d = test::RunAerowatch("detect " + test::ShellQuote(gt + "/clip.mp4") + " --out " +
                                    test::ShellQuote(run) + " " + extra);
  EXPECT_EQ(d.exit_code, 0) << d.output;
  const auto e =
      test::RunAerowatch("eval-detect --gt " + test::ShellQuote(gt) + " --detections " +
                         test::ShellQuote(run) + " --json " + test::ShellQuote(run + "/eval.json"));
  EXPECT_EQ(e.exit_code, 0) << e.output;
  return nlohmann::json::parse(ReadFileText(run + "/eval.json"));
}

TEST(DetectScenario, BackgroundOnlyTurnHasAccurateHomographyAndFewFalseDetections) {
  test::TempDir tmp("scen_bg");
  const nlohmann::json j = RenderDetectEval("background_only_turn", tmp);
  EXPECT_EQ(j["flagged_fraction"].get<double>(), 0.0);
  EXPECT_LT(j["homography_error_mean_px"].get<double>(), 0.5);
  EXPECT_LE(j["false_per_frame"].get<double>(), 0.5);
}

TEST(DetectScenario, SkyOnlyIsFlaggedNotACrashOrAFullFrameBlob) {
  test::TempDir tmp("scen_sky");
  const nlohmann::json j = RenderDetectEval("sky_only", tmp);
  EXPECT_GT(j["flagged_fraction"].get<double>(), 0.95);
  EXPECT_EQ(j["frames"], 60);
  // No detection covers a large part of the frame.
  const std::string dets = ReadFileText(tmp / "sky_only_run/detections.csv");
  std::istringstream in(dets);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    double f, x, y, w, h;
    char c;
    std::istringstream ls(line);
    ls >> f >> c >> x >> c >> y >> c >> w >> c >> h;
    EXPECT_LT(w * h, 0.05 * 640 * 480) << line;
  }
}

}  // namespace
}  // namespace aw
