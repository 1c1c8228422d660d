#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/common/fs_util.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/video/video_writer.hpp"
#include "tests/detect_scene.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

std::vector<std::string> Lines(const std::string& path) {
  std::istringstream in(ReadFileText(path));
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Writes the in-test scene as an H.264 clip with gt.csv and gt_frames.csv.
void WriteSceneClip(const test::Scene& s, const std::string& dir) {
  std::filesystem::create_directories(dir);
  VideoWriterOptions o;
  o.crf = 16;
  {
    VideoWriter w(dir + "/clip.mp4", s.frames[0].cols, s.frames[0].rows, o);
    for (const cv::Mat& f : s.frames) w.Write(f);
    w.Close();
  }
  std::ofstream gt(dir + "/gt.csv"), gf(dir + "/gt_frames.csv");
  gf << "frame,time_s,h00,h01,h02,h10,h11,h12,h20,h21,h22,range_m_1\n";
  for (size_t k = 0; k < s.frames.size(); ++k) {
    const cv::Rect2d& b = s.object_box[k];
    if (!b.empty())
      gt << k + 1 << ",1," << b.x << "," << b.y << "," << b.width << "," << b.height << ",1,1,1\n";
    gf << k + 1 << "," << k / 30.0;
    for (int i = 0; i < 9; ++i) gf << "," << std::setprecision(12) << s.curr_from_prev[k].val[i];
    gf << ",100\n";
  }
}

TEST(DetectCli, WritesFramesAndDetectionsAndEvalScoresThem) {
  test::TempDir tmp("detect_cli");
  test::SceneOptions so;
  so.frames = 40;
  so.object_side_px = 7;
  const test::Scene s = test::MakeScene(so);
  WriteSceneClip(s, tmp / "gt");
  // The paper's one-frame difference: the moving object is one blob. The default three-frame
  // baseline also shows where it was three frames before (its ghost), which the tracker drops
  // (track.ghost_radius_rel); TrackCli and the scenario suites judge that.
  const auto r = test::RunAerowatch("detect " + test::ShellQuote(tmp / "gt/clip.mp4") + " --out " +
                                    test::ShellQuote(tmp / "run") +
                                    " --dump-frame 20 --set baseline.frames=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto frames = Lines(tmp / "run/frames.csv");
  ASSERT_EQ(frames.size(), 41u);
  EXPECT_EQ(frames[0].rfind("frame,time_s,features,new_features,discarded_features,inliers,", 0),
            0u);
  EXPECT_NE(frames[0].find("reprojection_error_px"), std::string::npos);
  EXPECT_EQ(frames[1].rfind("1,", 0), 0u);  // 1-based
  // Guided flow (the default): from the second frame on, the guides of this rigid textured
  // scene predict the other features, most of them need no second search, and frames.csv says
  // so; the first frame has nothing to track.
  const std::vector<FrameRow> rows = ReadFramesCsv(tmp / "run/frames.csv");
  ASSERT_EQ(rows.size(), 40u);
  EXPECT_FALSE(rows[0].flow_predicted);
  EXPECT_EQ(rows[0].flow_guided, 0);
  for (size_t k = 1; k < rows.size(); ++k) {
    EXPECT_TRUE(rows[k].flow_predicted) << "frame " << k + 1;
    EXPECT_GT(rows[k].flow_guided, 0) << "frame " << k + 1;
    EXPECT_LE(rows[k].flow_retried, rows[k].flow_guided / 4) << "frame " << k + 1;
  }
  const auto dets = Lines(tmp / "run/detections.csv");
  ASSERT_GE(dets.size(), 2u);
  EXPECT_EQ(dets[0], "frame,x,y,w,h,area,mean_diff");
  for (const char* png : {"features", "difference", "mask_raw", "mask", "detections"})
    EXPECT_TRUE(std::filesystem::exists(tmp / (std::string("run/frame_000020_") + png + ".png")))
        << png;

  const auto e = test::RunAerowatch("eval-detect --gt " + test::ShellQuote(tmp / "gt") +
                                    " --detections " + test::ShellQuote(tmp / "run") + " --json " +
                                    test::ShellQuote(tmp / "eval.json"));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("recall"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(ReadFileText(tmp / "eval.json"));
  EXPECT_EQ(j["frames"], 40);
  EXPECT_GE(j["recall"].get<double>(), 0.9);
  EXPECT_LE(j["false_per_frame"].get<double>(), 0.5);
  EXPECT_EQ(j["homography_frames_compared"], 39);
  EXPECT_LT(j["homography_error_mean_px"].get<double>(), 0.5);
}

TEST(DetectCli, BadInputIsOneLineErrorAndNoCrash) {
  test::TempDir tmp("detect_bad");
  const auto r = test::RunAerowatch("detect " + test::ShellQuote(tmp / "missing.mp4") + " --out " +
                                    test::ShellQuote(tmp / "run"));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("missing.mp4"), std::string::npos);
  const auto e = test::RunAerowatch("eval-detect --gt " + test::ShellQuote(tmp.path()) +
                                    " --detections " + test::ShellQuote(tmp / "run"));
  EXPECT_EQ(e.exit_code, 4) << e.output;
  EXPECT_NE(e.output.find("gt.csv"), std::string::npos);
}

}  // namespace
}  // namespace aw
