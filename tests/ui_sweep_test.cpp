// The Sweep tab: a sweep folder's parameter sets on lead against false alerts (the Pareto front
// marked), its encounters worst first, a click on a point applying that set and a double-click on
// an encounter opening it with the listed set's parameters.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/params/params_io.hpp"
#include "core/sweep/sweep.hpp"
#include "tests/test_support.hpp"
#include "tests/ui_support.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/sweep_view.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Result(const aw::sweep::Plan& plan, size_t pset, long long frames, json approaches,
            int false_alerts) {
  return {{"status", "ok"},
          {"param_set", plan.param_sets[pset].name},
          {"params_hash", plan.param_sets[pset].hash},
          {"frames", frames},
          {"fps", 30.0},
          {"approaches", approaches},
          {"false_alerts", false_alerts}};
}

json Approach(bool warned, double lead_s) {
  return json::array({{{"id", 1},
                       {"warned", warned},
                       {"lead_s", warned ? json(lead_s) : json(nullptr)},
                       {"first_track_s_before_cpa", 4.0}}});
}

// Two real clips (c/app: an approach, c/quiet: 900 frames of non-threat flight, 1/120 h) and
// four parameter sets with hand-made results:
//   default  lead 2.0 s,   0 false alerts/h   (Pareto front)
//   strict   lead 1.0 s, 120 false alerts/h   (dominated by default)
//   loose    lead 3.0 s, 240 false alerts/h   (Pareto front)
//   deaf     the approach missed, quiet       (no lead: not plotted)
std::string MakeSweep(const aw::test::TempDir& dir) {
  aw::test::RenderBundledScenario("approach_with_crossing", dir / "clips/app", 320, 240, 12);
  aw::test::RenderBundledScenario("approach_with_crossing", dir / "clips/quiet", 320, 240, 12);
  aw::test::WriteTextFile(dir / "spec.json", R"({"aerowatch_sweep": 1,
    "encounters": [{"name": "c", "clips": "clips"}],
    "param_sets": [{"name": "default"}, {"name": "strict", "set": ["detect.threshold=30"]},
                   {"name": "loose", "set": ["detect.threshold=15"]},
                   {"name": "deaf", "set": ["detect.threshold=60"]}]})");
  const std::string out = dir / "out";
  const aw::sweep::Plan plan = aw::sweep::BuildPlan(dir / "spec.json", out);
  const struct {
    double lead_s;  // < 0: missed
    int false_alerts;
  } rows[] = {{2.0, 0}, {1.0, 1}, {3.0, 2}, {-1, 0}};
  for (size_t c = 0; c < plan.clips.size(); ++c)
    for (size_t p = 0; p < 4; ++p) {
      const bool app = plan.clips[c].key == "c/app";
      const json r = app ? Result(plan, p, 12, Approach(rows[p].lead_s >= 0, rows[p].lead_s), 0)
                         : Result(plan, p, 900, json::array(), rows[p].false_alerts);
      aw::test::WriteTextFile(plan.ResultPath(c, p), r.dump());
    }
  return out;
}

double Threshold(const aw::Params& p) {
  return aw::FindParam("detect.threshold")->get(p);
}

TEST(SweepView, PlotsSetsWithALeadMarksTheParetoFrontAndListsEncountersWorstFirst) {
  aw::test::TempDir dir("sweep_view");
  const aw::ui::SweepView v = aw::ui::LoadSweepView(MakeSweep(dir));
  ASSERT_EQ(v.plan.param_sets.size(), 4u);
  const std::vector<aw::ui::SweepPoint> pts = aw::ui::SweepPoints(v);
  ASSERT_EQ(pts.size(), 3u);  // deaf warned nothing: no median lead, no point
  EXPECT_EQ(pts[0].param_set, 0u);
  EXPECT_NEAR(pts[0].false_alerts_per_h, 0.0, 1e-9);
  EXPECT_NEAR(pts[1].false_alerts_per_h, 120.0, 1e-6);
  EXPECT_NEAR(pts[2].false_alerts_per_h, 240.0, 1e-6);
  EXPECT_NEAR(pts[2].median_lead_s, 3.0, 1e-9);
  EXPECT_TRUE(pts[0].pareto);
  EXPECT_FALSE(pts[1].pareto);
  EXPECT_TRUE(pts[2].pareto);

  // Under deaf the missed approach comes first; under strict the false alert comes after the
  // warned approach, and says how many.
  const auto deaf = aw::ui::SweepEncounterRows(v, 3);
  ASSERT_EQ(deaf.size(), 2u);
  EXPECT_EQ(deaf[0].key, "c/app");
  EXPECT_EQ(deaf[0].result, "missed");
  EXPECT_EQ(deaf[1].result, "quiet");
  const auto strict = aw::ui::SweepEncounterRows(v, 1);
  EXPECT_EQ(strict[0].result, "warned 1.00 s ahead");
  EXPECT_EQ(strict[1].result, "1 false alert");

  // A task not run yet is listed last, as such.
  fs::remove(v.plan.ResultPath(0, 2));
  const auto loose = aw::ui::SweepEncounterRows(aw::ui::LoadSweepView(v.dir), 2);
  EXPECT_EQ(loose.back().result, "not run");
}

TEST(UiSweep, AClickOnAPointAppliesItsSetAndADoubleClickOpensAnEncounterWithIt) {
  aw::test::TempDir dir("ui_sweep");
  const std::string out = MakeSweep(dir);
  aw::ui::OsmesaTarget target(cv::Size(1280, 800));
  aw::ui::App app(&target);
  const double default_threshold = Threshold(app.state().params);

  // Not a sweep folder: the reason in the status line, nothing open.
  EXPECT_FALSE(app.OpenSweep(dir / "clips"));
  EXPECT_NE(app.state().status.find("plan.json"), std::string::npos) << app.state().status;
  EXPECT_EQ(app.sweep(), nullptr);

  ASSERT_TRUE(app.Open(out));  // a sweep folder opens in the Sweep tab
  ASSERT_NE(app.sweep(), nullptr);
  EXPECT_EQ(app.state().frame_count, 0);  // no clip opened
  app.RunFrame(1.0 / 60);
  app.RunFrame(1.0 / 60);
  const aw::ui::SweepPanelReadout& r = app.sweep_readout();
  ASSERT_EQ(r.points.size(), 3u);
  ASSERT_EQ(r.rows.size(), 2u);

  // Click strict's point: its parameters become the current ones, its results are listed.
  ImVec2 strict_at;
  for (const auto& [set, at] : r.points)
    if (set == 1) strict_at = at;
  aw::test::Click(&app, strict_at);
  EXPECT_EQ(app.sweep_set(), 1);
  EXPECT_DOUBLE_EQ(Threshold(app.state().params), 30);
  EXPECT_NE(app.state().status.find("strict"), std::string::npos) << app.state().status;

  // Double-click the approach's row: the clip opens under strict.
  ImVec2 row_at;
  std::string video;
  for (const auto& [clip, at] : app.sweep_readout().rows)
    if (app.sweep()->plan.clips[clip].key == "c/app")
      row_at = at, video = app.sweep()->plan.clips[clip].video;
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = row_at;
  app.RunFrame(1.0 / 60);
  for (int k = 0; k < 2; ++k) {
    io.MouseDown[0] = true;
    app.RunFrame(1.0 / 60);
    io.MouseDown[0] = false;
    app.RunFrame(1.0 / 60);
  }
  EXPECT_EQ(app.state().video_path, video);
  EXPECT_EQ(app.state().frame_count, 12);
  EXPECT_DOUBLE_EQ(Threshold(app.state().params), 30);
  ASSERT_TRUE(app.WaitForCurrent(60));

  // One undo step gives back the parameters from before the sweep's set.
  app.Apply(aw::ui::cmd::Undo{});
  EXPECT_DOUBLE_EQ(Threshold(app.state().params), default_threshold);
}

}  // namespace
