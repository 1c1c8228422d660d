// The encounter model: sampling is deterministic, labels follow the true geometry, the drawn
// values follow the model's distributions (hundreds of samples, nothing rendered), and a bad
// model file is rejected naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "core/common/error.hpp"
#include "core/synth/encounter_model.hpp"
#include "core/synth/renderer.hpp"
#include "test_support.hpp"

namespace {

using aw::synth::Encounter;
using aw::synth::EncounterModel;

const EncounterModel& DefaultModel() {
  static const EncounterModel m =
      aw::synth::LoadEncounterModel(aw::test::SourceDir() + "/assets/encounters/default.json");
  return m;
}

TEST(EncounterModel, SameSeedAndIndexGiveTheSameEncounter) {
  const Encounter a = aw::synth::SampleEncounter(DefaultModel(), 42, 17);
  const Encounter b = aw::synth::SampleEncounter(DefaultModel(), 42, 17);
  EXPECT_EQ(a.scenario_json.dump(), b.scenario_json.dump());
  EXPECT_EQ(aw::synth::EncounterJson(a).dump(), aw::synth::EncounterJson(b).dump());
  EXPECT_EQ(aw::synth::EncounterTruthCsv(a), aw::synth::EncounterTruthCsv(b));
  // Another index or another seed gives another encounter.
  EXPECT_NE(a.scenario_json.dump(),
            aw::synth::SampleEncounter(DefaultModel(), 42, 18).scenario_json.dump());
  EXPECT_NE(a.scenario_json.dump(),
            aw::synth::SampleEncounter(DefaultModel(), 43, 17).scenario_json.dump());
}

TEST(EncounterModel, ThreatIffTrueMissUnderTheBoundAndClosestApproachInTheClip) {
  int threats = 0;
  for (int i = 0; i < 300; ++i) {
    const Encounter e = aw::synth::SampleEncounter(DefaultModel(), 5, i);
    const auto& tr = e.scenario.objects.front().trajectory;
    // The true miss: the offset at closest approach is perpendicular to the relative velocity.
    EXPECT_NEAR(tr.cpa_offset_m.norm(), e.miss_m, 1e-6) << i;
    EXPECT_NEAR(tr.cpa_offset_m.dot(tr.rel_velocity_mps), 0.0, 1e-6 * tr.rel_velocity_mps.norm())
        << i;
    const double last_s = (e.scenario.frame_count() - 1) / e.scenario.fps;
    const bool in_clip = e.cpa_time_s >= 0 && e.cpa_time_s <= last_s;
    EXPECT_EQ(e.threat, e.miss_m < DefaultModel().threat_miss_m && in_clip) << i;
    EXPECT_EQ(e.scenario.objects.front().approaching, e.threat) << i;
    threats += e.threat;
  }
  EXPECT_GT(threats, 60);
  EXPECT_LT(threats, 260);
}

TEST(EncounterModel, RendererFindsTheSampledClosestApproach) {
  // The renderer's own closest-approach search (which gt_objects.json reports) agrees with the
  // sampled geometry.
  for (int i = 0; i < 6; ++i) {
    Encounter e = aw::synth::SampleEncounter(DefaultModel(), 9, i);
    e.scenario.ground.size_px = 256;  // the texture does not matter here
    const aw::synth::SceneRenderer r(e.scenario);
    const auto& ca = r.closest_approaches().front();
    // The renderer searches up to 30 s beyond the clip's ends.
    if (e.cpa_time_s > -25) {
      EXPECT_NEAR(ca.range_m, e.miss_m, 0.05 + 1e-3 * e.miss_m) << i;
      EXPECT_NEAR(ca.time_s, e.cpa_time_s, 0.02) << i;
    }
    EXPECT_NEAR(r.RangeAt(0, 0.0), e.start_range_m, 1e-3 * e.start_range_m) << i;
  }
}

TEST(EncounterModel, DrawsFollowTheModelsDistributions) {
  const EncounterModel& m = DefaultModel();
  const int n = 400;
  std::map<std::string, int> geometry, target;
  std::map<int, int> widths;
  for (int i = 0; i < n; ++i) {
    const Encounter e = aw::synth::SampleEncounter(m, 11, i);
    ++geometry[e.geometry];
    ++target[e.target];
    ++widths[e.scenario.width_px];
    EXPECT_GE(e.scenario.width_px, 640);
    EXPECT_LE(e.scenario.width_px, 1920);
    EXPECT_GE(e.scenario.height_px, 480);
    EXPECT_LE(e.scenario.height_px, 1080);
    EXPECT_LE(e.duration_s, m.max_duration_s + 0.5 / m.fps);
    EXPECT_LE(e.start_range_m, e.first_visibility_range_m + 1e-6);
    EXPECT_GE(e.closing_speed_mps, 5.0);
    EXPECT_LE(e.closing_speed_mps, 200.0);
    // In view at the first frame (no shake): in front, inside the horizontal field of view.
    const auto& tr = e.scenario.objects.front().trajectory;
    const Eigen::Vector3d p0 = tr.cpa_offset_m - tr.rel_velocity_mps * tr.cpa_time_s;
    EXPECT_GT(p0.x(), 0) << i;
    EXPECT_LT(std::abs(std::atan2(p0.y(), p0.x())) * 180 / M_PI, 0.5 * e.scenario.camera.hfov_deg)
        << i;
    // Above the ground for the whole clip.
    EXPECT_GT(e.scenario.camera.path.start_m.z() + p0.z(), 0) << i;
    if (e.geometry == "receding") {
      EXPECT_LT(e.cpa_time_s, 0) << i;
    }
    if (e.geometry == "crossing") {
      EXPECT_FALSE(e.threat) << i;
    }
  }
  // Shares within 4 binomial standard deviations of the weights.
  auto check = [&](const auto& choices, const std::map<std::string, int>& counts) {
    double sum = 0;
    for (double w : choices.weights) sum += w;
    for (size_t k = 0; k < choices.names.size(); ++k) {
      const double p = choices.weights[k] / sum;
      const double got = counts.count(choices.names[k]) ? counts.at(choices.names[k]) : 0;
      EXPECT_NEAR(got / n, p, 4 * std::sqrt(p * (1 - p) / n)) << choices.names[k];
    }
  };
  check(m.geometries, geometry);
  EXPECT_EQ(widths.size(), 3u);  // every resolution drawn
  EXPECT_GE(target.size(), 5u);
}

TEST(EncounterModel, TruthGivesRangeAndTauPerFrame) {
  const Encounter e = aw::synth::SampleEncounter(DefaultModel(), 3, 2);
  std::istringstream in(aw::synth::EncounterTruthCsv(e));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,time_s,range_m,range_rate_mps,tau_s,tca_s");
  int rows = 0;
  while (std::getline(in, line)) {
    const auto cells = aw::test::SplitCsvLine(line);
    ASSERT_EQ(cells.size(), 6u);
    const double range = std::stod(cells[2]), rate = std::stod(cells[3]);
    const double t = std::stod(cells[1]);
    EXPECT_NEAR(std::stod(cells[5]), e.cpa_time_s - t, 1e-3);
    if (rate < 0)
      EXPECT_NEAR(std::stod(cells[4]), -range / rate, 1e-3 * (1 - range / rate));
    else
      EXPECT_EQ(cells[4], "");
    ++rows;
  }
  EXPECT_EQ(rows, e.scenario.frame_count());
}

TEST(EncounterModel, RejectsABadModelNamingTheKey) {
  nlohmann::json j = nlohmann::json::parse(
      aw::test::RunShell("cat " + aw::test::SourceDir() + "/assets/encounters/default.json")
          .output);
  j["own"]["altitude_ft"] = 3;
  try {
    aw::synth::ParseEncounterModel(j, "m.json");
    FAIL() << "accepted an unknown key";
  } catch (const aw::Error& e) {
    EXPECT_NE(std::string(e.what()).find("own.altitude_ft"), std::string::npos) << e.what();
  }
  j["own"].erase("altitude_ft");
  j["geometry"]["head_on"]["miss_m"] = {{"min", 50}, {"max", 10}};
  try {
    aw::synth::ParseEncounterModel(j, "m.json");
    FAIL() << "accepted max < min";
  } catch (const aw::Error& e) {
    EXPECT_NE(std::string(e.what()).find("geometry.head_on.miss_m"), std::string::npos) << e.what();
  }
}

TEST(EncounterModel, SampleCommandWritesLabelledEncounterFolders) {
  aw::test::TempDir dir("enc_cli");
  const auto r =
      aw::test::RunAerowatch("synth --sample 2 --seed 7 --out " + dir.path() + " --model " +
                             aw::test::SourceDir() + "/assets/encounters/smoke.json --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (int i = 0; i < 2; ++i) {
    const std::string d = dir.path() + "/enc_000" + std::to_string(i);
    const auto enc =
        nlohmann::json::parse(aw::test::RunShell("cat " + d + "/encounter.json").output);
    const Encounter e = aw::synth::SampleEncounter(
        aw::synth::LoadEncounterModel(aw::test::SourceDir() + "/assets/encounters/smoke.json"), 7,
        i);
    EXPECT_EQ(enc["threat"].get<bool>(), e.threat);
    EXPECT_EQ(aw::test::ReadCsvRecords(d + "/truth.csv").size(),
              static_cast<size_t>(e.scenario.frame_count()));
    const auto objs =
        nlohmann::json::parse(aw::test::RunShell("cat " + d + "/gt_objects.json").output);
    EXPECT_EQ(objs["objects"][0]["approaching"].get<bool>(), e.threat);
    EXPECT_NEAR(objs["objects"][0]["closest_approach"]["range_m"].get<double>(), e.miss_m,
                0.05 + 1e-3 * e.miss_m);
  }
}

}  // namespace
