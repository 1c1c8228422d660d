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

// With the paper's one-frame difference (the moving object is one blob; see
// DetectScenario.RecallCrossingOnly for the three-frame baseline's ghosts).
TEST(Pipeline, TexturedSceneHomographyWithinHalfPixelAndObjectDetected) {
  test::SceneOptions o;
  const test::Scene s = test::MakeScene(o);
  for (ThresholdMode mode : {ThresholdMode::kFixed, ThresholdMode::kAdaptive}) {
    Params p;
    p.baseline.frames = 1;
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
  // The mask is the raw disc (9 px across) and the dilations' 4 px around it, nothing else.
  EXPECT_GE(cv::countNonZero(out.mask_raw), cv::countNonZero(out.mask) / 5);
  EXPECT_LE(cv::countNonZero(out.mask), 17 * 17);
}

TEST(Pipeline, RedetectRerunsOnlyTheDetectionStage) {
  test::SceneOptions o;
  o.frames = 5;  // the last frames have the full three-frame baseline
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

// A restored checkpoint continues as the sequential run does: with a one-frame baseline from
// the next frame on, with baseline.frames = N once the frames after a checkpoint at least N back
// are replayed (the ring refills).
TEST(Pipeline, CheckpointRestoreGivesTheSameNextFrame) {
  test::SceneOptions o;
  o.frames = 6;
  const test::Scene s = test::MakeScene(o);
  Params one;
  one.baseline.frames = 1;
  Pipeline a(one);
  for (int k = 0; k < 3; ++k) a.Process(k, 0, s.frames[static_cast<size_t>(k)]);
  const Pipeline::Checkpoint c = a.Save();
  const FrameResultPtr ra = a.Process(3, 0, s.frames[3]);
  Pipeline b(one);
  b.Restore(c);
  const FrameResultPtr rb = b.Process(3, 0, s.frames[3]);
  EXPECT_EQ(ra->homography.curr_from_prev, rb->homography.curr_from_prev);
  ASSERT_FALSE(ra->detection.detections.empty());
  EXPECT_EQ(ra->detection.detections.size(), rb->detection.detections.size());

  Pipeline seq;  // baseline.frames = 3
  ASSERT_EQ(seq.params().baseline.frames, 3);
  seq.Process(0, 0, s.frames[0]);
  const Pipeline::Checkpoint c0 = seq.Save();
  FrameResultPtr r_seq;
  for (int k = 1; k < 6; ++k) r_seq = seq.Process(k, 0, s.frames[static_cast<size_t>(k)]);
  Pipeline replay;
  replay.Restore(c0);
  FrameResultPtr r_replay;
  for (int k = 1; k < 6; ++k) r_replay = replay.Process(k, 0, s.frames[static_cast<size_t>(k)]);
  EXPECT_EQ(r_seq->baseline.frames, 3);
  EXPECT_EQ(r_replay->baseline.frames, 3);
  ASSERT_FALSE(r_seq->detection.detections.empty());
  ASSERT_EQ(r_seq->detection.detections.size(), r_replay->detection.detections.size());
  for (size_t i = 0; i < r_seq->detection.detections.size(); ++i)
    EXPECT_EQ(r_seq->detection.detections[i].bbox_px, r_replay->detection.detections[i].bbox_px);
}

TEST(ExtendedIou, GrowsSmallBoxesToHundredSquarePixels) {
  // Two 4x4 boxes 3 px apart: plain IoU 0, extended IoU of two 10x10 boxes 3 px apart = 0.54.
  EXPECT_NEAR(ExtendedIou({0, 0, 4, 4}, {3, 0, 4, 4}), 70.0 / 130.0, 1e-9);
  EXPECT_NEAR(ExtendedIou({0, 0, 20, 20}, {0, 0, 20, 20}), 1.0, 1e-12);
  EXPECT_NEAR(ExtendedIou({0, 0, 20, 20}, {100, 0, 20, 20}), 0.0, 1e-12);
}

// Identity camera motion over a smooth ramp (no texture), so every difference is ours.
struct FlatPair {
  cv::Mat prev, curr;
  HomographyResult h;
  FlatPair() {
    prev.create(240, 320, CV_8U);
    for (int r = 0; r < prev.rows; ++r)
      for (int c = 0; c < prev.cols; ++c) prev.at<uchar>(r, c) = static_cast<uchar>(60 + c / 8);
    curr = prev.clone();
    h.ok = true;
    h.status = HomographyStatus::kOk;
  }
  void Add(const cv::Rect& r, int delta) { curr(r) += cv::Scalar(delta); }
};

DetectParams FixedAt25() {
  DetectParams p;
  p.threshold_mode = ThresholdMode::kFixed;
  p.threshold = 25;
  p.brightness_compensation = false;
  return p;
}

TEST(Detector, QuantileNoiseEstimateMatchesTheMadAtTheMedianAndSurvivesZeroInflation) {
  EXPECT_NEAR(HalfNormalQuantile(0.5) * 1.4826, 1.0, 1e-4);
  EXPECT_NEAR(HalfNormalQuantile(0.9), 1.6449, 1e-3);
  // |difference| of sigma 4 noise on 30 % of the pixels, exactly 0 on the rest (copied blocks).
  cv::Mat d(200, 200, CV_8U, cv::Scalar(0));
  cv::Mat noise(200, 60, CV_32F);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  noise = cv::abs(noise);
  noise.convertTo(d(cv::Rect(0, 0, 60, 200)), CV_8U);
  const cv::Mat valid(d.size(), CV_8U, cv::Scalar(255));
  EXPECT_LT(MaskedQuantileInterpolated(d, valid, 0.5, nullptr), 0.5);  // the MAD collapses
  long long n = 0;
  const double q90 = MaskedQuantileInterpolated(d, valid, 0.9, &n);
  EXPECT_EQ(n, 200 * 200);
  EXPECT_GT(q90, 2.0);  // the 0.67-quantile of the noisy 30 % (4 x 0.97 = 3.9)
}

TEST(Detector, AreaFilterKeepsAThinTargetThatErosionErasesAndDropsSpecks) {
  FlatPair f;
  f.Add({100, 100, 6, 2}, 60);  // 6 x 2 px: a 3x3 erosion leaves nothing
  f.Add({200, 60, 1, 1}, 60);   // a one-pixel speck
  f.Add({40, 180, 2, 1}, 60);   // a two-pixel speck
  Detector det;
  DetectionFrame opened, filtered;
  DetectParams p = FixedAt25();  // erosion on (the paper's opening)
  det.Run(f.prev, f.curr, f.h, p, &opened, nullptr);
  EXPECT_TRUE(opened.detections.empty());
  p.erode_iterations = 0;
  p.min_raw_px = 4;
  det.Run(f.prev, f.curr, f.h, p, &filtered, nullptr);
  ASSERT_EQ(filtered.detections.size(), 1u);
  EXPECT_TRUE(filtered.detections[0].bbox_px.contains({102.5, 100.5}));
}

TEST(Detector, ReconstructionKeepsTheThinWingsThatErosionCutsOff) {
  // A 5 x 5 fuselage with 1-px-high wings, 40 px span in all: erosion keeps only the fuselage,
  // and the paper's opening reports a box around it alone; reconstruction restores the wings.
  FlatPair f;
  f.Add({148, 100, 5, 5}, 60);
  f.Add({130, 102, 40, 1}, 60);
  f.Add({60, 60, 12, 1}, 60);  // a thin streak with no thick part: removed either way
  Detector det;
  DetectionFrame opened, rebuilt;
  DetectParams p = FixedAt25();
  p.dilate_iterations = 0;
  p.erode_reconstruct = false;
  det.Run(f.prev, f.curr, f.h, p, &opened, nullptr);
  ASSERT_EQ(opened.detections.size(), 1u);
  EXPECT_LT(opened.detections[0].bbox_px.width, 6);
  p.erode_reconstruct = true;
  det.Run(f.prev, f.curr, f.h, p, &rebuilt, nullptr);
  ASSERT_EQ(rebuilt.detections.size(), 1u);
  EXPECT_EQ(rebuilt.detections[0].bbox_px, cv::Rect2d(130, 100, 40, 5));
  EXPECT_EQ(rebuilt.detections[0].area_px, 25 + 40 - 5);
}

// Two lines 2 px thick that a 3 px erosion erases: one at (100, 100) 60 grey levels bright (above
// 2 x the threshold of 25), one at (200, 60) 30 bright (above the threshold, below twice it).
FlatPair WithThinLines() {
  FlatPair f;
  f.Add({100, 100, 14, 2}, 60);
  f.Add({200, 60, 14, 2}, 30);
  return f;
}

TEST(Detector, WeakCandidatesAreTheStrongComponentsErosionErasedAndNeverDetections) {
  // The thin lines, and a 12 x 8 target that survives the erosion.
  FlatPair f = WithThinLines();
  f.Add({40, 40, 12, 8}, 60);
  Detector det;
  DetectParams p = FixedAt25();
  EXPECT_EQ(p.weak_seed_ratio, 2.0);  // on by default
  p.weak_seed_ratio = 0;
  DetectionFrame out;
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  ASSERT_EQ(out.detections.size(), 1u);
  EXPECT_TRUE(out.weak_detections.empty());  // off
  const Detection kept = out.detections[0];
  p.weak_seed_ratio = 2;
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  // The detections do not change; the bright line is a weak candidate, dilated as a detection
  // is (two 5 x 5 passes reach 4 px per side), its area and mean difference the dilated
  // component's.
  ASSERT_EQ(out.detections.size(), 1u);
  EXPECT_EQ(out.detections[0].bbox_px, kept.bbox_px);
  ASSERT_EQ(out.weak_detections.size(), 1u);
  const Detection& w = out.weak_detections[0];
  EXPECT_EQ(w.bbox_px, cv::Rect2d(96, 96, 22, 10));
  EXPECT_NEAR(w.centroid_px.x, 106.5, 1e-9);
  EXPECT_NEAR(w.centroid_px.y, 100.5, 1e-9);
  EXPECT_GT(w.area_px, 14 * 2);
  EXPECT_NEAR(w.mean_diff, 60.0 * 28 / w.area_px, 1e-9);
  p.weak_seed_ratio = 2.5;  // 62.5: the line is not strong enough
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  EXPECT_TRUE(out.weak_detections.empty());
  p.weak_seed_ratio = 1;  // both lines; the surviving target is never a weak candidate
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  ASSERT_EQ(out.weak_detections.size(), 2u);
  EXPECT_EQ(out.weak_detections[0].bbox_px, cv::Rect2d(196, 56, 22, 10));
  EXPECT_EQ(out.weak_detections[1].bbox_px, cv::Rect2d(96, 96, 22, 10));
  std::vector<std::string> errors;
  p.weak_seed_ratio = 0.5;
  EXPECT_FALSE(p.Check(&errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("detect.weak_seed_ratio"), std::string::npos) << errors[0];
}

TEST(Detector, EdgeAllowanceRejectsMisregisteredTextureAndKeepsAThinMovingTarget) {
  // Left half: a blurred 8 px checkerboard, the current frame 0.5 px to the right of the
  // previous one while the homography says identity (a registration error). Right half: smooth
  // ground with a 1 x 6 px dark bar that moves 2 px, a difference only 1 px wide that a 3x3
  // erosion erases. Erosion off (min_raw_px instead), fixed threshold 25.
  cv::Mat board(240, 320, CV_32F, cv::Scalar(100));
  for (int r = 0; r < 240; ++r)
    for (int c = 0; c < 160; ++c) board.at<float>(r, c) = ((r / 8 + c / 8) % 2) ? 200.f : 40.f;
  cv::GaussianBlur(board, board, cv::Size(5, 5), 1.0);
  FlatPair f;
  board.convertTo(f.prev, CV_8U);
  const cv::Matx23d shift(1, 0, 0.5, 0, 1, 0);
  cv::Mat shifted;
  cv::warpAffine(board, shifted, shift, board.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  shifted.convertTo(f.curr, CV_8U);
  f.prev(cv::Rect(250, 100, 1, 6)) -= cv::Scalar(40);
  f.curr(cv::Rect(252, 100, 1, 6)) -= cv::Scalar(40);
  const cv::Rect2d bar(250, 100, 3, 6);
  Detector det;
  DetectParams p = FixedAt25();
  p.erode_iterations = 0;
  p.min_raw_px = 4;
  // Returns the above-threshold pixels on the board; *on_bar: detections matching the bar.
  const auto count = [&](const DetectionFrame& out, int* on_bar) {
    *on_bar = 0;
    for (const Detection& d : out.detections)
      if (Matches(d, bar)) ++*on_bar;
    return cv::countNonZero(out.mask_raw(cv::Rect(0, 0, 160, 240)));
  };
  int on_bar = 0;
  DetectionFrame out;
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  EXPECT_GT(count(out, &on_bar), 1000);  // the misregistered edges
  EXPECT_EQ(on_bar, 1);
  EXPECT_EQ(out.edge_allowance_used, 0.0);
  // A fixed allowance: the edges need 25 + 0.6 x their grey range, the bar (where the other
  // frame has no edge) still 25.
  p.edge_allowance = 0.6;
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  EXPECT_EQ(count(out, &on_bar), 0);
  EXPECT_EQ(on_bar, 1);
  // Measured: the frame's own |difference| / edge strength sets it.
  p.edge_allowance = 0.01;
  p.edge_allowance_scale = 2;
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  EXPECT_GT(out.edge_allowance_used, 0.2);
  EXPECT_FALSE(out.edge_eroded);
  EXPECT_EQ(count(out, &on_bar), 0);
  EXPECT_EQ(on_bar, 1);
  // A frame whose measured allowance is above edge_allowance_erode_above is eroded as well: the
  // bar goes. Below the bound nothing changes.
  p.edge_allowance_erode_above = 0.15;
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  EXPECT_TRUE(out.edge_eroded);
  count(out, &on_bar);
  EXPECT_EQ(on_bar, 0);
  p.edge_allowance_erode_above = 4.0;
  det.Run(f.prev, f.curr, f.h, p, &out, nullptr);
  EXPECT_FALSE(out.edge_eroded);
  count(out, &on_bar);
  EXPECT_EQ(on_bar, 1);
  p.edge_allowance_erode_above = 0;
  // With erosion instead (the default way of removing texture noise) the bar is gone.
  DetectParams eroded = FixedAt25();
  det.Run(f.prev, f.curr, f.h, eroded, &out, nullptr);
  count(out, &on_bar);
  EXPECT_EQ(on_bar, 0);
  std::vector<std::string> errors;
  p.edge_allowance = 0;
  EXPECT_FALSE(p.Check(&errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("detect.edge_allowance_scale"), std::string::npos) << errors[0];
}

// A homography-fallback frame differences the smooth sky only, where the few edges are a
// target's own: a growing aircraft (its outline differs all round, and both frames have an
// edge there) would read a high measured allowance and raise its own bar. So the allowance is
// not applied there, and the aircraft is found as with the plain threshold.
TEST(Detector, EdgeAllowanceStaysOffOnAHomographyFallbackFrame) {
  cv::Mat prev(240, 320, CV_8U, cv::Scalar(170)), curr = prev.clone();
  cv::ellipse(prev, cv::Point(160, 120), cv::Size(20, 6), 0, 0, 360, cv::Scalar(70), cv::FILLED);
  cv::ellipse(curr, cv::Point(160, 120), cv::Size(24, 8), 0, 0, 360, cv::Scalar(70), cv::FILLED);
  cv::GaussianBlur(prev, prev, cv::Size(5, 5), 1.2);
  cv::GaussianBlur(curr, curr, cv::Size(5, 5), 1.2);
  BaselineFrame base;
  base.gray = prev;
  base.frames = 1;
  DetectParams p = FixedAt25();
  p.erode_iterations = 0;
  p.min_raw_px = 6;
  p.edge_allowance = 0.1;
  p.edge_allowance_scale = 2;
  const cv::Rect2d aircraft(136, 112, 49, 17);
  const auto raw_on_aircraft = [&](const DetectionFrame& out) {
    return cv::countNonZero(out.mask_raw(cv::Rect(130, 106, 61, 29)));
  };
  Detector det;
  // A full-homography frame: the measured allowance is high and thins the aircraft's outline.
  DetectionFrame full, fallback, plain;
  det.Run(curr, base, p, &full, nullptr);
  ASSERT_TRUE(full.ran);
  EXPECT_GT(full.edge_allowance_used, 0.5);
  // The same frame as a fallback frame whose low-texture part is all of it.
  base.low_texture = cv::Mat(prev.size(), CV_8U, cv::Scalar(255));
  det.Run(curr, base, p, &fallback, nullptr);
  ASSERT_TRUE(fallback.ran);
  EXPECT_EQ(fallback.edge_allowance_used, 0.0);
  DetectParams off = p;
  off.edge_allowance = off.edge_allowance_scale = 0;
  det.Run(curr, base, off, &plain, nullptr);
  EXPECT_EQ(raw_on_aircraft(fallback), raw_on_aircraft(plain));
  EXPECT_GT(raw_on_aircraft(fallback), 2 * raw_on_aircraft(full));
  int on_aircraft = 0;
  for (const Detection& d : fallback.detections)
    if (Matches(d, aircraft)) ++on_aircraft;
  EXPECT_EQ(on_aircraft, 1);
}

}  // namespace
}  // namespace aw
