// Scenario-level tests of the tracker and the warning decision with the shipped defaults, on
// cached detection runs of every bundled scenario (tests/data/track_scenarios/<name>/: the
// `detect` frames.csv + detections.csv of the rendered clip, and its ground truth; refreshed by
// scripts/track-fixtures.sh). Rendering and detection are not rerun here, so the suite takes
// well under a second even under ASan; what is tested is everything downstream of detection.
//
// Approach scenarios (short range): every approaching aircraft is warned, with no false warning;
// how early is judged over sampled sets (tests/sampled_set_test.cpp), not on single renders.
// Non-approach scenarios: no warning at all.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/common/fs_util.hpp"
#include "core/eval/track_eval.hpp"
#include "core/params/params_io.hpp"
#include "core/run/track_run.hpp"
#include "test_support.hpp"

namespace aw {
namespace {

namespace fs = std::filesystem;

// root: tests/data/track_scenarios (the defaults' detection), or track_scenarios_PRESET.
std::string FixtureDir(const std::string& name, const std::string& root = "track_scenarios") {
  return test::SourceDir() + "/tests/data/" + root + "/" + name;
}

struct ScenarioRun {
  RunEvaluation eval;
  std::vector<GtObject> objects;
  std::vector<MotRow> gt;
  std::vector<DetectionRow> dets;
  std::vector<DetectionRow> weak;  // the fixture's weak candidates (none in most)
  double fps = 30;
  size_t warnings = 0;  // tracks that warned
};

// use_weak: track with the fixture's weak candidates (when it has any).
ScenarioRun RunScenario(const std::string& name, const Params& params = Params{},
                        const std::string& root = "track_scenarios", bool use_weak = true) {
  const std::string fix = FixtureDir(name, root);
  ScenarioRun s;
  std::vector<FrameRow> frames;
  cv::Size frame_size_px;
  ReadDetectRun(fix, &frames, &s.dets, &s.weak, &frame_size_px);
  TrackRecorder rec;
  rec.events.video = name;
  RunTrackOnDetections(frames, s.dets, params, &rec, use_weak ? &s.weak : nullptr, frame_size_px);
  test::TempDir dir("track_scenario_" + name);
  const std::string run = dir / "run";
  EnsureOutputDir(run);
  WriteTrackOutputs(run, frames, rec);
  s.eval = EvaluateRunDirs(fix, run);
  s.objects = ReadGtObjects(fix + "/gt_objects.json");
  s.gt = ReadMotCsv(fix + "/gt.csv");
  if (rec.events.fps > 0) s.fps = rec.events.fps;
  s.warnings = rec.events.warnings.size();
  return s;
}

class ApproachScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(ApproachScenario, EveryApproachingAircraftWarnedWithNoFalseWarning) {
  const ScenarioRun s = RunScenario(GetParam());
  ASSERT_GT(s.eval.events.approaching, 0);
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  for (const ObjectEventResult& r : s.eval.events.objects) {
    if (!r.approaching) continue;
    EXPECT_TRUE(r.warned) << GetParam() << " object " << r.gt_id << " not warned";
    if (r.warned)
      std::printf("%s object %d: warning %.2f s before closest approach\n", GetParam(), r.gt_id,
                  r.time_to_closest_at_warning_s);
  }
}

// turning_approach_720p: the target (a 260 px wide aircraft at the end) is only ever detected as
// pieces; the tracks on its pieces warn and count as warnings of the aircraft (EvaluateEvents: a
// track box inside the object's box is on that object).
INSTANTIATE_TEST_SUITE_P(ShortRange, ApproachScenario,
                         ::testing::Values("paper_head_on_circle", "sky_dominant",
                                           "approach_with_crossing", "exposure_flicker",
                                           "heavy_shake", "turning_approach_720p"));

// The bundled clip (assets/clips/default is approach_with_crossing; its fixture is the
// detection run of that clip): the shipped default gives exactly one warning there, on the
// approaching aircraft, so the README's quick start reports "1 warning" and the target's
// track is not re-born and warned twice.
TEST(BundledClip, DefaultWarnsOnceOnTheApproachingAircraft) {
  const ScenarioRun s = RunScenario("approach_with_crossing");
  EXPECT_EQ(s.warnings, 1u);
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  ASSERT_EQ(s.eval.events.approaching, 1);
  EXPECT_EQ(s.eval.events.approaching_warned, 1);
}

class NonApproachScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(NonApproachScenario, NoWarning) {
  const ScenarioRun s = RunScenario(GetParam());
  EXPECT_EQ(s.eval.events.approaching, 0);
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  EXPECT_EQ(s.warnings, 0u) << "warnings on a scenario with no approaching aircraft";
}

INSTANTIATE_TEST_SUITE_P(Scenarios, NonApproachScenario,
                         ::testing::Values("crossing_only", "receding_only", "bird_only",
                                           "ground_vehicle_only", "background_only_turn",
                                           "sky_only"));

// An object entering at the image edge: its detection box stops a few pixels short of the edge
// while more of the object comes in, which reads as growth unless those sides count as clipped
// (collision.edge_margin_px). crossing_only rendered with seed 202 (fixture crossing_only@202,
// as eval-suite --seeds 202 renders it) has such an entry.
TEST(CrossingOnly, AnObjectEnteringAtTheEdgeIsNotWarned) {
  Params p;
  EXPECT_EQ(RunScenario("crossing_only@202", p).warnings, 0u);
  EXPECT_EQ(RunScenario("crossing_only", p).warnings, 0u);
}

// Tracks scenario `name` with preset assets/params/PRESET.json on the detection run made with
// it (tests/data/track_scenarios_PRESET, from scripts/track-fixtures.sh --preset PRESET).
ScenarioRun RunPreset(const std::string& name, const std::string& preset) {
  return RunScenario(name, LoadParamsFile(test::SourceDir() + "/assets/params/" + preset + ".json"),
                     "track_scenarios_" + preset);
}

// The edge-aware preset (assets/params/edge_aware.json: edge allowance, two-frame baseline) on
// detection runs made with it (tests/data/track_scenarios_edge_aware): the slow, small target of
// long_range_approach is warned earlier than with the defaults on their own detections.
TEST(EdgeAwarePreset, WarnsLongRangeApproachEarlierThanTheDefaults) {
  const ScenarioRun s = RunPreset("long_range_approach", "edge_aware");
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  ASSERT_EQ(s.eval.events.approaching_warned, 1);
  const ScenarioRun d = RunScenario("long_range_approach");
  ASSERT_EQ(d.eval.events.approaching_warned, 1);
  EXPECT_GT(s.eval.events.objects.at(0).time_to_closest_at_warning_s,
            d.eval.events.objects.at(0).time_to_closest_at_warning_s);
}

// Weak candidates (detect.weak_seed_ratio = 2, the default): where erosion erases a small
// target for a few frames, the track keeps it through the weak candidates instead of ending and
// starting anew. The fixtures hold them (weak_detections.csv); tracked without them the same
// detections give the shorter tracks on receding_only (and no better ones on
// approach_with_crossing, whose three-frame-baseline blobs erosion no longer erases), with the
// same warnings.
TEST(WeakCandidates, KeepSmallTargetsTrackedThroughErosionGapsWithTheSameWarnings) {
  for (const char* name : {"approach_with_crossing", "receding_only"}) {
    SCOPED_TRACE(name);
    const ScenarioRun with = RunScenario(name);
    ASSERT_FALSE(with.weak.empty());
    const ScenarioRun without = RunScenario(name, Params{}, "track_scenarios", /*use_weak=*/false);
    const double gain = std::string(name) == "receding_only" ? 0.1 : 0.0;
    EXPECT_GE(with.eval.mot.idf1, without.eval.mot.idf1 + gain);
    EXPECT_LE(with.eval.mot.id_switches, without.eval.mot.id_switches);
    EXPECT_EQ(with.eval.events.false_warnings, 0);
    EXPECT_EQ(with.eval.events.approaching_warned, without.eval.events.approaching_warned);
  }
}

}  // namespace
}  // namespace aw
