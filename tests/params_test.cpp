#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/common/error.hpp"
#include "core/params/params.hpp"
#include "core/params/params_io.hpp"
#include "core/params/presets.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kBadParams);
    return e.what();
  }
  ADD_FAILURE() << "expected aw::Error";
  return {};
}

TEST(ParamTable, KeysAreUniqueQualifiedAndDocumented) {
  std::set<std::string> keys;
  for (const ParamInfo& p : ParamTable()) {
    EXPECT_TRUE(keys.insert(p.key).second) << "duplicate key " << p.key;
    EXPECT_EQ(p.key, p.stage + "." + std::string(p.field));
    EXPECT_LT(p.min, p.max) << p.key;
    EXPECT_GT(p.step, 0) << p.key;
    EXPECT_FALSE(p.help.empty()) << p.key;
    if (p.kind == ParamKind::kChoice) {
      EXPECT_EQ(p.choices.size(), p.max + 1) << p.key;
    }
  }
  EXPECT_GT(keys.size(), 20u);
}

TEST(ParamTable, DefaultsAreValidAndInsideTheirRanges) {
  const Params defaults;
  EXPECT_TRUE(defaults.Check().empty());
  for (const ParamInfo& p : ParamTable()) {
    EXPECT_GE(p.get(defaults), p.min) << p.key;
    EXPECT_LE(p.get(defaults), p.max) << p.key;
  }
}

TEST(ParamsIo, SaveThenLoadGivesBackTheSameValues) {
  // Move every field away from its default (to a random point of its range), save, load.
  Params changed;
  unsigned seed = 7;
  for (const ParamInfo& p : ParamTable()) {
    seed = seed * 1103515245u + 12345u;
    const double t = (seed >> 8) / double(1u << 24);
    double v = p.min + t * (p.max - p.min);
    if (p.kind != ParamKind::kFloat) v = std::round(v);
    p.set(changed, v);
  }
  // Cross-field rules may reject some random combinations; fix those to defaults.
  const Params defaults;
  changed.features.min_per_quadrant = defaults.features.min_per_quadrant;
  changed.features.target_total = defaults.features.target_total;
  changed.features.block_size_px = 7;
  changed.features.lk_window_px = 15;
  changed.features.lk_guide_features = 24;  // 0 or >= 8
  changed.features.fb_window_px = 11;       // must be odd
  changed.features.lk_guided_window_px = 13;
  changed.detect.min_area_px = 5;
  changed.detect.max_area_px = 5000;
  changed.detect.weak_seed_ratio = 2.5;                                          // 0 or >= 1
  changed.homography.texture_window_px = defaults.homography.texture_window_px;  // must be odd
  changed.homography.fallback_min_inliers = defaults.homography.fallback_min_inliers;
  changed.tbd.structuring_px = 9;  // must be odd
  changed.tbd.clutter_window_cells = 17;
  changed.tbd.levels = defaults.tbd.levels;  // cell_px a multiple of 2^(levels - 1)
  changed.tbd.cell_px = 8;
  const std::vector<std::string> errors = changed.Check();
  ASSERT_TRUE(errors.empty()) << errors.front();

  test::TempDir dir("params");
  const std::string path = dir / "p.json";
  SaveParamsFile(changed, path);
  const Params loaded = LoadParamsFile(path);
  for (const ParamInfo& p : ParamTable()) EXPECT_EQ(p.get(loaded), p.get(changed)) << p.key;
}

TEST(ParamsIo, PartialFileKeepsDefaultsForAbsentFields) {
  const Params p =
      LoadParamsText(R"({"detect": {"threshold": 40, "threshold_mode": "fixed"}})", "x.json");
  EXPECT_EQ(p.detect.threshold, 40);
  EXPECT_EQ(p.detect.threshold_mode, ThresholdMode::kFixed);
  EXPECT_EQ(p.features.target_total, Params{}.features.target_total);
}

TEST(ParamsIo, RejectsEveryBadKeyInOneMessage) {
  const std::string msg = ErrorOf([] {
    LoadParamsText(R"({"detect": {"threshold": "high", "bogus": 1, "min_area_px": -5},
                       "nosuchstage": {}, "features": {"lk_levels": 2.5}})",
                   "bad.json");
  });
  EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("detect.threshold"), std::string::npos) << msg;
  EXPECT_NE(msg.find("detect.bogus: unknown key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("detect.min_area_px"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nosuchstage: unknown stage"), std::string::npos) << msg;
  EXPECT_NE(msg.find("features.lk_levels: expects an integer"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
}

TEST(ParamsIo, RejectsNotJsonEmptyDuplicateAndNonFinite) {
  EXPECT_NE(ErrorOf([] { LoadParamsText("{not json", "f.json"); }).find("not valid JSON"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { LoadParamsText("  \n", "f.json"); }).find("empty"), std::string::npos);
  EXPECT_NE(ErrorOf([] {
              LoadParamsText(R"({"detect": {"threshold": 10, "threshold": 20}})", "f.json");
            }).find("duplicate key 'threshold'"),
            std::string::npos);
  // JSON has no NaN literal; 1e999 overflows to infinity.
  EXPECT_NE(ErrorOf([] {
              LoadParamsText(R"({"detect": {"threshold": NaN}})", "f.json");
            }).find("not valid JSON"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              LoadParamsText(R"({"detect": {"threshold": 1e999}})", "f.json");
            }).find("f.json: detect.threshold: expects a finite number, got 1e999"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { LoadParamsText("[1, 2]", "f.json"); }).find("top level"),
            std::string::npos);
}

TEST(ParamsIo, MissingFileIsNamed) {
  const std::string msg = ErrorOf([] { LoadParamsFile("/nonexistent/p.json"); });
  EXPECT_NE(msg.find("/nonexistent/p.json"), std::string::npos) << msg;
}

TEST(ParamsIo, OverridesApplyAndRejectWithKeyNamed) {
  Params p;
  ApplyOverrides({"detect.threshold=33", "detect.threshold_mode=fixed",
                  "detect.brightness_compensation=false", "features.lk_levels=2"},
                 &p);
  EXPECT_EQ(p.detect.threshold, 33);
  EXPECT_EQ(p.detect.threshold_mode, ThresholdMode::kFixed);
  EXPECT_FALSE(p.detect.brightness_compensation);
  EXPECT_EQ(p.features.lk_levels, 2);

  const std::string msg = ErrorOf([] {
    Params q;
    ApplyOverrides({"detect.threshold=nan", "detect.threshold=inf", "detect.threshold=999",
                    "nokey=1", "detect.threshold_mode=magic", "features.lk_levels=1.5", "junk"},
                   &q);
  });
  EXPECT_NE(msg.find("detect.threshold: expects a finite number"), std::string::npos) << msg;
  EXPECT_NE(msg.find("detect.threshold=999 is out of range"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nokey: unknown key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("detect.threshold_mode: expects one of fixed|adaptive"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("features.lk_levels: expects an integer"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'junk'"), std::string::npos) << msg;
}

// One value, written on the command line (--set KEY=TEXT) and in a params file
// ({"stage": {"field": JSON}}): both give the same value, or both the same one-line error after
// their source prefix ("--set: ", "f.json: ").
struct Outcome {
  bool ok = false;
  double value = 0;
  std::string error;  // without the source prefix
};
Outcome ViaSet(const std::string& key, const std::string& text) {
  Outcome o;
  Params p;
  try {
    ApplyOverrides({key + "=" + text}, &p);
    o.ok = true;
    o.value = FindParam(key)->get(p);
  } catch (const Error& e) {
    o.error = e.what();
    EXPECT_EQ(o.error.rfind("--set: ", 0), 0u) << o.error;
    o.error.erase(0, std::string("--set: ").size());
  }
  return o;
}
Outcome ViaFile(const std::string& key, const std::string& json_text) {
  Outcome o;
  const std::string stage = key.substr(0, key.find('.')), field = key.substr(key.find('.') + 1);
  try {
    const Params p =
        LoadParamsText("{\"" + stage + "\": {\"" + field + "\": " + json_text + "}}", "f.json");
    o.ok = true;
    o.value = FindParam(key)->get(p);
  } catch (const Error& e) {
    o.error = e.what();
    EXPECT_EQ(o.error.rfind("f.json: ", 0), 0u) << o.error;
    o.error.erase(0, std::string("f.json: ").size());
  }
  return o;
}

TEST(ParamsIo, SetAndParamsFilesAcceptTheSameSpellingsWithTheSameErrors) {
  struct Row {
    const char* key;
    const char* set_text;   // as typed after --set KEY=
    const char* json_text;  // the same value in a params file
    bool ok;                // accepted (both ways)
    double value;           // the value when accepted
    const char* error;      // a part of the error otherwise
  };
  const Row rows[] = {
      {"detect.threshold", "33", "33", true, 33, ""},
      {"detect.threshold", "33.25", "33.25", true, 33.25, ""},
      {"detect.threshold", "3.3e1", "3.3e1", true, 33, ""},
      {"detect.threshold", "1e999", "1e999", false, 0, "expects a finite number, got 1e999"},
      {"detect.threshold", "nan", "\"nan\"", false, 0, "expects a finite number"},
      {"detect.threshold", "-inf", "\"-inf\"", false, 0, "expects a finite number"},
      {"detect.threshold", ".5", "\".5\"", false, 0, "expects a number, got \".5\""},
      {"detect.threshold", "0x10", "\"0x10\"", false, 0, "expects a number"},
      {"detect.threshold", "\"33\"", "\"33\"", false, 0, "expects a number"},
      {"detect.threshold", "true", "true", false, 0, "expects a number, got true"},
      {"detect.threshold", "999", "999", false, 0, "detect.threshold=999 is out of range"},
      {"features.lk_levels", "2", "2", true, 2, ""},
      {"features.lk_levels", "2.0", "2.0", true, 2, ""},
      {"features.lk_levels", "2e0", "2e0", true, 2, ""},
      {"features.lk_levels", "1.5", "1.5", false, 0, "expects an integer, got 1.5"},
      {"features.lk_levels", "1e30", "1e30", false, 0, "lk_levels=1e+30 is out of range"},
      {"features.lk_levels", "99999999999999999999", "99999999999999999999", false, 0,
       "is out of range (allowed 0..8)"},
      {"features.lk_levels", "two", "\"two\"", false, 0, "expects an integer"},
      {"detect.brightness_compensation", "false", "false", true, 0, ""},
      {"detect.brightness_compensation", "true", "true", true, 1, ""},
      {"detect.brightness_compensation", "1", "1", false, 0, "expects true or false, got 1"},
      {"detect.brightness_compensation", "yes", "\"yes\"", false, 0, "expects true or false"},
      {"detect.threshold_mode", "fixed", "\"fixed\"", true, 0, ""},
      {"detect.threshold_mode", "\"adaptive\"", "\"adaptive\"", true, 1, ""},
      {"detect.threshold_mode", "magic", "\"magic\"", false, 0,
       "expects one of fixed|adaptive, got \"magic\""},
      {"detect.threshold_mode", "1", "1", false, 0, "expects one of fixed|adaptive"},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(std::string(r.key) + " = " + r.set_text + " / " + r.json_text);
    const Outcome set = ViaSet(r.key, r.set_text), file = ViaFile(r.key, r.json_text);
    EXPECT_EQ(set.ok, r.ok) << set.error;
    EXPECT_EQ(file.ok, r.ok) << file.error;
    if (r.ok) {
      EXPECT_EQ(set.value, r.value);
      EXPECT_EQ(file.value, r.value);
    } else {
      EXPECT_EQ(set.error, file.error);
      EXPECT_NE(set.error.find(r.error), std::string::npos) << set.error;
      EXPECT_EQ(set.error.rfind(r.key, 0), 0u) << "the error starts with the key: " << set.error;
    }
  }
}

TEST(ParamsIo, CrossFieldRulesAreChecked) {
  const std::string msg = ErrorOf([] {
    Params q;
    ApplyOverrides({"detect.min_area_px=500", "detect.max_area_px=100"}, &q);
  });
  EXPECT_NE(msg.find("detect.min_area_px must not exceed detect.max_area_px"), std::string::npos)
      << msg;
  for (const char* bad : {"features.fb_window_px=12", "features.lk_guided_window_px=10"}) {
    const std::string m = ErrorOf([bad] {
      Params q;
      ApplyOverrides({bad}, &q);
    });
    const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
    EXPECT_NE(m.find(key + " must be odd"), std::string::npos) << bad << ": " << m;
  }
}

TEST(ParamsIo, BundledDefaultParamsFileMatchesTheCodeDefaults) {
  const Params file = LoadParamsFile(test::SourceDir() + "/assets/params/default.json");
  const Params defaults;
  for (const ParamInfo& p : ParamTable()) EXPECT_EQ(p.get(file), p.get(defaults)) << p.key;
  // And every field is present in the file (it documents the full set).
  std::ifstream in(test::SourceDir() + "/assets/params/default.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const ParamInfo& p : ParamTable()) {
    std::string quoted = "\"";
    quoted.append(p.field).push_back('"');
    EXPECT_NE(text.find(quoted), std::string::npos) << p.key;
  }
}

// A bundled preset (assets/params/NAME.json) and the keys it changes from the defaults, sorted.
Params LoadPreset(const std::string& name, std::vector<std::string>* changed) {
  const Params preset = LoadParamsFile(test::SourceDir() + "/assets/params/" + name + ".json");
  const Params defaults;
  changed->clear();
  for (const ParamInfo& p : ParamTable())
    if (ParamDiffers(p, preset, defaults)) changed->push_back(p.key);
  std::sort(changed->begin(), changed->end());
  return preset;
}

// The plain-erosion preset (README, "Presets"): the paper's plain erosion, no re-birth or
// tentative coasting, the paper's scoring of a gap, nothing else.
TEST(ParamsIo, BundledPlainErosionPresetChangesOnlyItsKeys) {
  const std::map<std::string, std::string> expected = {{"detect.erode_reconstruct", "false"},
                                                       {"hypothesis.gap_per_frame", "false"},
                                                       {"track.max_tentative_coast_frames", "0"},
                                                       {"track.rebirth_frames", "0"}};
  std::vector<std::string> changed;
  const Params preset = LoadPreset("plain_erosion", &changed);
  std::vector<std::string> keys;
  for (const auto& [key, value] : expected) keys.push_back(key);
  EXPECT_EQ(changed, keys);
  for (const ParamInfo& p : ParamTable()) {
    if (expected.count(p.key)) {
      EXPECT_EQ(FormatParamValue(p, p.get(preset)), expected.at(p.key)) << p.key;
    }
  }
}

// The defaults decide by the collision test (collision.*) on the three-frame baseline's
// detections and tracks; the second detection channel (tbd.*) is off. The paper's profile keeps
// the paper's one-frame difference, its growth rule and its probability rule.
TEST(ParamsIo, DefaultsDecideByTheCollisionTestOnAThreeFrameBaseline) {
  const Params d;
  EXPECT_EQ(d.warning.decision, WarningDecision::kCollision);
  EXPECT_EQ(d.baseline.frames, 3);
  EXPECT_TRUE(d.baseline.require_full_chain);
  EXPECT_DOUBLE_EQ(d.track.ghost_radius_rel, 0.5);
  EXPECT_FALSE(d.tbd.enabled);
  const Params paper = LoadParamsFile(test::SourceDir() + "/assets/params/paper.json");
  EXPECT_EQ(paper.baseline.frames, 1);
  EXPECT_FALSE(paper.baseline.require_full_chain);
  EXPECT_DOUBLE_EQ(paper.track.min_area_growth, 1.0);
  EXPECT_DOUBLE_EQ(paper.track.ghost_radius_rel, 0.0);
  EXPECT_EQ(paper.warning.decision, WarningDecision::kPaper);
  EXPECT_DOUBLE_EQ(paper.warning.probability_threshold, 0.75);
}

// The tbd preset (README, "Presets"): the defaults with the track-before-detect channel on,
// nothing else.
TEST(ParamsIo, BundledTbdPresetSwitchesOnlyTheChannelOn) {
  std::vector<std::string> changed;
  const Params preset = LoadPreset("tbd", &changed);
  EXPECT_EQ(changed, (std::vector<std::string>{"tbd.enabled"}));
  EXPECT_TRUE(preset.tbd.enabled);
  EXPECT_FALSE(Params().tbd.enabled);
}

// The feature-homography preset (README, "Presets"): the homography of the defaults before
// features alone over a 3-level LK pyramid, nothing else.
TEST(ParamsIo, BundledFeatureHomographyPresetChangesOnlyItsKeys) {
  std::vector<std::string> changed;
  const Params preset = LoadPreset("feature_homography", &changed);
  EXPECT_EQ(changed,
            (std::vector<std::string>{"features.lk_levels", "homography.photometric_iterations"}));
  EXPECT_EQ(preset.homography.photometric_iterations, 0);
  EXPECT_EQ(preset.features.lk_levels, 3);
  EXPECT_NE(Params().homography.photometric_iterations, 0);
  EXPECT_NE(Params().features.lk_levels, 3);
}

// The fast-flow preset (README, "Presets"): the smaller LK windows where the search starts close
// to the answer (from the guides' prediction, and the back-track), nothing else.
TEST(ParamsIo, BundledFastFlowPresetChangesOnlyItsKeys) {
  std::vector<std::string> changed;
  const Params preset = LoadPreset("fast_flow", &changed);
  EXPECT_EQ(changed,
            (std::vector<std::string>{"features.fb_window_px", "features.lk_guided_window_px"}));
  EXPECT_EQ(preset.features.fb_window_px, 11);
  EXPECT_EQ(preset.features.lk_guided_window_px, 11);
  EXPECT_EQ(Params().features.fb_window_px, Params().features.lk_window_px);
  EXPECT_EQ(Params().features.lk_guided_window_px, Params().features.lk_window_px);
}

// The bundled presets, as eval-suite --config and the GUI's preset list see them: every
// assets/params/NAME.json but the full default set, and no name that could reach elsewhere.
TEST(Presets, NamesAreTheBundledPartialFilesAndPathsStayInTheirFolder) {
  EXPECT_EQ(PresetNames(),
            (std::vector<std::string>{"beyond", "edge_aware", "fast_flow", "feature_homography",
                                      "paper", "plain_erosion", "tbd"}));
  const std::string pe = PresetPath("plain_erosion");
  EXPECT_EQ(pe, PresetDir() + "/plain_erosion.json");
  EXPECT_FALSE(LoadParamsFile(pe).detect.erode_reconstruct);
  EXPECT_TRUE(std::filesystem::is_regular_file(PresetDir() + "/default.json"));
  for (const char* bad :
       {"default", "", "nope", "../params/plain_erosion", "Plain_Erosion", "plain_erosion.json"})
    EXPECT_EQ(PresetPath(bad), "") << bad;
}

// ApplyParamsText: the fields in the text replace those of the given parameters, the others stay
// (eval-suite applies a preset over --params and --set); a bad text leaves them untouched.
TEST(ParamsIo, ApplyParamsTextReplacesOnlyItsFields) {
  Params p;
  p.detect.threshold = 40;
  p.collision.p_star = 0.8;
  ApplyParamsText(R"({"aerowatch_params": 1, "collision": {"p_star": 0.95}})", "t", &p);
  EXPECT_DOUBLE_EQ(p.detect.threshold, 40);
  EXPECT_DOUBLE_EQ(p.collision.p_star, 0.95);
  EXPECT_THROW(ApplyParamsText(R"({"collision": {"p_star": 0.7, "bogus": 2}})", "t", &p), Error);
  EXPECT_DOUBLE_EQ(p.collision.p_star, 0.95);
}

// The paper profile (assets/params/paper.json) is the method as written: nearest-neighbour
// association without camera compensation or lifecycle, the Fig. 3 reset, eq. 10 for the sizes,
// the probability rule at 0.75, the erosion of §II.C, and none of the beyond-the-paper parts.
TEST(ParamsIo, BundledPaperProfileIsTheMethodAsWritten) {
  std::vector<std::string> changed;
  const Params paper = LoadPreset("paper", &changed);
  EXPECT_EQ(paper.track.association, AssociationMode::kNearest);
  EXPECT_FALSE(paper.track.camera_compensation);
  EXPECT_FALSE(paper.track.lifecycle);
  EXPECT_TRUE(paper.track.reset_on_no_growth);
  EXPECT_TRUE(paper.kalman.eq10_size_velocity);
  EXPECT_EQ(paper.warning.decision, WarningDecision::kPaper);
  EXPECT_DOUBLE_EQ(paper.warning.probability_threshold, 0.75);
  EXPECT_EQ(paper.baseline.frames, 1);
  EXPECT_FALSE(paper.detect.erode_reconstruct);
  EXPECT_DOUBLE_EQ(paper.detect.weak_seed_ratio, 0);
  EXPECT_EQ(paper.homography.fallback_model, FallbackModel::kOff);
  EXPECT_EQ(paper.track.show_window_frames, 0);
  EXPECT_DOUBLE_EQ(paper.track.group_margin_rel, 0);
  // The paper alone: no second detection channel.
  EXPECT_FALSE(paper.tbd.enabled);
  EXPECT_EQ(changed.size(), 20u);  // the others it holds (track.coast_gate_px_per_frame, ...)
                                   // equal the defaults
  std::vector<std::string> beyond_changed;
  const Params beyond = LoadPreset("beyond", &beyond_changed);
  EXPECT_EQ(beyond.warning.decision, WarningDecision::kCollision);
  EXPECT_EQ(beyond.track.max_tentative_coast_frames, 8);
  EXPECT_EQ(beyond_changed, (std::vector<std::string>{"hypothesis.max_abs_log_likelihood",
                                                      "track.max_tentative_coast_frames",
                                                      "track.show_window_frames"}));
}

// --config NAME and --params NAME both load a bundled profile over the defaults, as the file does;
// an unknown profile is refused before work with the profiles listed.
TEST(ParamsCli, ConfigAndParamsResolveABundledProfileByName) {
  const std::string file = test::SourceDir() + "/assets/params/paper.json";
  const auto by_file = test::RunAerowatch("params --params " + test::ShellQuote(file));
  const auto by_config = test::RunAerowatch("params --config paper");
  const auto by_name = test::RunAerowatch("params --params paper");
  ASSERT_EQ(by_file.exit_code, 0) << by_file.output;
  EXPECT_NE(by_file.output.find("\"association\": \"nearest\""), std::string::npos)
      << by_file.output;
  EXPECT_EQ(by_config.output, by_file.output);
  EXPECT_EQ(by_name.output, by_file.output);
  const auto over =
      test::RunAerowatch("params --config paper --set warning.probability_threshold=0.6");
  EXPECT_NE(over.output.find("\"probability_threshold\": 0.6"), std::string::npos) << over.output;
  const auto bad = test::RunAerowatch("params --config papr");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("unknown profile 'papr'"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("feature_homography|paper|plain_erosion"), std::string::npos)
      << bad.output;
}

TEST(ParamsCli, SetIsRejectedBeforeWorkWithExitCode3) {
  const auto r = test::RunAerowatch("params --set detect.threshold=abc --set bogus.key=1");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("detect.threshold"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bogus.key"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace aw
