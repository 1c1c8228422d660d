// Parameters of the frame-to-frame homography stage (paper §II.B): normalised DLT inside a
// robust estimator, with plausibility checks that flag a frame instead of producing garbage.
#pragma once

#include <string>
#include <vector>

#include "core/params/param_desc.hpp"

namespace aw {

enum class RobustMethod { kRansac = 0, kMsac = 1 };

struct HomographyParams {
  RobustMethod method = RobustMethod::kMsac;
  // A correspondence is an inlier when its reprojection error is below this, in pixels.
  double inlier_threshold_px = 1.5;
  // Adaptive iteration count stops once this confidence of an outlier-free sample is reached.
  double confidence = 0.995;
  // Upper bound on robust-estimator iterations.
  int max_iterations = 500;
  // Fewer inliers than this and the frame is flagged as having no usable homography.
  int min_inliers = 12;
  // Largest accepted change of scale between consecutive frames (ratio, >1): sqrt|det A|.
  double max_scale_change = 1.3;
  // Largest accepted shear/anisotropy between consecutive frames: ratio of the singular values
  // of the affine part.
  double max_anisotropy = 1.3;
  // Fewer than this share of the frame area (0..1) inside the convex hull of the inliers and
  // the frame is flagged: the model would be extrapolated over most of the frame (0 = off).
  double min_inlier_coverage = 0.0;
  // The frame is flagged when the predicted standard error of the corners' images (first-order
  // propagation of the inlier residuals, px) exceeds this: the inliers cover too little of the
  // frame to pin the model down there (0 = off).
  double max_corner_uncertainty_px = 2.0;
  // Levenberg-Marquardt iterations refining the inlier transfer error after the DLT refit
  // (0 = the DLT refit is final).
  int refine_iterations = 10;
  // Gauss-Newton steps of direct image alignment that refine the feature estimate on one
  // pyramid level (core/homography/photometric_refine.hpp; 0 = off, the paper's feature-only
  // homography).
  int photometric_iterations = 0;
  // Pyramid level of the direct alignment (0 = full resolution; each level halves the size).
  int photometric_level = 1;
  // Previous-frame pixels with the strongest gradient the direct alignment uses (count).
  int photometric_samples = 3000;
  // The direct alignment's model is rejected when it moves the image corners farther than this
  // from the feature estimate (mean over the four corners, full-resolution px).
  double photometric_max_shift_px = 2.0;
  // Seed of the robust estimator's random sampler (results are deterministic for a seed).
  int seed = 1;

  static constexpr const char* kStage = "homography";
  static const std::vector<FieldDesc<HomographyParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
