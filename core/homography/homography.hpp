// Frame-to-frame homography (paper §II.B): normalised DLT (Hartley-Zisserman alg. 4.2) solved
// with Eigen's SVD, inside RANSAC or MSAC with an adaptive iteration count and a refit on all
// inliers, followed by plausibility checks that flag a frame instead of returning garbage.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/homography/homography_params.hpp"
#include "core/types/frame_result.hpp"

namespace aw {

// Normalised DLT on all given pairs (n >= 4): the H with dst ~ H src, scaled so h22 = 1 (or
// unit Frobenius norm when h22 is ~0). nullopt when the system is degenerate (n < 4, points
// coincide, rank deficient).
std::optional<cv::Matx33d> NormalizedDlt(const std::vector<cv::Point2f>& src,
                                         const std::vector<cv::Point2f>& dst);
// Same in double precision (relative error ~1e-12 on exact correspondences).
std::optional<cv::Matx33d> NormalizedDlt(const std::vector<cv::Point2d>& src,
                                         const std::vector<cv::Point2d>& dst);
// Same, on the pairs whose index is listed.
std::optional<cv::Matx33d> NormalizedDlt(const std::vector<cv::Point2f>& src,
                                         const std::vector<cv::Point2f>& dst,
                                         const std::vector<int>& index);

// Maps a point through H (homogeneous division). Non-finite when it maps to infinity.
cv::Point2d ApplyHomography(const cv::Matx33d& h, cv::Point2d p);

// Mean distance between the images of the four corners of a w x h image under a and under b,
// pixels (the homography error the evaluation reports).
double MeanCornerError(const cv::Matx33d& a, const cv::Matx33d& b, cv::Size image);

// Plausibility of a frame-to-frame homography for an image of this size: the local affine
// part at the image centre must keep orientation, change scale by at most max_scale_change and
// have a singular-value ratio of at most max_anisotropy, and the corners must map to finite
// points in front of the camera. Returns kOk or the failure (with *reason set).
HomographyStatus CheckPlausible(const cv::Matx33d& h, cv::Size image,
                                const HomographyParams& params, std::string* reason);

// Least-squares fit of a lower-DOF model (translation, similarity = rotation + uniform scale +
// translation, or affine) mapping src[i] to dst[i] over the listed pairs, as a 3x3 matrix with
// last row (0, 0, 1). nullopt for kOff, fewer pairs than the model's minimal sample (1, 2, 3)
// or a degenerate configuration (coincident or, for affine, collinear points).
std::optional<cv::Matx33d> FitLowDofModel(FallbackModel model, const std::vector<cv::Point2f>& src,
                                          const std::vector<cv::Point2f>& dst,
                                          const std::vector<int>& index);
// The same inside RANSAC on all pairs (minimal samples, an adaptive iteration count capped at
// max_iterations, deterministic for seed), then least-squares refits on the inliers (pairs
// within threshold_px). *inliers gets the final inliers' indices.
std::optional<cv::Matx33d> FitLowDofModelRobust(FallbackModel model,
                                                const std::vector<cv::Point2f>& src,
                                                const std::vector<cv::Point2f>& dst,
                                                double threshold_px, int max_iterations, int seed,
                                                std::vector<int>* inliers);

// The robust estimator: prev_px[i] -> curr_px[i]. Fills everything in HomographyResult except
// timing. Deterministic for params.seed. `image` is the frame size (for the plausibility check).
class HomographyEstimator {
 public:
  void Estimate(const std::vector<cv::Point2f>& prev_px, const std::vector<cv::Point2f>& curr_px,
                cv::Size image, const HomographyParams& params, HomographyResult* out);

 private:
  int CountInliers(const cv::Matx33d& h, const std::vector<cv::Point2f>& src,
                   const std::vector<cv::Point2f>& dst, double thr2, double* score,
                   std::vector<int>* inliers) const;
  // After a rejection as unconstrained: the fallback model into out->fallback* (when usable).
  void TryFallback(const std::vector<cv::Point2f>& prev_px, const std::vector<cv::Point2f>& curr_px,
                   cv::Size image, const HomographyParams& params, HomographyResult* out);
  std::vector<int> fallback_inliers_;
  std::vector<int> sample_, inliers_, best_inliers_;
};

}  // namespace aw
