#include <gtest/gtest.h>

#include <random>

#include <opencv2/calib3d.hpp>

#include "core/homography/homography.hpp"

namespace aw {
namespace {

// A random plausible-to-wild homography: rotation, scale, shear, translation, perspective.
cv::Matx33d RandomHomography(std::mt19937& rng, double perspective = 2e-4) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double a = 0.3 * u(rng), s = 1.0 + 0.2 * u(rng);
  cv::Matx33d h(s * std::cos(a) + 0.05 * u(rng), -s * std::sin(a) + 0.05 * u(rng), 40 * u(rng),
                s * std::sin(a) + 0.05 * u(rng), s * std::cos(a) + 0.05 * u(rng), 40 * u(rng),
                perspective * u(rng), perspective * u(rng), 1.0);
  return h;
}

double RelativeError(const cv::Matx33d& a, const cv::Matx33d& b) {
  const cv::Matx33d an = a * (1.0 / a(2, 2)), bn = b * (1.0 / b(2, 2));
  return cv::norm(an - bn) / cv::norm(bn);
}

void MakePairs(const cv::Matx33d& h, int n, double noise_px, double outlier_fraction,
               std::mt19937& rng, std::vector<cv::Point2f>* src, std::vector<cv::Point2f>* dst,
               std::vector<char>* is_outlier = nullptr) {
  std::uniform_real_distribution<double> ux(0, 640), uy(0, 480);
  std::normal_distribution<double> nz(0, 1);
  std::uniform_real_distribution<double> u01(0, 1);
  src->clear();
  dst->clear();
  if (is_outlier) is_outlier->clear();
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p(ux(rng), uy(rng));
    cv::Point2d q = ApplyHomography(h, p);
    const bool out = u01(rng) < outlier_fraction;
    if (out) {
      q = cv::Point2d(ux(rng), uy(rng));
    } else {
      q += cv::Point2d(noise_px * nz(rng), noise_px * nz(rng));
    }
    src->emplace_back(p);
    dst->emplace_back(q);
    if (is_outlier) is_outlier->push_back(out ? 1 : 0);
  }
}

TEST(NormalizedDlt, RecoversRandomHomographiesExactlyFromNoiseFreePoints) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0, 640), uy(0, 480);
  for (int n : {4, 5, 10, 100}) {
    double worst = 0;
    for (int trial = 0; trial < 100; ++trial) {
      const cv::Matx33d h = RandomHomography(rng, 1e-3);
      std::vector<cv::Point2d> src, dst;
      for (int i = 0; i < n; ++i) {
        src.emplace_back(ux(rng), uy(rng));
        dst.push_back(ApplyHomography(h, src.back()));
      }
      const auto est = NormalizedDlt(src, dst);
      ASSERT_TRUE(est.has_value()) << "n " << n << " trial " << trial;
      worst = std::max(worst, RelativeError(*est, h));
    }
    EXPECT_LE(worst, 1e-6) << "n " << n;
  }
}

TEST(NormalizedDlt, FloatPointsRecoverToFloatPrecisionAndRejectTooFewOrCoincident) {
  std::mt19937 rng(6);
  const cv::Matx33d h = RandomHomography(rng);
  std::vector<cv::Point2f> src, dst;
  MakePairs(h, 60, 0.0, 0.0, rng, &src, &dst);
  const auto est = NormalizedDlt(src, dst);
  ASSERT_TRUE(est.has_value());
  EXPECT_LE(RelativeError(*est, h), 1e-5);  // bounded by float rounding of the inputs
  src.resize(3);
  dst.resize(3);
  EXPECT_FALSE(NormalizedDlt(src, dst).has_value());
  std::vector<cv::Point2f> same(10, cv::Point2f(5, 5));
  EXPECT_FALSE(NormalizedDlt(same, same).has_value());
}

TEST(HomographyEstimator, ExactOnNoiseFreeMatchesAndDeterministicForASeed) {
  std::mt19937 rng(3);
  const cv::Matx33d h = RandomHomography(rng, 1e-4);
  std::vector<cv::Point2f> src, dst;
  MakePairs(h, 150, 0.0, 0.0, rng, &src, &dst);
  HomographyParams p;
  p.max_scale_change = 2.0;
  p.max_anisotropy = 2.0;
  HomographyEstimator est;
  HomographyResult a, b;
  est.Estimate(src, dst, {640, 480}, p, &a);
  est.Estimate(src, dst, {640, 480}, p, &b);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_LE(RelativeError(a.curr_from_prev, h), 1e-6);
  EXPECT_EQ(a.inliers, 150);
  EXPECT_LT(a.residual_px, 1e-3);
  EXPECT_EQ(a.curr_from_prev, b.curr_from_prev);
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(HomographyEstimator, AccuracyDegradesGracefullyWithPixelNoise) {
  HomographyParams p;
  p.inlier_threshold_px = 6.0;
  p.max_scale_change = 2.0;
  p.max_anisotropy = 2.0;
  HomographyEstimator est;
  std::vector<double> errs;
  for (double sigma : {0.1, 0.5, 1.0, 2.0}) {
    double sum = 0;
    std::mt19937 rng(21);
    for (int trial = 0; trial < 10; ++trial) {
      const cv::Matx33d h = RandomHomography(rng, 1e-4);
      std::vector<cv::Point2f> src, dst;
      MakePairs(h, 200, sigma, 0.0, rng, &src, &dst);
      HomographyResult r;
      est.Estimate(src, dst, {640, 480}, p, &r);
      ASSERT_TRUE(r.ok) << r.reason;
      sum += MeanCornerError(r.curr_from_prev, h, {640, 480});
    }
    errs.push_back(sum / 10);
    // 200 points: the corner error stays well below the per-point noise.
    EXPECT_LT(errs.back(), 0.6 * sigma) << "sigma " << sigma;
  }
  for (size_t i = 1; i < errs.size(); ++i) EXPECT_GT(errs[i], errs[i - 1]);
}

TEST(HomographyEstimator, RecoversWith40PercentOutliers) {
  for (RobustMethod m : {RobustMethod::kRansac, RobustMethod::kMsac}) {
    std::mt19937 rng(8);
    HomographyParams p;
    p.method = m;
    p.max_scale_change = 2.0;
    p.max_anisotropy = 2.0;
    HomographyEstimator est;
    for (int trial = 0; trial < 10; ++trial) {
      const cv::Matx33d h = RandomHomography(rng, 1e-4);
      std::vector<cv::Point2f> src, dst;
      std::vector<char> outlier;
      MakePairs(h, 250, 0.3, 0.4, rng, &src, &dst, &outlier);
      HomographyResult r;
      est.Estimate(src, dst, {640, 480}, p, &r);
      ASSERT_TRUE(r.ok) << r.reason;
      EXPECT_LT(MeanCornerError(r.curr_from_prev, h, {640, 480}), 0.3);
      int true_in = 0, found_in = 0, false_in = 0;
      for (size_t i = 0; i < src.size(); ++i) {
        if (!outlier[i]) ++true_in;
        if (!outlier[i] && r.inlier_mask[i]) ++found_in;
        if (outlier[i] && r.inlier_mask[i]) {
          // A random outlier can land within the threshold by chance; it must really fit.
          const cv::Point2d d = ApplyHomography(h, src[i]) - cv::Point2d(dst[i]);
          if (std::hypot(d.x, d.y) > 2 * p.inlier_threshold_px) ++false_in;
        }
      }
      EXPECT_GE(found_in, true_in * 95 / 100);
      EXPECT_EQ(false_in, 0);
      EXPECT_LT(r.iterations, p.max_iterations);  // adaptive count stopped early
    }
  }
}

TEST(HomographyEstimator, AgreesWithOpenCvFindHomographyOnTheSameInliers) {
  std::mt19937 rng(13);
  HomographyParams p;
  p.max_scale_change = 2.0;
  p.max_anisotropy = 2.0;
  HomographyEstimator est;
  for (int trial = 0; trial < 10; ++trial) {
    const cv::Matx33d h = RandomHomography(rng, 1e-4);
    std::vector<cv::Point2f> src, dst;
    MakePairs(h, 200, 0.5, 0.3, rng, &src, &dst);
    HomographyResult r;
    est.Estimate(src, dst, {640, 480}, p, &r);
    ASSERT_TRUE(r.ok);
    std::vector<cv::Point2f> s_in, d_in;
    for (size_t i = 0; i < src.size(); ++i)
      if (r.inlier_mask[i]) {
        s_in.push_back(src[i]);
        d_in.push_back(dst[i]);
      }
    const cv::Mat cvh = cv::findHomography(s_in, d_in, 0);  // least squares on all given
    ASSERT_FALSE(cvh.empty());
    const cv::Matx33d ocv(cvh);
    // Algebraic (ours) and geometric (OpenCV's LM refinement) least squares differ slightly
    // under 0.5 px noise; both must be about equally close to the truth.
    const cv::Size sz(640, 480);
    EXPECT_LT(MeanCornerError(r.curr_from_prev, ocv, sz), 0.25) << trial;
    EXPECT_LT(MeanCornerError(r.curr_from_prev, h, sz), 1.5 * MeanCornerError(ocv, h, sz) + 0.05)
        << trial;
  }
}

TEST(HomographyEstimator, FlagsTooFewDegenerateAndImplausible) {
  HomographyParams p;
  HomographyEstimator est;
  HomographyResult r;
  std::vector<cv::Point2f> src{{1, 1}, {50, 3}, {9, 70}}, dst = src;
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, HomographyStatus::kTooFewMatches);
  EXPECT_FALSE(r.reason.empty());

  src.clear();
  for (int i = 0; i < 40; ++i) src.emplace_back(10.0f * i, 5.0f * i + 3);  // one line
  est.Estimate(src, src, {640, 480}, p, &r);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, HomographyStatus::kDegenerate);

  std::mt19937 rng(2);
  const cv::Matx33d zoom2(2, 0, -320, 0, 2, -240, 0, 0, 1);  // 2x zoom in one frame
  MakePairs(zoom2, 100, 0.0, 0.0, rng, &src, &dst);
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, HomographyStatus::kImplausible);
  const cv::Matx33d shear(1, 0.6, 0, 0, 1, 0, 0, 0, 1);
  MakePairs(shear, 100, 0.0, 0.0, rng, &src, &dst);
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_EQ(r.status, HomographyStatus::kImplausible);
}

// Matches only in a thin strip at the bottom of the frame (ground under a featureless sky):
// the model is unconstrained over the rest of the frame, so the frame is flagged; the same
// number of noisy matches spread over the frame is accepted and refined to within 0.5 px.
TEST(HomographyEstimator, FlagsAModelPinnedOnlyByAStripAndAcceptsSpreadMatches) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> ux(0, 639), strip(440, 479), uy(0, 479);
  const cv::Matx33d truth(1.01, 0.02, 3.0, -0.015, 0.995, -2.0, 2e-5, -1e-5, 1);
  const auto pairs = [&](bool spread, std::vector<cv::Point2f>* src,
                         std::vector<cv::Point2f>* dst) {
    src->clear();
    dst->clear();
    for (int i = 0; i < 25; ++i) {
      const cv::Point2d p(ux(rng), spread ? uy(rng) : strip(rng));
      const cv::Point2d q = ApplyHomography(truth, p);
      src->emplace_back(p);
      dst->emplace_back(static_cast<float>(q.x + noise(rng)), static_cast<float>(q.y + noise(rng)));
    }
  };
  HomographyParams p;
  HomographyEstimator est;
  HomographyResult r;
  std::vector<cv::Point2f> src, dst;
  pairs(false, &src, &dst);
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, HomographyStatus::kDegenerate) << r.reason;
  pairs(true, &src, &dst);
  est.Estimate(src, dst, {640, 480}, p, &r);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_LT(MeanCornerError(r.curr_from_prev, truth, {640, 480}), 0.5);
}

}  // namespace
}  // namespace aw
