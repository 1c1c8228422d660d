// `aerowatch eval-suite` keeps each clip's detections with the detection parameters that made
// them (detect_params.txt) and reuses them only for the same parameters: a --set that changes a
// detection stage detects again, and a configuration whose overrides change a detection stage
// (paper: homography.fallback_model=off) gets detections of its own.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/fs_util.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

int DataRows(const std::string& csv) {
  const std::string text = ReadFileText(csv);
  int lines = 0;
  for (char ch : text) lines += ch == '\n';
  return lines - 1;  // the header
}

// A short, small render of crossing_only placed where eval-suite looks for its render in
// DIR/suite; returns the eval-suite arguments that evaluate it there.
std::string CrossingOnlySuite(const test::TempDir& dir, int frames = 40) {
  test::RenderBundledScenario("crossing_only", dir / "suite/scenes/crossing_only", 320, 240,
                              frames);
  return "eval-suite --out " + test::ShellQuote(dir / "suite") + " --scenario crossing_only";
}

TEST(EvalSuiteCli, DetectionsAreReusedOnlyForTheParametersThatMadeThem) {
  test::TempDir dir("eval_suite_cli");
  const std::string args = CrossingOnlySuite(dir);

  const test::CommandResult first = test::RunAerowatch(args + " --config paper default");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(first.output.find("rendering"), std::string::npos) << first.output;
  const std::string base_key = ReadFileText(dir / "suite/detect/crossing_only/detect_params.txt");
  EXPECT_NE(base_key.find("homography.fallback_model=similarity\n"), std::string::npos);
  EXPECT_NE(base_key.find("detect.threshold_mode="), std::string::npos);
  EXPECT_EQ(base_key.find("track."), std::string::npos) << "tracking does not decide detections";
  const std::string paper_key =
      ReadFileText(dir / "suite/detect-paper/crossing_only/detect_params.txt");
  EXPECT_NE(paper_key.find("homography.fallback_model=off\n"), std::string::npos);
  const int base_rows = DataRows(dir / "suite/detect/crossing_only/detections.csv");
  ASSERT_GT(base_rows, 0) << "the crossing aircraft is detected";

  // Same parameters: reused, nothing detected again.
  const test::CommandResult again = test::RunAerowatch(args + " --config default");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output.find("detecting again"), std::string::npos) << again.output;

  // A detection parameter changed: detected again with it (no blob is this large).
  const test::CommandResult changed = test::RunAerowatch(
      args + " --config default --set detect.min_area_px=90000 --set detect.max_area_px=100000");
  ASSERT_EQ(changed.exit_code, 0) << changed.output;
  EXPECT_NE(changed.output.find("detecting again"), std::string::npos) << changed.output;
  EXPECT_EQ(DataRows(dir / "suite/detect/crossing_only/detections.csv"), 0);
  EXPECT_NE(ReadFileText(dir / "suite/detect/crossing_only/detect_params.txt")
                .find("detect.min_area_px=90000\n"),
            std::string::npos);

  // A tracking parameter changed: the detections stay.
  const test::CommandResult tracking = test::RunAerowatch(
      args +
      " --config default --set detect.min_area_px=90000 --set detect.max_area_px=100000 "
      "--set track.min_area_growth=0.5");
  ASSERT_EQ(tracking.exit_code, 0) << tracking.output;
  EXPECT_EQ(tracking.output.find("detecting again"), std::string::npos) << tracking.output;
}

// With --real, each real clip's row ends with how many tracks it warned (the warnings of its
// events.json, counted: its ground truth does not say which objects approach) and how many of
// those are on no ground-truth object (clutter), as its eval.json says.
TEST(EvalSuiteCli, RealClipRowsCountTheirWarnings) {
  ASSERT_TRUE(std::filesystem::is_directory(test::RealClipsDir())) << test::RealClipsDir();
  test::TempDir dir("eval_suite_real");
  const test::CommandResult r =
      test::RunAerowatch(CrossingOnlySuite(dir) + " --real --config default");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream lines(r.output);
  std::string line;
  int rows = 0;
  bool header = false;
  while (std::getline(lines, line)) {
    if (line.rfind("clip", 0) == 0 && line.find("ids/object") != std::string::npos)
      header = line.find("warnings  clutter") != std::string::npos;
    if (line.rfind("real/", 0) != 0) continue;
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string t; fields >> t;) f.push_back(t);
    if (f.size() == 1) continue;  // the clip's name alone: progress, on stderr
    ASSERT_EQ(f.size(), 9u) << line;
    const std::string events = ReadFileText(dir / ("suite/runs/default/" + f[0] + "/events.json"));
    const nlohmann::json eval =
        nlohmann::json::parse(ReadFileText(dir / ("suite/runs/default/" + f[0] + "/eval.json")));
    int warned = 0;
    for (size_t at = events.find("\"track_id\""); at != std::string::npos;
         at = events.find("\"track_id\"", at + 1))
      ++warned;
    EXPECT_EQ(f[7], std::to_string(warned)) << line;
    EXPECT_EQ(f[8], std::to_string(eval["warnings_on_clutter"].get<int>())) << line;
    EXPECT_EQ(eval["warnings_on_objects"].get<int>() + eval["warnings_on_clutter"].get<int>(),
              warned)
        << line;
    ++rows;
  }
  EXPECT_TRUE(header) << r.output;
  EXPECT_GE(rows, 1) << r.output;
}

// A bundled preset is a configuration by its name (assets/params/NAME.json over the defaults):
// its detection parameters get detections of their own, its row is named after it and lines up
// with the others, and an unknown name is refused with the presets listed.
TEST(EvalSuiteCli, BundledPresetIsAConfiguration) {
  test::TempDir dir("eval_suite_preset");
  const std::string args = CrossingOnlySuite(dir);
  const test::CommandResult r = test::RunAerowatch(args + " --config default plain_erosion");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(ReadFileText(dir / "suite/detect-plain_erosion/crossing_only/detect_params.txt")
                .find("detect.erode_reconstruct=false\n"),
            std::string::npos);
  EXPECT_NE(ReadFileText(dir / "suite/detect/crossing_only/detect_params.txt")
                .find("detect.erode_reconstruct=true\n"),
            std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "suite/runs/plain_erosion/crossing_only/tracks.csv"));
  std::istringstream lines(ReadFileText(dir / "suite/table.txt"));
  std::string line;
  std::vector<size_t> warned_at;  // column of "warned" / of each row's third field
  while (std::getline(lines, line)) {
    if (line.rfind("clip", 0) == 0) warned_at.push_back(line.find("warned"));
    if (line.rfind("crossing_only ", 0) != 0) continue;
    const size_t cfg = line.find_first_not_of(' ', line.find(' '));
    warned_at.push_back(line.find_first_not_of(' ', line.find(' ', cfg)));
    if (warned_at.size() == 3) {
      EXPECT_EQ(line.substr(cfg, 13), "plain_erosion") << line;
    }
  }
  ASSERT_EQ(warned_at.size(), 3u);
  EXPECT_EQ(warned_at[1], warned_at[0]);
  EXPECT_EQ(warned_at[2], warned_at[0]);

  const test::CommandResult bad = test::RunAerowatch(args + " --config plain_eros");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("unknown configuration 'plain_eros'"), std::string::npos);
  EXPECT_NE(bad.output.find("feature_homography|paper|plain_erosion"), std::string::npos)
      << bad.output;
}

// --set applies over every configuration's profile, as with `track --config NAME --set ...`:
// plain_erosion with its one detection key set back detects as the defaults do.
TEST(EvalSuiteCli, SetAppliesOverEveryConfigurationsProfile) {
  test::TempDir dir("eval_suite_set");
  const std::string args = CrossingOnlySuite(dir);
  const test::CommandResult r = test::RunAerowatch(
      args + " --config default plain_erosion --set detect.erode_reconstruct=true");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "suite/detect-plain_erosion"));
  EXPECT_NE(ReadFileText(dir / "suite/detect/crossing_only/detect_params.txt")
                .find("detect.erode_reconstruct=true\n"),
            std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "suite/runs/plain_erosion/crossing_only/tracks.csv"));
}

// --seeds renders each scenario again with every seed given (its own seed is not rendered
// twice), scores each render in its own row, and summarises the scenario over all its renders.
TEST(EvalSuiteCli, SeedsRenderEachScenarioAgainAndSummariseItsRenders) {
  test::TempDir dir("eval_suite_seeds");
  // The scenario's own render, short and small; the seed 7 render is eval-suite's own.
  test::RenderBundledScenario("sky_only", dir / "suite/scenes/sky_only", 320, 240, 20);
  const std::string own_seed = std::to_string(
      nlohmann::json::parse(ReadFileText(dir / "suite/scenes/sky_only/gt_objects.json"))["seed"]
          .get<unsigned long long>());
  const test::CommandResult r =
      test::RunAerowatch("eval-suite --out " + test::ShellQuote(dir / "suite") +
                         " --scenario sky_only --config default --seeds 7 " + own_seed + " 7");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rendering sky_only@7"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("rendering sky_only\n"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / ("suite/scenes/sky_only@" + own_seed)));
  EXPECT_EQ(
      nlohmann::json::parse(ReadFileText(dir / "suite/scenes/sky_only@7/gt_objects.json"))["seed"],
      7);
  EXPECT_TRUE(std::filesystem::exists(dir / "suite/runs/default/sky_only@7/tracks.csv"));
  std::istringstream lines(ReadFileText(dir / "suite/table.txt"));
  std::string line;
  int rows = 0, summary_heads = 0;
  std::string summary;
  while (std::getline(lines, line)) {
    if (line.rfind("sky_only ", 0) == 0 || line.rfind("sky_only@7 ", 0) == 0) ++rows;
    if (line.rfind("scenario (all renders)", 0) == 0) summary_heads = 1;
    if (summary_heads && line.rfind("sky_only ", 0) == 0) summary = line;
  }
  EXPECT_EQ(rows, 3) << "two render rows and one summary row";
  std::istringstream fields(summary);
  std::string scenario, config, renders, warned;
  fields >> scenario >> config >> renders >> warned;
  EXPECT_EQ(config, "default") << summary;
  EXPECT_EQ(renders, "2") << summary;
  EXPECT_EQ(warned, "n/a") << summary;  // sky_only has no approaching aircraft
}

// --perturb K runs each configuration again with K other RANSAC seeds, as configurations
// NAME~1..NAME~K with detections of their own: the rows a change of parameters is judged against.
TEST(EvalSuiteCli, PerturbRunsEachConfigurationWithOtherRansacSeeds) {
  test::TempDir dir("eval_suite_perturb");
  const std::string args = CrossingOnlySuite(dir, 30);
  const test::CommandResult r = test::RunAerowatch(args + " --config default paper --perturb 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto seed_line = [&](const std::string& detect_dir) {
    const std::string text =
        ReadFileText(dir / ("suite/" + detect_dir + "/crossing_only/detect_params.txt"));
    const size_t at = text.find("homography.seed=");
    return at == std::string::npos ? std::string() : text.substr(at, text.find('\n', at) - at);
  };
  EXPECT_EQ(seed_line("detect"), "homography.seed=1");
  EXPECT_EQ(seed_line("detect-default~1"), "homography.seed=2");
  EXPECT_EQ(seed_line("detect-default~2"), "homography.seed=3");
  EXPECT_EQ(seed_line("detect-paper~2"), "homography.seed=3");
  std::istringstream lines(ReadFileText(dir / "suite/table.txt"));
  std::string line;
  std::vector<std::string> configs;
  while (std::getline(lines, line)) {
    if (line.rfind("crossing_only ", 0) != 0) continue;
    std::istringstream fields(line);
    std::string clip, config;
    fields >> clip >> config;
    configs.push_back(config);
  }
  EXPECT_EQ(configs, (std::vector<std::string>{"default", "default~1", "default~2", "paper",
                                               "paper~1", "paper~2"}));
  EXPECT_EQ(test::RunAerowatch(args + " --config default --perturb 21").exit_code, 2);
}

}  // namespace
}  // namespace aw
