// Direct-alignment refinement of the frame-to-frame homography (core/homography/
// photometric_refine.hpp): on a synthetic textured frame pair with a known homography, a feature
// estimate that is about 1 px off is pulled onto the truth, also through a brightness change and
// a moving occluder; a flat frame or a correction beyond the shift limit keeps the input.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "core/homography/homography.hpp"
#include "core/homography/photometric_refine.hpp"

namespace aw {
namespace {

const cv::Size kSize(320, 240);

// Band-limited random texture (ground-like): smoothed uniform noise, contrast stretched.
cv::Mat Texture(unsigned seed) {
  cv::Mat noise(kSize, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::Mat out;
  cv::normalize(noise, out, 20, 235, cv::NORM_MINMAX, CV_8U);
  return out;
}

// curr(x) = prev(H^-1 x): the true curr_from_prev is H.
cv::Mat Warp(const cv::Mat& prev, const cv::Matx33d& h) {
  cv::Mat curr;
  cv::warpPerspective(prev, curr, h, prev.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  return curr;
}

const cv::Matx33d kTruth(0.998, -0.012, 3.1, 0.011, 1.003, -2.2, 1.5e-5, -1.0e-5, 1);
// The truth with its translation off by ~0.7 px and a small rotation error (the feature
// estimate's typical error on a blurred frame is below that).
const cv::Matx33d kStart = cv::Matx33d(1, -0.003, 0.8, 0.003, 1, -0.6, 0, 0, 1) * kTruth;

HomographyParams Refining(int iterations = 10) {
  HomographyParams p;
  p.photometric_iterations = iterations;
  p.photometric_samples = 3000;
  return p;
}

TEST(PhotometricRefine, PullsAnOffEstimateOntoTheTruth) {
  const cv::Mat prev = Texture(1);
  const cv::Mat curr = Warp(prev, kTruth);
  ASSERT_GT(MeanCornerError(kStart, kTruth, kSize), 0.6);
  cv::Matx33d h = kStart;
  PhotometricRefiner refiner;
  const PhotometricRefineResult r = refiner.Refine(prev, curr, 0, kSize, Refining(), &h);
  ASSERT_TRUE(r.applied) << r.reason;
  EXPECT_LT(MeanCornerError(h, kTruth, kSize), 0.05);
  EXPECT_LT(r.rms_after, r.rms_before);
  EXPECT_GT(r.samples, 1000);
  EXPECT_NEAR(r.shift_px, MeanCornerError(kStart, kTruth, kSize), 0.1);
}

TEST(PhotometricRefine, WorksOnAPyramidLevelInFullResolutionPixels) {
  const cv::Mat prev = Texture(2);
  const cv::Mat curr = Warp(prev, kTruth);
  cv::Mat prev1, curr1;
  cv::pyrDown(prev, prev1);
  cv::pyrDown(curr, curr1);
  cv::Matx33d h = kStart;
  PhotometricRefiner refiner;
  const PhotometricRefineResult r = refiner.Refine(prev1, curr1, 1, kSize, Refining(), &h);
  ASSERT_TRUE(r.applied) << r.reason;
  EXPECT_LT(MeanCornerError(h, kTruth, kSize), 0.15);
}

TEST(PhotometricRefine, IgnoresAGlobalBrightnessChange) {
  const cv::Mat prev = Texture(3);
  cv::Mat curr;
  Warp(prev, kTruth).convertTo(curr, CV_8U, 1.25, -12);  // an exposure step between the frames
  cv::Matx33d h = kStart;
  PhotometricRefiner refiner;
  const PhotometricRefineResult r = refiner.Refine(prev, curr, 0, kSize, Refining(), &h);
  ASSERT_TRUE(r.applied) << r.reason;
  EXPECT_LT(MeanCornerError(h, kTruth, kSize), 0.08);
}

TEST(PhotometricRefine, IsNotPulledByAMovingObject) {
  const cv::Mat prev = Texture(4);
  cv::Mat curr = Warp(prev, kTruth);
  // An independently moving textured object over ~10 % of the frame.
  Texture(5)(cv::Rect(0, 0, 90, 80)).copyTo(curr(cv::Rect(200, 120, 90, 80)));
  cv::Matx33d h = kStart;
  PhotometricRefiner refiner;
  const PhotometricRefineResult r = refiner.Refine(prev, curr, 0, kSize, Refining(), &h);
  ASSERT_TRUE(r.applied) << r.reason;
  EXPECT_LT(MeanCornerError(h, kTruth, kSize), 0.1);
}

TEST(PhotometricRefine, FlatFrameKeepsTheInput) {
  const cv::Mat flat(kSize, CV_8U, cv::Scalar(128));
  cv::Matx33d h = kStart;
  PhotometricRefiner refiner;
  const PhotometricRefineResult r = refiner.Refine(flat, flat, 0, kSize, Refining(), &h);
  EXPECT_FALSE(r.applied);
  EXPECT_NE(r.reason.find("textured"), std::string::npos) << r.reason;
  EXPECT_EQ(h, kStart);
}

TEST(PhotometricRefine, CorrectionBeyondTheShiftLimitKeepsTheInput) {
  const cv::Mat prev = Texture(6);
  const cv::Mat curr = Warp(prev, kTruth);
  HomographyParams p = Refining();
  p.photometric_max_shift_px = 0.3;  // the needed correction is ~0.7 px
  cv::Matx33d h = kStart;
  PhotometricRefiner refiner;
  const PhotometricRefineResult r = refiner.Refine(prev, curr, 0, kSize, p, &h);
  EXPECT_FALSE(r.applied);
  EXPECT_GT(r.shift_px, 0.3);
  EXPECT_EQ(h, kStart);
}

TEST(PhotometricRefine, IsDeterministic) {
  const cv::Mat prev = Texture(7);
  const cv::Mat curr = Warp(prev, kTruth);
  cv::Matx33d a = kStart, b = kStart;
  PhotometricRefiner r1, r2;
  r1.Refine(prev, curr, 0, kSize, Refining(5), &a);
  r2.Refine(prev, curr, 0, kSize, Refining(5), &b);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace aw
