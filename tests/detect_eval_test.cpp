// The detection evaluation's textured-ground metrics (core/eval/detect_eval.hpp) on hand-made
// cases with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/clip_truth.hpp"
#include "core/eval/detect_eval.hpp"
#include "core/homography/homography.hpp"
#include "core/io/mot_io.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/run/track_run.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

TEST(GroundCornerError, UsesTheCornersOfTheTexturedRegion) {
  const cv::Size size(101, 81);  // columns x_k = 12.5 k
  // No texture in columns 0, 1 and 8; the region's top is row 50 at x = 25, row 60 at x = 87.5.
  const std::vector<double> top = {81, 81, 50, 40, 30, 40, 50, 60, 81};
  const double s = 1.01;  // b scales about the origin: the error at p is (s - 1) |p|
  const cv::Matx33d a = cv::Matx33d::eye(), b(s, 0, 0, 0, s, 0, 0, 0, 1);
  const double expected =
      (s - 1) *
      (std::hypot(25, 50) + std::hypot(87.5, 60) + std::hypot(25, 80) + std::hypot(87.5, 80)) / 4;
  EXPECT_NEAR(GroundCornerError(a, b, size, top), expected, 1e-9);
  // The whole image (every column textured from row 0) gives the image-corner error.
  EXPECT_NEAR(GroundCornerError(a, b, size, std::vector<double>(9, 0.0)),
              MeanCornerError(a, b, size), 1e-9);
  // A top above the image is clamped to row 0.
  EXPECT_NEAR(GroundCornerError(a, b, size, std::vector<double>(9, -30.0)),
              MeanCornerError(a, b, size), 1e-9);
  // No textured ground at all: unknown.
  EXPECT_TRUE(std::isnan(GroundCornerError(a, b, size, std::vector<double>(9, 81.0))));
  EXPECT_TRUE(std::isnan(GroundCornerError(a, b, size, {10.0})));
}

// A 200 x 100 clip of 3 frames: the true motion is a 2 px shift; the estimate adds a shear
// that is exact on the bottom row and wrong by c (99 - y) px higher up; the textured ground
// starts at row 50. Object 1 (always detected) is seen against ground, object 2 (never
// detected) against sky.
struct Case {
  std::string gt, run;
};
Case WriteCase(const test::TempDir& tmp, bool region_columns, double c) {
  Case k{tmp / "gt", tmp / "run"};
  EnsureOutputDir(k.gt);
  std::vector<MotRow> gt;
  std::vector<FrameRow> frames;
  std::vector<DetectionRow> dets;
  std::string csv = "frame,time_s,h00,h01,h02,h10,h11,h12,h20,h21,h22";
  if (region_columns) {
    csv += ",horizon_left_y_px,horizon_right_y_px,ground_fraction,textured_fraction";
    for (int i = 0; i < 9; ++i) csv += ",textured_top_y_px_" + std::to_string(i);
    csv += ",ground_share_1,ground_share_2";
  }
  csv += "\n";
  for (int f = 0; f < 3; ++f) {
    const double tx = f == 0 ? 0 : 2;
    csv += std::to_string(f + 1) + "," + std::to_string(f / 30.0) + ",1,0," + std::to_string(tx) +
           ",0,1,0,0,0,1";
    if (region_columns) {
      csv += ",40,40,0.6,0.5";
      for (int i = 0; i < 9; ++i) csv += ",50";
      csv += ",1,0";
    }
    csv += "\n";
    gt.push_back({f + 1, 1, 100, 70, 6, 6, 1, 1, 1});
    gt.push_back({f + 1, 2, 100, 10, 6, 6, 1, 1, 1});
    FrameRow r;
    r.frame_index = f;
    r.time_s = f / 30.0;
    r.homography_ok = f > 0;
    r.inliers = 50;
    r.curr_from_prev =
        f == 0 ? cv::Matx33d::eye() : cv::Matx33d(1, -c, 99 * c + tx, 0, 1, 0, 0, 0, 1);
    frames.push_back(r);
    DetectionRow d;
    d.frame_index = f;
    d.det.bbox_px = cv::Rect2d(101, 70, 6, 6);
    dets.push_back(d);
  }
  WriteFileAtomic(k.gt + "/gt.csv", FormatGtCsv(gt));
  WriteFileAtomic(k.gt + "/gt_frames.csv", csv);
  EnsureOutputDir(k.run);
  WriteDetectRun(k.run, "clip.mp4", cv::Size(200, 100), 30, frames, dets);
  return k;
}

TEST(DetectEval, SeparatesTheTexturedGroundFromTheWholeImage) {
  test::TempDir tmp("deteval_ground");
  const Case k = WriteCase(tmp, true, 0.02);
  const DetectEvalResult r = EvaluateDetections(k.gt, k.run);
  ASSERT_TRUE(r.has_true_homography);
  ASSERT_TRUE(r.has_ground_truth_region);
  // Whole image: top corners 0.02 * 99 px off, bottom corners exact.
  EXPECT_EQ(r.homography_error.frames_compared, 2);
  EXPECT_NEAR(r.homography_error.mean_px, 0.02 * 99 / 2, 1e-6);
  EXPECT_NEAR(r.homography_error.max_px, 0.02 * 99 / 2, 1e-6);
  // Textured ground: its top corners (row 50) 0.02 * 49 px off.
  EXPECT_EQ(r.ground_homography_error.frames_compared, 2);
  EXPECT_NEAR(r.ground_homography_error.mean_px, 0.02 * 49 / 2, 1e-6);
  EXPECT_NEAR(r.ground_homography_error.median_px, 0.02 * 49 / 2, 1e-6);
  // Recall: 3 of 6 object-frames; on textured ground 3 of 3.
  EXPECT_EQ(r.gt_objects_min_size, 6);
  EXPECT_NEAR(r.recall_min_size(), 0.5, 1e-12);
  EXPECT_EQ(r.gt_objects_textured, 3);
  EXPECT_NEAR(r.recall_textured_ground(), 1.0, 1e-12);
  // Per frame: frame 1 has no comparison, frames 2 and 3 both errors.
  ASSERT_EQ(r.per_frame.size(), 3u);
  EXPECT_TRUE(std::isnan(r.per_frame[0].corner_error_px));
  EXPECT_NEAR(r.per_frame[2].corner_error_px, 0.99, 1e-6);
  EXPECT_NEAR(r.per_frame[2].ground_corner_error_px, 0.49, 1e-6);
  EXPECT_NEAR(r.per_frame[2].textured_fraction, 0.5, 1e-12);
  EXPECT_EQ(r.per_frame[2].matched, 1);
  const std::string csv = FormatEvalFramesCsv(r.per_frame);
  EXPECT_NE(csv.find("\n3,1,50,0.9900,0.4900,0.5000,2,1,0\n"), std::string::npos) << csv;
  const nlohmann::json j = r.ToJson();
  EXPECT_NEAR(j["ground_homography_error_mean_px"].get<double>(), 0.49, 1e-6);
  EXPECT_NEAR(j["recall_textured_ground"].get<double>(), 1.0, 1e-12);
}

// With contrast_gl_<id> columns the textured-ground recall is also binned by how far each object
// stands out from what it hides. Object 1 (textured ground) has contrast 5, 20 and 30 in the
// three frames and is missed in frame 2; object 2 is seen against sky and is not counted.
TEST(DetectEval, BinsTheTexturedRecallByTheObjectsContrast) {
  test::TempDir tmp("deteval_contrast");
  const Case k = WriteCase(tmp, true, 0.0);
  std::string csv = ReadFileText(k.gt + "/gt_frames.csv");
  const char* contrast[3] = {",5,40\n", ",20,40\n", ",30,40\n"};
  std::string out;
  size_t pos = 0;
  for (int line = 0; line < 4; ++line) {
    const size_t eol = csv.find('\n', pos);
    out += csv.substr(pos, eol - pos) +
           (line == 0 ? ",contrast_gl_1,contrast_gl_2\n" : std::string(contrast[line - 1]));
    pos = eol + 1;
  }
  WriteFileAtomic(k.gt + "/gt_frames.csv", out);
  std::vector<FrameRow> frames;
  std::vector<DetectionRow> dets;
  ReadDetectRun(k.run, &frames, &dets);
  dets.erase(dets.begin() + 1);  // frame 2's detection
  WriteDetectRun(k.run, "clip.mp4", cv::Size(200, 100), 30, frames, dets);

  const DetectEvalResult r = EvaluateDetections(k.gt, k.run);
  ASSERT_TRUE(r.has_contrast);
  EXPECT_EQ(r.gt_objects_textured, 3);
  EXPECT_EQ(r.gt_matched_textured, 2);
  // Default: contrast >= 24 grey levels, frame 3 only.
  EXPECT_EQ(r.gt_objects_contrasted, 1);
  EXPECT_NEAR(r.recall_textured_contrasted(), 1.0, 1e-12);
  ASSERT_EQ(r.contrast_bands.size(), std::size(kContrastBandEdgesGl));
  const auto band = [&](double min_gl) {
    for (const ContrastBand& b : r.contrast_bands)
      if (b.min_gl == min_gl) return std::make_pair(b.matched, b.objects);
    return std::make_pair(-1, -1);
  };
  EXPECT_EQ(band(0), std::make_pair(1, 1));
  EXPECT_EQ(band(8), std::make_pair(0, 0));
  EXPECT_EQ(band(16), std::make_pair(0, 1));
  EXPECT_EQ(band(24), std::make_pair(1, 1));
  EXPECT_EQ(band(48), std::make_pair(0, 0));
  EXPECT_TRUE(std::isinf(r.contrast_bands.back().max_gl));
  const nlohmann::json j = r.ToJson();
  EXPECT_EQ(j["min_contrast_gl"].get<double>(), 24.0);
  EXPECT_EQ(j["contrast_bands"].size(), r.contrast_bands.size());
  EXPECT_NEAR(j["contrast_bands"][2]["recall"].get<double>(), 0.0, 1e-12);
  EXPECT_TRUE(j["contrast_bands"][1]["recall"].is_null());  // no object-frame in 8-16
  EXPECT_TRUE(j["contrast_bands"].back()["max_gl"].is_null());

  DetectEvalOptions low;
  low.min_contrast_gl = 10;
  const DetectEvalResult r10 = EvaluateDetections(k.gt, k.run, low);
  EXPECT_EQ(r10.gt_objects_contrasted, 2);
  EXPECT_NEAR(r10.recall_textured_contrasted(), 0.5, 1e-12);
}

// gt_frames.csv from before the textured-ground columns: the whole-image error as before, the
// textured-ground numbers unknown (null in JSON), never 0.
TEST(DetectEval, OldGroundTruthHasNoTexturedGroundNumbers) {
  test::TempDir tmp("deteval_old");
  const Case k = WriteCase(tmp, false, 0.02);
  const DetectEvalResult r = EvaluateDetections(k.gt, k.run);
  EXPECT_TRUE(r.has_true_homography);
  EXPECT_FALSE(r.has_ground_truth_region);
  EXPECT_NEAR(r.homography_error.mean_px, 0.99, 1e-6);
  EXPECT_EQ(r.ground_homography_error.frames_compared, 0);
  EXPECT_EQ(r.gt_objects_textured, 0);
  const nlohmann::json j = r.ToJson();
  EXPECT_TRUE(j["ground_homography_error_mean_px"].is_null());
  EXPECT_TRUE(j["recall_textured_ground"].is_null());
  EXPECT_TRUE(j["recall_textured_contrasted"].is_null());
  EXPECT_TRUE(r.contrast_bands.empty());
}

// LoadClipTruth joins gt.csv's boxes with gt_frames.csv's per-object columns by frame and id;
// a missing column or an empty cell reads NaN, a clip without gt.csv has no truth, and a
// malformed gt_frames.csv is an input error naming the file.
TEST(ClipTruth, JoinsTheBoxesWithTheirContrastAndGroundShare) {
  test::TempDir tmp("clip_truth");
  WriteFileAtomic(tmp / "gt.csv",
                  "1,1,10,20,6,4,1,1,1\n3,1,12,20,6,4,1,1,1\n3,2,50,60,8,8,0,1,1\n");
  std::string frames = "frame,time_s,h00,h01,h02,h10,h11,h12,h20,h21,h22";
  frames += ",ground_share_1,ground_share_2,contrast_gl_1,contrast_gl_2\n";
  frames += "1,0,1,0,0,0,1,0,0,0,1,0.500,,30.25,\n";
  frames += "2,0.033,1,0,0,0,1,0,0,0,1,,,,\n";
  frames += "3,0.067,1,0,0,0,1,0,0,0,1,1.000,0.000,12.50,\n";
  WriteFileAtomic(tmp / "gt_frames.csv", frames);
  const auto t = LoadClipTruth(tmp.path());
  ASSERT_EQ(t.size(), 3u);
  ASSERT_EQ(t[0].size(), 1u);
  EXPECT_TRUE(t[1].empty());
  ASSERT_EQ(t[2].size(), 2u);
  EXPECT_DOUBLE_EQ(t[0][0].contrast_gl, 30.25);
  EXPECT_DOUBLE_EQ(t[0][0].ground_share, 0.5);
  EXPECT_EQ(t[2][0].box.id, 1);
  EXPECT_DOUBLE_EQ(t[2][0].box.x_px, 12.0);
  EXPECT_DOUBLE_EQ(t[2][0].contrast_gl, 12.5);
  EXPECT_EQ(t[2][1].box.id, 2);
  EXPECT_EQ(t[2][1].box.conf, 0.0);
  EXPECT_TRUE(std::isnan(t[2][1].contrast_gl));  // empty cell
  EXPECT_DOUBLE_EQ(t[2][1].ground_share, 0.0);

  WriteFileAtomic(tmp / "gt_frames.csv", "frame,time_s\n1,0\n");
  EXPECT_THROW(LoadClipTruth(tmp.path()), Error);
  std::filesystem::remove(tmp / "gt_frames.csv");
  const auto boxes_only = LoadClipTruth(tmp.path());
  ASSERT_EQ(boxes_only.size(), 3u);
  EXPECT_TRUE(std::isnan(boxes_only[0][0].contrast_gl));
  EXPECT_TRUE(std::isnan(boxes_only[0][0].ground_share));
  std::filesystem::remove(tmp / "gt.csv");
  EXPECT_TRUE(LoadClipTruth(tmp.path()).empty());
}

}  // namespace
}  // namespace aw
