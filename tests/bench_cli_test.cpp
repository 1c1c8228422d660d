// `aerowatch bench` on a tiny rendered clip: runs, prints its table, and writes the JSON fields
// the report promises, with figures that agree with each other. Not a timed test: no speed is
// asserted, only consistency.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/fs_util.hpp"
#include "test_support.hpp"

namespace aw {
namespace {

TEST(BenchCli, TinyClipJsonHasEveryField) {
  test::TempDir dir("bench_cli");
  test::RenderBundledScenario("approach_with_crossing", dir / "clip", 320, 240, 24);

  const std::string json_path = dir / "bench.json";
  const test::CommandResult r =
      test::RunAerowatch("bench " + test::ShellQuote(dir / "clip/clip.mp4") + " --reps 2 --json " +
                         test::ShellQuote(json_path));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("320x240"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("allocator"), std::string::npos) << r.output;

  const nlohmann::json j = nlohmann::json::parse(ReadFileText(json_path));
  EXPECT_EQ(j.at("reps").get<int>(), 2);
  EXPECT_FALSE(j.at("allocator").get<std::string>().empty());
  EXPECT_EQ(j.at("load_average").size(), 3u);
  ASSERT_EQ(j.at("clips").size(), 1u);
  const nlohmann::json& c = j.at("clips")[0];
  EXPECT_EQ(c.at("width_px").get<int>(), 320);
  EXPECT_EQ(c.at("height_px").get<int>(), 240);
  EXPECT_EQ(c.at("size").get<std::string>(), "320x240");
  EXPECT_EQ(c.at("frames").get<int>(), 24);
  for (const char* mode : {"decode", "textbook", "aerowatch"}) {
    SCOPED_TRACE(mode);
    const nlohmann::json& m = c.at(mode);
    const double fps = m.at("fps").get<double>();
    EXPECT_GT(fps, 0);
    EXPECT_NEAR(m.at("ms_per_frame").get<double>() * fps, 1000.0, 1e-6);
    ASSERT_EQ(m.at("rep_fps").size(), 2u);
    // Median of two repetitions = their mean.
    EXPECT_NEAR(fps, 0.5 * (m.at("rep_fps")[0].get<double>() + m.at("rep_fps")[1].get<double>()),
                1e-9 * fps);
    EXPECT_GE(m.at("threads").get<int>(), 1);
  }
  const double aw_fps = c.at("aerowatch").at("fps").get<double>();
  EXPECT_NEAR(c.at("speedup_vs_textbook").get<double>(),
              aw_fps / c.at("textbook").at("fps").get<double>(), 1e-9 * aw_fps);
  EXPECT_NEAR(c.at("ratio_to_decode").get<double>(),
              c.at("aerowatch").at("ms_per_frame").get<double>() /
                  c.at("decode").at("ms_per_frame").get<double>(),
              1e-9);
  EXPECT_GT(c.at("peak_rss_mb").get<double>(), 1.0);
  const nlohmann::json& st = c.at("aerowatch_stages");
  for (const char* stage :
       {"decode", "pyramid", "flow", "features", "homography", "warp", "difference", "threshold",
        "morphology", "blobs", "tbd", "track", "total"}) {
    SCOPED_TRACE(stage);
    ASSERT_TRUE(st.contains(stage));
    EXPECT_GE(st.at(stage).at("median_ms").get<double>(), 0);
    EXPECT_GE(st.at(stage).at("p95_ms").get<double>(), st.at(stage).at("median_ms").get<double>());
  }
  // Every frame runs the pipeline, so the total is at least the flow stage.
  EXPECT_GE(st.at("total").at("median_ms").get<double>(),
            st.at("flow").at("median_ms").get<double>());
  // The track-before-detect channel is off by default: its stage takes no time.
  EXPECT_EQ(st.at("tbd").at("p95_ms").get<double>(), 0.0);
}

TEST(BenchCli, TimesTheTrackBeforeDetectChannelAsItsOwnStageWhenItIsOn) {
  test::TempDir dir("bench_cli_tbd");
  test::RenderBundledScenario("approach_with_crossing", dir / "clip", 320, 240, 24);
  const std::string json_path = dir / "bench.json";
  const test::CommandResult r = test::RunAerowatch(
      "bench " + test::ShellQuote(dir / "clip/clip.mp4") +
      " --reps 1 --no-textbook --set tbd.enabled=true --json " + test::ShellQuote(json_path));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(ReadFileText(json_path));
  const nlohmann::json& st = j.at("clips")[0].at("aerowatch_stages");
  const double tbd_ms = st.at("tbd").at("median_ms").get<double>();
  EXPECT_GT(tbd_ms, 0.0);
  // The channel's time is part of the frame's work.
  EXPECT_GE(st.at("total").at("median_ms").get<double>(), tbd_ms);
}

TEST(BenchCli, MissingVideoIsOneLineInputError) {
  const test::CommandResult r = test::RunAerowatch("bench /nonexistent/clip.mp4 --reps 1");
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/clip.mp4"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace aw
