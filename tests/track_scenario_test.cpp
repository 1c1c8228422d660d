// Scenario-level tests of the tracker and the warning decision with the shipped defaults, on
// cached detection runs of every bundled scenario (tests/data/track_scenarios/<name>/: the
// `detect` frames.csv + detections.csv of the rendered clip, and its ground truth; refreshed by
// scripts/track-fixtures.sh). Rendering and detection are not rerun here, so the suite takes
// well under a second even under ASan; what is tested is everything downstream of detection.
//
// Approach scenarios (short range), one row each with the lead the test demands:
// 2 s where the detector gives the tracker the target early enough; where it does not, the
// row's exemption is checked against the fixture itself: the target's first sustained
// detection (matched in >= 8 of 15 frames) must really come later than 2.5 s before closest
// approach, so refreshed fixtures with better detection make the exemption fail loudly.
// Non-approach scenarios: no warning at all.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <ostream>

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

// Time to closest approach (s) at the first frame from which the detector matches object `id`
// (extended IoU >= 0.2) in at least half of the next 15 frames; NaN if never.
double FirstSustainedDetectionLead(const ScenarioRun& s, const GtObject& o) {
  std::map<int, cv::Rect2d> truth;  // 1-based frame -> box
  for (const MotRow& r : s.gt)
    if (r.id == o.id) truth[r.frame] = {r.x_px, r.y_px, r.w_px, r.h_px};
  std::map<int, bool> hit;
  for (const auto& [frame, box] : truth) hit[frame] = false;
  for (const DetectionRow& d : s.dets) {
    auto it = truth.find(d.frame_index + 1);
    if (it != truth.end() && ExtendedIoU(it->second, d.det.bbox_px) >= kMatchIoU)
      hit[it->first] = true;
  }
  for (const auto& [frame, h] : hit) {
    if (!h) continue;
    int n = 0;
    for (int k = frame; k < frame + 15; ++k) n += hit.count(k) && hit.at(k) ? 1 : 0;
    if (n >= 8) return o.closest_time_s - (frame - 1) / s.fps;
  }
  return NAN;
}

struct ApproachCase {
  const char* name;
  double min_lead_s;  // demanded time to closest approach at the first warning (s)
};
void PrintTo(const ApproachCase& c, std::ostream* os) {
  *os << c.name;
}

// Time to closest approach (s) at the first warning on the scenario's first ground-truth
// object, 0 when it is not warned.
double FirstObjectLead(const ScenarioRun& s) {
  const ObjectEventResult& o = s.eval.events.objects.at(0);
  return o.warned ? o.time_to_closest_at_warning_s : 0.0;
}

class ApproachScenario : public ::testing::TestWithParam<ApproachCase> {};

TEST_P(ApproachScenario, EveryApproachingAircraftWarnedEarlyEnough) {
  const ApproachCase& c = GetParam();
  const ScenarioRun s = RunScenario(c.name);
  ASSERT_GT(s.eval.events.approaching, 0);
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  for (const ObjectEventResult& r : s.eval.events.objects) {
    if (!r.approaching) continue;
    const GtObject& o = *std::find_if(s.objects.begin(), s.objects.end(),
                                      [&](const GtObject& g) { return g.id == r.gt_id; });
    const double detect_lead = FirstSustainedDetectionLead(s, o);
    if (c.min_lead_s < 2.0) {
      EXPECT_FALSE(detect_lead > 2.5) << c.name << ": detected from " << detect_lead
                                      << " s before closest approach, the 2 s rule applies";
    }
    ASSERT_TRUE(r.warned) << c.name << " object " << r.gt_id << " not warned (sustained "
                          << "detection from " << detect_lead << " s before closest approach)";
    const double lead = r.time_to_closest_at_warning_s;
    std::printf(
        "%s object %d: sustained detection %.2f s, warning %.2f s before closest approach\n",
        c.name, r.gt_id, detect_lead, lead);
    EXPECT_GE(lead, c.min_lead_s - 1e-6) << c.name << ": detected from " << detect_lead << " s";
  }
}

// Measured on the fixtures (detection runs with the shipped detection defaults, refreshed by
// scripts/track-fixtures.sh; weak candidates, side growth at 2.5 sigma, the edge
// guard and the projected-miss test; s before closest approach: first sustained detection /
// warning):
//   paper_head_on_circle   2.37 / 2.07 : the track holds the target from frame 110 (erosion
//                          erases it on most frames: weak candidates keep the track) and warns
//                          at frame 119 (PaperHeadOn below; 1.87 without weak candidates). Over
//                          four renders (eval-suite --seeds 101 202 303 --perturb 2) 1.83-2.33 s,
//                          median 2.00-2.05
//   sky_dominant           4.20 / 2.60 : 98 % of its frames have no usable homography (ground
//                          under a sky-filled view); the homography fallback (similarity +
//                          texture mask) detects on most of them
//   approach_with_crossing 0.74 / 0.44 (the bundled clip: the README's demo must warn)
//   exposure_flicker       0.94 / 0.77
//   heavy_shake            0.54 / 0.34
//   turning_approach_720p  - / 0.37  : the target (a 260 px wide aircraft at the end) is only
//                          ever detected as pieces, never matched by a whole box (hence no
//                          sustained detection); the tracks on its pieces warn 0.37 s out and
//                          count as warnings of the aircraft (EvaluateEvents: a track box
//                          inside the object's box is on that object)
INSTANTIATE_TEST_SUITE_P(ShortRange, ApproachScenario,
                         ::testing::Values(ApproachCase{"paper_head_on_circle", 2.0},
                                           ApproachCase{"sky_dominant", 2.0},
                                           ApproachCase{"approach_with_crossing", 0.3},
                                           ApproachCase{"exposure_flicker", 0.4},
                                           ApproachCase{"heavy_shake", 0.25},
                                           ApproachCase{"turning_approach_720p", 0.1}));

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

// The 2 s rule on paper_head_on_circle: its intermittently detected target (erosion erases it on
// most of the 20 frames up to 119) is warned at frame 119, 2.07 s before closest approach, with
// the weak candidates keeping its track alive (detect.weak_seed_ratio) and the smaller side's
// growth at 2.5 sigma (warning.min_side_growth_z); with either one undone (no
// weak candidates, or 3 sigma) at frame 125, 1.87 s out.
TEST(PaperHeadOn, WeakCandidatesAndTheSideGrowthBoundMeetTheTwoSecondRule) {
  const auto lead = [](const Params& p, bool use_weak) {
    const ScenarioRun s = RunScenario("paper_head_on_circle", p, "track_scenarios", use_weak);
    EXPECT_EQ(s.eval.events.false_warnings, 0);
    return FirstObjectLead(s);
  };
  const Params defaults;
  EXPECT_GE(lead(defaults, true), 2.0 - 1e-6);
  EXPECT_LT(lead(defaults, false), 2.0 - 0.1);
  Params side3 = defaults;
  side3.warning.min_side_growth_z = 3;
  EXPECT_LT(lead(side3, true), 2.0 - 0.1);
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

// A whole blob of an object entering at the image edge joins its own trail and lengthens along
// the motion only. Two rules keep it from being warned, each on its own: the side-growth test
// (its height does not grow) and the edge guard (warning.min_edge_distance_frac: it is at the
// edge). On the bundled render the direct-alignment registration leaves no such blob;
// crossing_only rendered with seed 202 (fixture crossing_only@202, as eval-suite --seeds 202
// renders it) still has one.
TEST(CrossingOnly, SideGrowthTestAndEdgeGuardEachKeepAnObjectEnteringAtTheEdgeFromWarning) {
  Params p;
  EXPECT_EQ(RunScenario("crossing_only@202", p).warnings, 0u);
  EXPECT_EQ(RunScenario("crossing_only", p).warnings, 0u);
  Params no_side = p;
  no_side.warning.min_side_growth_z = 0;
  EXPECT_EQ(RunScenario("crossing_only@202", no_side).warnings, 0u);
  Params no_guard = p;
  no_guard.warning.min_edge_distance_frac = 0;
  EXPECT_EQ(RunScenario("crossing_only@202", no_guard).warnings, 0u);
  no_side.warning.min_edge_distance_frac = 0;
  EXPECT_GT(RunScenario("crossing_only@202", no_side).warnings, 0u);
}

// Why it was kept off: its τ brings bird_only's bird under the 5 s limit. With the projected-miss
// test on (warning.max_projected_miss_sizes, on by default) the bird is silent
// with either fit, and warned with either without the test.
TEST(InverseSizeFit, TheMissTestKeepsTheBirdSilentWithEitherFit) {
  Params p;
  EXPECT_EQ(RunScenario("bird_only", p).warnings, 0u);
  p.looming.fit = LoomingFit::kInverse;
  EXPECT_EQ(RunScenario("bird_only", p).warnings, 0u);
  p.warning.max_projected_miss_sizes = 0;
  EXPECT_EQ(RunScenario("bird_only", p).warnings, 1u);
  p.looming.fit = Params().looming.fit;
  EXPECT_EQ(RunScenario("bird_only", p).warnings, 1u);
}

// Tracks scenario `name` with preset assets/params/PRESET.json on the detection run made with
// it (tests/data/track_scenarios_PRESET, from scripts/track-fixtures.sh --preset PRESET).
ScenarioRun RunPreset(const std::string& name, const std::string& preset) {
  return RunScenario(name, LoadParamsFile(test::SourceDir() + "/assets/params/" + preset + ".json"),
                     "track_scenarios_" + preset);
}

// The long-baseline preset (assets/params/long_baseline.json) on detection runs made with it
// (tests/data/track_scenarios_long_baseline): it meets the 2 s rule on paper_head_on_circle too,
// and warns heavy_shake with no false warning (with track.coast_gate_px_per_frame at the
// default 6, or with the direct-alignment registration and warning.min_side_growth_z at 2.5 instead
// of the preset's 3.5, a clutter track there is warned).
TEST(LongBaselinePreset, WarnsPaperHeadOnTwoSecondsBeforeClosestApproach) {
  const ScenarioRun s = RunPreset("paper_head_on_circle", "long_baseline");
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  ASSERT_EQ(s.eval.events.approaching_warned, 1);
  EXPECT_GE(s.eval.events.objects.at(0).time_to_closest_at_warning_s, 2.0 - 1e-6);
}

TEST(LongBaselinePreset, WarnsHeavyShake) {
  const ScenarioRun s = RunPreset("heavy_shake", "long_baseline");
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  ASSERT_EQ(s.eval.events.approaching, 1);
  EXPECT_EQ(s.eval.events.approaching_warned, 1);
}

// The edge-aware preset (assets/params/edge_aware.json: edge allowance, two-frame baseline) on
// detection runs made with it (tests/data/track_scenarios_edge_aware): the slow, small target of
// long_range_approach is found earlier and warned 2.80 s before closest approach (defaults
// 1.77 s on their own detections).
TEST(EdgeAwarePreset, WarnsLongRangeApproachEarlierThanTheDefaults) {
  const ScenarioRun s = RunPreset("long_range_approach", "edge_aware");
  EXPECT_EQ(s.eval.events.false_warnings, 0);
  ASSERT_EQ(s.eval.events.approaching_warned, 1);
  EXPECT_GE(s.eval.events.objects.at(0).time_to_closest_at_warning_s, 2.5);
  const ScenarioRun d = RunScenario("long_range_approach");
  ASSERT_EQ(d.eval.events.approaching_warned, 1);
  EXPECT_GE(s.eval.events.objects.at(0).time_to_closest_at_warning_s,
            d.eval.events.objects.at(0).time_to_closest_at_warning_s + 0.5);
}

// Weak candidates (detect.weak_seed_ratio = 2, the default): where erosion erases a small
// target for a few frames, the track keeps it through the weak candidates instead of ending and
// starting anew. The fixtures hold them (weak_detections.csv); tracked without them the same
// detections give the shorter tracks, with the same warnings.
TEST(WeakCandidates, KeepSmallTargetsTrackedThroughErosionGapsWithTheSameWarnings) {
  for (const char* name : {"approach_with_crossing", "receding_only"}) {
    SCOPED_TRACE(name);
    const ScenarioRun with = RunScenario(name);
    ASSERT_FALSE(with.weak.empty());
    const ScenarioRun without = RunScenario(name, Params{}, "track_scenarios", /*use_weak=*/false);
    EXPECT_GT(with.eval.mot.idf1, without.eval.mot.idf1 + 0.1);
    EXPECT_LE(with.eval.mot.id_switches, without.eval.mot.id_switches);
    EXPECT_EQ(with.eval.events.false_warnings, 0);
    EXPECT_EQ(with.eval.events.approaching_warned, without.eval.events.approaching_warned);
  }
}

}  // namespace
}  // namespace aw
