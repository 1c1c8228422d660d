#include "core/homography/homography_params.hpp"

namespace aw {

const char* FallbackModelName(FallbackModel m) {
  switch (m) {
    case FallbackModel::kOff:
      return "off";
    case FallbackModel::kTranslation:
      return "translation";
    case FallbackModel::kSimilarity:
      return "similarity";
    case FallbackModel::kAffine:
      return "affine";
  }
  return "?";
}

const std::vector<FieldDesc<HomographyParams>>& HomographyParams::Fields() {
  using S = HomographyParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM_CHOICE(S, method, "robust estimator around the DLT", "ransac", "msac"),
      AW_PARAM(S, inlier_threshold_px, K::kFloat, 0.1, 20.0, 0.1,
               "reprojection error below which a match is an inlier (px)"),
      AW_PARAM(S, confidence, K::kFloat, 0.5, 0.99999, 0.001,
               "stop sampling at this probability of an outlier-free sample (0..1)"),
      AW_PARAM(S, max_iterations, K::kInt, 10, 100000, 10, "robust sampling iterations cap"),
      AW_PARAM(S, min_inliers, K::kInt, 4, 10000, 1,
               "fewer inliers than this flags the frame (count)"),
      AW_PARAM(S, max_scale_change, K::kFloat, 1.0, 10.0, 0.01,
               "largest frame-to-frame scale change accepted (ratio)"),
      AW_PARAM(S, max_anisotropy, K::kFloat, 1.0, 10.0, 0.01,
               "largest frame-to-frame shear, singular-value ratio of the affine part"),
      AW_PARAM(S, max_corner_uncertainty_px, K::kFloat, 0.0, 1000.0, 0.1,
               "flag the frame when the predicted corner error exceeds this (px, 0 = off)"),
      AW_PARAM(S, refine_iterations, K::kInt, 0, 100, 1,
               "Levenberg-Marquardt iterations on the inlier transfer error (0 = DLT only)"),
      AW_PARAM(S, photometric_iterations, K::kInt, 0, 50, 1,
               "direct-alignment steps refining the feature homography (0 = off)"),
      AW_PARAM(S, photometric_level, K::kInt, 0, 4, 1,
               "pyramid level of the direct alignment (0 = full resolution)"),
      AW_PARAM(S, photometric_samples, K::kInt, 200, 100000, 100,
               "strongest-gradient pixels used by the direct alignment (count)"),
      AW_PARAM(S, photometric_max_shift_px, K::kFloat, 0.1, 50.0, 0.1,
               "reject a direct alignment that moves the corners more than this (px)"),
      AW_PARAM(S, seed, K::kInt, 0, 1000000, 1, "random seed of the robust sampler"),
      AW_PARAM_CHOICE(S, fallback_model,
                      "lower-DOF model when the homography is unconstrained (sky): detect on "
                      "the smooth part only (off = the paper: no detection)",
                      "off", "translation", "similarity", "affine"),
      AW_PARAM(S, fallback_min_inliers, K::kInt, 3, 10000, 1,
               "fewest inliers of the fallback model for it to be used (count)"),
      AW_PARAM(S, fallback_inlier_threshold_px, K::kFloat, 0.1, 50.0, 0.1,
               "inlier threshold of the fallback model fit (px)"),
      AW_PARAM(S, texture_edge_grey, K::kFloat, 1.0, 255.0, 1.0,
               "fallback texture mask: 3x3 gradient above which a pixel is an edge (grey)"),
      AW_PARAM(S, texture_window_px, K::kInt, 3, 255, 2,
               "fallback texture mask: window of the edge density (px, odd)"),
      AW_PARAM(S, texture_max_edge_density, K::kFloat, 0.0, 1.0, 0.005,
               "fallback texture mask: edge share above which a window is textured (0..1)"),
      AW_PARAM(S, texture_min_region_frac, K::kFloat, 0.0, 1.0, 0.005,
               "fallback texture mask: smaller textured regions are objects, not ground (0..1)"),
      AW_PARAM(S, texture_margin_px, K::kInt, 0, 100, 1,
               "fallback texture mask: growth of the masked textured regions (px)"),
  };
  return fields;
}

bool HomographyParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  const int minimal = fallback_model == FallbackModel::kAffine       ? 3
                      : fallback_model == FallbackModel::kSimilarity ? 2
                                                                     : 1;
  if (fallback_model != FallbackModel::kOff && fallback_min_inliers < minimal + 2)
    errors->push_back(std::string(kStage) + ".fallback_min_inliers must be at least " +
                      std::to_string(minimal + 2) + " for the " +
                      FallbackModelName(fallback_model) + " fallback (got " +
                      std::to_string(fallback_min_inliers) + ")");
  if (texture_window_px % 2 == 0)
    errors->push_back(std::string(kStage) + ".texture_window_px must be odd (got " +
                      std::to_string(texture_window_px) + ")");
  return errors->size() == before;
}

}  // namespace aw
