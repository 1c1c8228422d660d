#include "core/homography/homography_params.hpp"

namespace aw {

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
      AW_PARAM(S, min_inlier_coverage, K::kFloat, 0.0, 1.0, 0.01,
               "flag the frame when the inliers' convex hull covers less of it (0..1, 0 = off)"),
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
  };
  return fields;
}

bool HomographyParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

}  // namespace aw
