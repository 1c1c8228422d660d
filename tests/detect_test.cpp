#include <gtest/gtest.h>

#include "core/detect/detector.hpp"
#include "core/eval/detect_eval.hpp"
#include "core/homography/homography.hpp"
#include "core/pipeline/pipeline.hpp"
#include "tests/detect_scene.hpp"

namespace aw {
namespace {

bool Matches(const Detection& d, const cv::Rect2d& box) {
  return ExtendedIou(d.bbox_px, box) >= 0.2;
}

struct SceneScore {
  int frames = 0, object_frames = 0, object_hits = 0, false_dets = 0, h_ok = 0;
  double worst_corner_px = 0;
};

SceneScore RunScene(const test::Scene& s, const Params& params) {
  Pipeline pipe(params);
  SceneScore sc;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    const FrameResultPtr r = pipe.Process(static_cast<int>(k), k / 30.0, s.frames[k]);
    if (k == 0) {
      EXPECT_FALSE(r->homography.ok);
      EXPECT_EQ(r->homography.status, HomographyStatus::kNotComputed);
      EXPECT_TRUE(r->detection.detections.empty());
      continue;
    }
    ++sc.frames;
    if (r->homography.ok) {
      ++sc.h_ok;
      sc.worst_corner_px = std::max(
          sc.worst_corner_px,
          MeanCornerError(r->homography.curr_from_prev, s.curr_from_prev[k], s.frames[k].size()));
    }
    const cv::Rect2d& box = s.object_box[k];
    bool hit = false;
    for (const Detection& d : r->detection.detections) {
      if (!box.empty() && Matches(d, box))
        hit = true;
      else
        ++sc.false_dets;
    }
    if (!box.empty()) {
      ++sc.object_frames;
      sc.object_hits += hit ? 1 : 0;
    }
  }
  return sc;
}

TEST(Pipeline, TexturedSceneHomographyWithinHalfPixelAndObjectDetected) {
  test::SceneOptions o;
  const test::Scene s = test::MakeScene(o);
  for (ThresholdMode mode : {ThresholdMode::kFixed, ThresholdMode::kAdaptive}) {
    Params p;
    p.detect.threshold_mode = mode;
    const SceneScore sc = RunScene(s, p);
    EXPECT_EQ(sc.h_ok, sc.frames);
    EXPECT_LT(sc.worst_corner_px, 0.5);
    EXPECT_GE(sc.object_hits, sc.object_frames * 9 / 10) << "mode " << static_cast<int>(mode);
    EXPECT_LE(sc.false_dets, sc.frames / 2) << "mode " << static_cast<int>(mode);
  }
}

TEST(Pipeline, BackgroundOnlySceneRaisesAtMostHalfAFalseDetectionPerFrame) {
  test::SceneOptions o;
  o.object = false;
  o.pan_px = 4.0;
  o.rotate_rad = 0.004;
  o.seed = 12;
  const test::Scene s = test::MakeScene(o);
  const SceneScore sc = RunScene(s, Params{});
  EXPECT_EQ(sc.h_ok, sc.frames);
  EXPECT_LE(sc.false_dets, sc.frames / 2);
}

TEST(Pipeline, FeaturelessFramesAreFlaggedWithNoDetections) {
  test::SceneOptions o;
  o.featureless = true;
  o.object = false;
  o.frames = 5;
  const test::Scene s = test::MakeScene(o);
  Pipeline pipe;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    const FrameResultPtr r = pipe.Process(static_cast<int>(k), 0, s.frames[k]);
    EXPECT_FALSE(r->homography.ok);
    EXPECT_TRUE(r->no_homography());
    EXPECT_FALSE(r->detection.ran);
    EXPECT_TRUE(r->detection.detections.empty());
    EXPECT_TRUE(r->detection.mask.empty());
    if (k > 0) {
      EXPECT_EQ(r->homography.status, HomographyStatus::kTooFewMatches);
      EXPECT_FALSE(r->homography.reason.empty());
    }
  }
  // A uniform frame of another grey: still flagged, never a full-frame blob.
  const cv::Mat bright(s.frames[0].size(), CV_8U, cv::Scalar(200));
  const FrameResultPtr r = pipe.Process(static_cast<int>(s.frames.size()), 0, bright);
  EXPECT_FALSE(r->homography.ok);
  EXPECT_TRUE(r->detection.detections.empty());
}

TEST(Detector, AdaptiveThresholdIgnoresAGlobalBrightnessJumpThatFixedDoesNot) {
  test::SceneOptions o;
  o.frames = 2;
  o.object = true;
  const test::Scene s = test::MakeScene(o);
  cv::Mat brighter;
  s.frames[1].convertTo(brighter, CV_8U, 1.15, 12.0);  // exposure jump between the two frames
  HomographyResult h;
  h.ok = true;
  h.status = HomographyStatus::kOk;
  h.curr_from_prev = s.curr_from_prev[1];
  Detector det;
  DetectionFrame fixed, adaptive;
  DetectParams p;
  p.threshold_mode = ThresholdMode::kFixed;
  p.brightness_compensation = false;
  det.Run(s.frames[0], brighter, h, p, &fixed, nullptr);
  // Fixed: the jump itself crosses the threshold over a large part of the frame (whether that
  // ends up as many blobs or as blobs too large to keep, the mask is flooded).
  const double valid_px = cv::countNonZero(fixed.valid);
  EXPECT_GT(cv::countNonZero(fixed.mask_raw), 0.05 * valid_px);

  p.threshold_mode = ThresholdMode::kAdaptive;
  p.brightness_compensation = true;
  det.Run(s.frames[0], brighter, h, p, &adaptive, nullptr);
  EXPECT_NEAR(adaptive.gain, 1.15, 0.05);
  EXPECT_NEAR(adaptive.offset, 12.0, 5.0);
  int adaptive_false = 0, hit = 0;
  for (const auto& d : adaptive.detections) {
    if (Matches(d, s.object_box[1]))
      ++hit;
    else
      ++adaptive_false;
  }
  EXPECT_EQ(adaptive_false, 0);
  EXPECT_LT(cv::countNonZero(adaptive.mask_raw), 0.005 * valid_px);
  EXPECT_EQ(hit, 1) << "the moving object is still found";
}

TEST(Detector, WarpBorderNeverProducesDetectionsAndDetectionsAreConsistent) {
  // A large pan: a wide strip of the current frame has no previous pixel.
  const cv::Mat tex = test::MakeGroundTexture({480, 300}, 21);
  const cv::Mat prev = tex(cv::Rect(0, 0, 320, 240)).clone();
  cv::Mat curr = tex(cv::Rect(40, 20, 320, 240)).clone();
  cv::circle(curr, {200, 120}, 4, cv::Scalar(10), cv::FILLED);
  HomographyResult h;
  h.ok = true;
  h.curr_from_prev = cv::Matx33d(1, 0, -40, 0, 1, -20, 0, 0, 1);
  Detector det;
  DetectionFrame out;
  DetectParams p;
  p.threshold_mode = ThresholdMode::kFixed;
  det.Run(prev, curr, h, p, &out, nullptr);
  ASSERT_TRUE(out.ran);
  ASSERT_EQ(out.detections.size(), 1u);
  const Detection& d = out.detections[0];
  EXPECT_NEAR(d.centroid_px.x, 200, 1.0);
  EXPECT_NEAR(d.centroid_px.y, 120, 1.0);
  EXPECT_GE(d.area_px, p.min_area_px);
  EXPECT_GT(d.mean_diff, 0.5 * p.threshold);  // over the dilated component
  EXPECT_LE(d.mean_diff, 255.0);
  EXPECT_EQ(cv::countNonZero(out.valid(cv::Rect(280, 0, 40, 240))), 0);
  EXPECT_EQ(cv::countNonZero(out.diff(cv::Rect(280, 0, 40, 240))), 0);
  EXPECT_GE(cv::countNonZero(out.mask_raw), cv::countNonZero(out.mask) / 4);
}

TEST(Pipeline, RedetectRerunsOnlyTheDetectionStage) {
  test::SceneOptions o;
  o.frames = 3;
  const test::Scene s = test::MakeScene(o);
  Pipeline pipe;
  FrameResultPtr r;
  for (size_t k = 0; k < s.frames.size(); ++k)
    r = pipe.Process(static_cast<int>(k), 0, s.frames[k]);
  ASSERT_TRUE(r->homography.ok);
  const cv::Mat mask_before = r->detection.mask.clone();
  DetectParams strict = pipe.params().detect;
  strict.threshold_mode = ThresholdMode::kFixed;
  strict.threshold = 250;
  const FrameResultPtr r2 = pipe.Redetect(*r, strict);
  EXPECT_EQ(r2->homography.curr_from_prev, r->homography.curr_from_prev);
  EXPECT_EQ(r2->features.kept_curr_px, r->features.kept_curr_px);
  EXPECT_EQ(r2->detection.threshold_used, 250);
  EXPECT_TRUE(r2->detection.detections.empty());
  EXPECT_FALSE(r->detection.detections.empty());
  // The original result's images were not touched.
  EXPECT_EQ(cv::norm(mask_before, r->detection.mask, cv::NORM_INF), 0);
}

TEST(Pipeline, CheckpointRestoreGivesTheSameNextFrame) {
  test::SceneOptions o;
  o.frames = 5;
  const test::Scene s = test::MakeScene(o);
  Pipeline a;
  for (int k = 0; k < 3; ++k) a.Process(k, 0, s.frames[static_cast<size_t>(k)]);
  const Pipeline::Checkpoint c = a.Save();
  const FrameResultPtr ra = a.Process(3, 0, s.frames[3]);
  Pipeline b;
  b.Restore(c);
  const FrameResultPtr rb = b.Process(3, 0, s.frames[3]);
  EXPECT_EQ(ra->homography.curr_from_prev, rb->homography.curr_from_prev);
  EXPECT_EQ(ra->detection.detections.size(), rb->detection.detections.size());
}

TEST(ExtendedIou, GrowsSmallBoxesToHundredSquarePixels) {
  // Two 4x4 boxes 3 px apart: plain IoU 0, extended IoU of two 10x10 boxes 3 px apart = 0.54.
  EXPECT_NEAR(ExtendedIou({0, 0, 4, 4}, {3, 0, 4, 4}), 70.0 / 130.0, 1e-9);
  EXPECT_NEAR(ExtendedIou({0, 0, 20, 20}, {0, 0, 20, 20}), 1.0, 1e-12);
  EXPECT_NEAR(ExtendedIou({0, 0, 20, 20}, {100, 0, 20, 20}), 0.0, 1e-12);
}

}  // namespace
}  // namespace aw
