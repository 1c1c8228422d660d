// The homography fallback of featureless-sky frames (homography.fallback_model): the lower-DOF
// model fits, the estimator's fallback on an unconstrained frame, the texture mask, and the
// detection stage restricted to the mask.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "core/detect/detector.hpp"
#include "core/detect/texture_mask.hpp"
#include "core/homography/homography.hpp"

namespace aw {
namespace {

cv::Matx33d Similarity(double angle, double scale, double tx, double ty) {
  return {scale * std::cos(angle),
          -scale * std::sin(angle),
          tx,
          scale * std::sin(angle),
          scale * std::cos(angle),
          ty,
          0,
          0,
          1};
}

// n pairs src -> h(src) with src uniform in `region`, pixel noise, and a share of outliers.
void Pairs(const cv::Matx33d& h, int n, cv::Rect2d region, double noise_px, double outliers,
           std::mt19937& rng, std::vector<cv::Point2f>* src, std::vector<cv::Point2f>* dst) {
  std::uniform_real_distribution<double> ux(region.x, region.x + region.width),
      uy(region.y, region.y + region.height), u01(0, 1), off(-40, 40);
  std::normal_distribution<double> noise(0, noise_px);
  src->clear();
  dst->clear();
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p(ux(rng), uy(rng));
    cv::Point2d q = ApplyHomography(h, p);
    if (u01(rng) < outliers)
      q += cv::Point2d(off(rng), off(rng));
    else
      q += cv::Point2d(noise(rng), noise(rng));
    src->emplace_back(p);
    dst->emplace_back(q);
  }
}

double MaxAbsDiff(const cv::Matx33d& a, const cv::Matx33d& b) {
  double m = 0;
  for (int i = 0; i < 9; ++i) m = std::max(m, std::abs(a.val[i] - b.val[i]));
  return m;
}

std::vector<int> All(size_t n) {
  std::vector<int> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<int>(i);
  return v;
}

TEST(LowDofModel, ExactOnNoiseFreePairsForEachModel) {
  std::mt19937 rng(3);
  std::vector<cv::Point2f> src, dst;
  const cv::Matx33d t(1, 0, 12.5, 0, 1, -7.25, 0, 0, 1);
  const cv::Matx33d s = Similarity(0.05, 1.02, 30, -12);
  const cv::Matx33d a(1.03, 0.04, -9, -0.02, 0.98, 15, 0, 0, 1);
  for (const auto& [model, h] :
       {std::pair{FallbackModel::kTranslation, t}, std::pair{FallbackModel::kSimilarity, s},
        std::pair{FallbackModel::kAffine, a}}) {
    Pairs(h, 50, {0, 0, 640, 480}, 0.0, 0.0, rng, &src, &dst);
    const auto fit = FitLowDofModel(model, src, dst, All(src.size()));
    ASSERT_TRUE(fit) << FallbackModelName(model);
    // Float points: exact up to float rounding of the coordinates.
    EXPECT_LT(MaxAbsDiff(*fit, h), 1e-3) << FallbackModelName(model);
    EXPECT_EQ((*fit)(2, 0), 0.0);
    EXPECT_EQ((*fit)(2, 2), 1.0);
  }
  // A translation has no rotation, a similarity no shear, whatever the data.
  Pairs(a, 50, {0, 0, 640, 480}, 0.0, 0.0, rng, &src, &dst);
  const auto sim = FitLowDofModel(FallbackModel::kSimilarity, src, dst, All(src.size()));
  ASSERT_TRUE(sim);
  EXPECT_NEAR((*sim)(0, 0), (*sim)(1, 1), 1e-12);
  EXPECT_NEAR((*sim)(0, 1), -(*sim)(1, 0), 1e-12);
}

TEST(LowDofModel, RejectsTooFewOrDegeneratePairs) {
  const std::vector<cv::Point2f> one = {{10, 10}}, one_d = {{12, 11}};
  EXPECT_TRUE(FitLowDofModel(FallbackModel::kTranslation, one, one_d, {0}));
  EXPECT_FALSE(FitLowDofModel(FallbackModel::kSimilarity, one, one_d, {0}));
  EXPECT_FALSE(FitLowDofModel(FallbackModel::kOff, one, one_d, {0}));
  // Coincident points: no scale; collinear points: no affine.
  const std::vector<cv::Point2f> same = {{5, 5}, {5, 5}, {5, 5}};
  EXPECT_FALSE(FitLowDofModel(FallbackModel::kSimilarity, same, same, {0, 1, 2}));
  const std::vector<cv::Point2f> line = {{0, 0}, {10, 10}, {20, 20}};
  EXPECT_FALSE(FitLowDofModel(FallbackModel::kAffine, line, line, {0, 1, 2}));
}

TEST(LowDofModel, RobustFitRecoversWith40PercentOutliers) {
  std::mt19937 rng(11);
  std::vector<cv::Point2f> src, dst;
  const cv::Matx33d s = Similarity(-0.03, 0.99, -18, 6);
  Pairs(s, 200, {0, 0, 640, 480}, 0.3, 0.4, rng, &src, &dst);
  std::vector<int> inliers;
  const auto fit =
      FitLowDofModelRobust(FallbackModel::kSimilarity, src, dst, 2.0, 500, 1, &inliers);
  ASSERT_TRUE(fit);
  EXPECT_LT(MeanCornerError(*fit, s, {640, 480}), 0.3);
  EXPECT_GT(inliers.size(), 100u);
  EXPECT_LT(inliers.size(), 140u);
  // Deterministic for a seed.
  std::vector<int> again;
  const auto fit2 = FitLowDofModelRobust(FallbackModel::kSimilarity, src, dst, 2.0, 500, 1, &again);
  ASSERT_TRUE(fit2);
  EXPECT_EQ(MaxAbsDiff(*fit, *fit2), 0.0);
  EXPECT_EQ(inliers, again);
}

// Matches only on a strip along the bottom of the frame (the ground under a sky): the full
// homography is unconstrained there and rejected; with a fallback model the frame is marked as
// a fallback (still not ok) with that model, without one it is only flagged.
TEST(HomographyFallback, UnconstrainedFrameGetsTheLowerDofModel) {
  std::mt19937 rng(5);
  std::vector<cv::Point2f> src, dst;
  const cv::Matx33d s = Similarity(0.004, 1.001, 2.5, -1.5);
  Pairs(s, 60, {0, 470, 640, 8}, 0.5, 0.1, rng, &src, &dst);
  HomographyEstimator est;
  HomographyParams p;
  p.fallback_model = FallbackModel::kOff;
  HomographyResult r;
  est.Estimate(src, dst, {640, 480}, p, &r);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.status, HomographyStatus::kDegenerate) << r.reason;
  EXPECT_FALSE(r.fallback);

  p.fallback_model = FallbackModel::kSimilarity;
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, HomographyStatus::kDegenerate);
  ASSERT_TRUE(r.fallback) << r.reason;
  EXPECT_NE(r.reason.find("similarity fallback"), std::string::npos) << r.reason;
  EXPECT_GE(r.fallback_inliers, 45);  // 60 matches, 10 % outliers
  EXPECT_LT(r.fallback_residual_px, 1.5);
  // The similarity extrapolates over the whole frame far better than the rejected homography.
  EXPECT_LT(MeanCornerError(r.fallback_curr_from_prev, s, {640, 480}), 1.0);

  // Too few matches for the full model (min_inliers 12), enough for the similarity.
  Pairs(s, 10, {0, 0, 640, 480}, 0.3, 0.0, rng, &src, &dst);
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, HomographyStatus::kTooFewMatches);
  EXPECT_TRUE(r.fallback) << r.reason;
  EXPECT_LT(MeanCornerError(r.fallback_curr_from_prev, s, {640, 480}), 1.0);

  // A well-constrained frame never takes the fallback.
  Pairs(s, 120, {0, 0, 640, 480}, 0.5, 0.1, rng, &src, &dst);
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_FALSE(r.fallback);
}

// A smooth sky (a vertical gradient) over a textured strip, a small dark aircraft and a
// textured cloud in the sky.
cv::Mat SkyScene(cv::Point aircraft, bool cloud, std::mt19937& rng) {
  cv::Mat img(480, 640, CV_8UC1);
  for (int r = 0; r < img.rows; ++r) img.row(r).setTo(150 + r / 8);
  std::uniform_int_distribution<int> g(40, 200);
  for (int r = 408; r < 480; ++r)
    for (int c = 0; c < 640; ++c) img.at<uchar>(r, c) = static_cast<uchar>(g(rng));
  cv::GaussianBlur(img(cv::Rect(0, 408, 640, 72)), img(cv::Rect(0, 408, 640, 72)), {3, 3}, 0.8);
  if (cloud)
    for (int r = 60; r < 200; ++r)
      for (int c = 400; c < 600; ++c) img.at<uchar>(r, c) = static_cast<uchar>(g(rng));
  cv::rectangle(img, cv::Rect(aircraft.x, aircraft.y, 12, 4), cv::Scalar(60), cv::FILLED);
  cv::rectangle(img, cv::Rect(aircraft.x + 4, aircraft.y - 3, 4, 10), cv::Scalar(60), cv::FILLED);
  return img;
}

TEST(TextureMask, MasksTheGroundAndCloudsButNotACompactTargetInTheSky) {
  std::mt19937 rng(7);
  const cv::Mat img = SkyScene({200, 150}, true, rng);
  TextureMasker masker;
  const HomographyParams p;
  const cv::Mat low = masker.LowTextureMask(img, p);
  ASSERT_EQ(low.size(), img.size());
  ASSERT_EQ(low.type(), CV_8UC1);
  // Ground strip and a margin above it: masked.
  EXPECT_EQ(cv::countNonZero(low(cv::Rect(0, 400, 640, 80))), 0);
  // The cloud (28000 px, above texture_min_region_frac of the frame): masked.
  EXPECT_EQ(cv::countNonZero(low(cv::Rect(400, 60, 200, 140))), 0);
  // The aircraft and the sky around it: open.
  EXPECT_EQ(cv::countNonZero(low(cv::Rect(180, 130, 50, 40))), 50 * 40);
  // Most of the clear sky is open.
  EXPECT_GT(cv::countNonZero(low(cv::Rect(0, 0, 380, 360))), 0.95 * 380 * 360);
  // With the compact-region rule off, the aircraft's own edges are masked.
  HomographyParams all = p;
  all.texture_min_region_frac = 0;
  const cv::Mat low_all = masker.LowTextureMask(img, all);
  EXPECT_LT(cv::countNonZero(low_all(cv::Rect(200, 147, 12, 10))), 12 * 10);
  // The first mask is a published buffer: computing another one did not overwrite it.
  EXPECT_EQ(cv::countNonZero(low(cv::Rect(180, 130, 50, 40))), 50 * 40);
}

// The detection stage on a fallback frame: the base frame is misregistered by 2 px (the
// fallback model's error), which on the textured strip makes a band of false motion; with the
// low-texture mask only the aircraft, which moved in the sky, is detected.
TEST(TextureMask, DetectionOnTheLowTexturePartIgnoresAMisregisteredStrip) {
  std::mt19937 rng(9);
  const cv::Mat curr = SkyScene({300, 200}, false, rng);
  cv::Mat prev_scene = curr.clone();
  // The previous frame: the aircraft 5 px to the left, the whole scene 2 px lower.
  for (int r = 0; r < 408; ++r) prev_scene.row(r).setTo(150 + r / 8);
  cv::rectangle(prev_scene, cv::Rect(295, 200, 12, 4), cv::Scalar(60), cv::FILLED);
  cv::rectangle(prev_scene, cv::Rect(299, 197, 4, 10), cv::Scalar(60), cv::FILLED);
  cv::Mat prev;
  const cv::Matx23d down(1, 0, 0, 0, 1, 2);
  cv::warpAffine(prev_scene, prev, down, prev_scene.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  BaselineFrame base;
  base.gray = prev;
  base.frames = 1;  // identity: the 2 px shift is the misregistration
  Detector det;
  DetectParams dp;
  DetectionFrame plain, masked;
  det.Run(curr, base, dp, &plain, nullptr);
  ASSERT_TRUE(plain.ran);
  // Unmasked, the misregistered strip is motion (one strip-wide blob, beyond max_area_px).
  const cv::Rect strip(0, 410, 640, 70);
  EXPECT_GT(cv::countNonZero(plain.mask(strip)), 5000);

  TextureMasker masker;
  base.low_texture = masker.LowTextureMask(curr, HomographyParams{});
  det.Run(curr, base, dp, &masked, nullptr);
  ASSERT_TRUE(masked.ran);
  ASSERT_FALSE(masked.detections.empty());
  for (const Detection& d : masked.detections) {
    EXPECT_LT(d.bbox_px.y + d.bbox_px.height, 400) << d.bbox_px;
    EXPECT_NEAR(d.centroid_px.x, 303, 12);
    EXPECT_NEAR(d.centroid_px.y, 202, 8);
  }
  // Nothing is valid (so nothing can be detected) on the masked strip.
  EXPECT_EQ(cv::countNonZero(masked.valid(strip)), 0);
  EXPECT_EQ(cv::countNonZero(masked.mask(strip)), 0);
}

}  // namespace
}  // namespace aw
