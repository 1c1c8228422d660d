// Parameters of the frame-to-frame homography stage (paper §II.B): normalised DLT inside a
// robust estimator, with plausibility checks that flag a frame instead of producing garbage.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

enum class RobustMethod { kRansac = 0, kMsac = 1 };
// The lower-DOF model fitted when the full homography is rejected as unconstrained.
enum class FallbackModel { kOff = 0, kTranslation = 1, kSimilarity = 2, kAffine = 3 };
const char* FallbackModelName(FallbackModel m);  // "off", "translation", ...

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
  int photometric_iterations = 5;
  // Pyramid level of the direct alignment (0 = full resolution; each level halves the size).
  int photometric_level = 1;
  // Previous-frame pixels with the strongest gradient the direct alignment uses (count).
  int photometric_samples = 3000;
  // The direct alignment's model is rejected when it moves the image corners farther than this
  // from the feature estimate (mean over the four corners, full-resolution px).
  double photometric_max_shift_px = 2.0;
  // Seed of the robust estimator's random sampler (results are deterministic for a seed).
  int seed = 1;

  // Beyond the paper: when the full model is rejected as unconstrained (max_corner_uncertainty_px,
  // or too few matches or inliers for it), fit this lower-DOF model
  // robustly to the matches and let the detection stage run where the current frame is smooth (a
  // featureless sky), where a few px of misregistration change |difference| little. The frame stays
  // flagged (ok = false) and is marked as a fallback. off = the paper: no detection on such a
  // frame.
  FallbackModel fallback_model = FallbackModel::kSimilarity;
  // Fewest inliers of the fallback model for it to be used (count, >= the model's minimal
  // sample + 2). The fallback is also tried when there are too few matches or inliers for the
  // full model (min_inliers): a strip of ground at a grazing angle has few corners.
  int fallback_min_inliers = 6;
  // Inlier threshold of the fallback fit (px); the lower-DOF model cannot follow the strip's
  // perspective, so it is looser than inlier_threshold_px.
  double fallback_inlier_threshold_px = 3.0;
  // Texture mask of a fallback frame (core/detect/texture_mask.hpp): a pixel is an edge when
  // its 3x3 morphological gradient (max - min) exceeds this, in grey levels.
  double texture_edge_grey = 12.0;
  // Side of the square window over which the edge density is averaged (px, odd).
  int texture_window_px = 31;
  // A pixel is textured when more than this share of its window is edge (0..1).
  double texture_max_edge_density = 0.04;
  // Textured regions smaller than this share of the frame (0..1) are compact objects in the
  // sky (the target itself), not ground, and are not masked.
  double texture_min_region_frac = 0.02;
  // The textured (masked) regions are grown by this much (px): misregistered edges spill over.
  int texture_margin_px = 6;

  static constexpr const char* kStage = "homography";
  static const std::vector<FieldDesc<HomographyParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
