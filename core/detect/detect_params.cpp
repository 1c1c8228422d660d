#include "core/detect/detect_params.hpp"

namespace aw {

const std::vector<FieldDesc<DetectParams>>& DetectParams::Fields() {
  using S = DetectParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM_CHOICE(S, threshold_mode, "fixed grey level (paper) or adaptive k x MAD noise",
                      "fixed", "adaptive"),
      AW_PARAM(S, threshold, K::kFloat, 1.0, 255.0, 1.0,
               "fixed mode: |difference| above this is motion (grey levels)"),
      AW_PARAM(S, adaptive_k, K::kFloat, 1.0, 50.0, 0.1,
               "adaptive mode: threshold in units of the robust noise sigma"),
      AW_PARAM(S, noise_quantile, K::kFloat, 0.05, 0.95, 0.05,
               "adaptive mode: quantile of |difference| the noise sigma is taken from (0.5 = MAD)"),
      AW_PARAM(S, adaptive_min_threshold, K::kFloat, 0.0, 255.0, 1.0,
               "adaptive mode: floor of the threshold (grey levels)"),
      AW_PARAM(S, brightness_compensation, K::kBool, 0, 1, 1,
               "remove a global gain/offset between the two frames before differencing"),
      AW_PARAM(S, edge_allowance, K::kFloat, 0.0, 5.0, 0.01,
               "threshold rises by this x the pixel's edge strength (3x3 grey range; 0 = off)"),
      AW_PARAM(S, edge_allowance_scale, K::kFloat, 0.0, 20.0, 0.1,
               "edge allowance at least this x the frame's median |difference| / edge strength "
               "(0 = off)"),
      AW_PARAM(S, edge_allowance_erode_above, K::kFloat, 0.0, 5.0, 0.01,
               "a frame whose edge allowance exceeds this is eroded anyway (0 = never)"),
      AW_PARAM_CHOICE(S, kernel_shape, "morphology kernel shape", "rect", "ellipse", "cross"),
      AW_PARAM(S, erode_size_px, K::kInt, 1, 31, 1, "erosion kernel side (px)"),
      AW_PARAM(S, erode_iterations, K::kInt, 0, 10, 1, "erosion passes (0 = off)"),
      AW_PARAM(S, erode_reconstruct, K::kBool, 0, 1, 1,
               "restore each component that survives erosion whole (opening by reconstruction)"),
      AW_PARAM(S, weak_seed_ratio, K::kFloat, 0.0, 20.0, 0.1,
               "an eroded-away component with a pixel above ratio x threshold is a weak candidate "
               "only unmatched confirmed tracks may take (0 = off)"),
      AW_PARAM(S, dilate_size_px, K::kInt, 1, 31, 1, "dilation kernel side (px)"),
      AW_PARAM(S, dilate_iterations, K::kInt, 0, 10, 1, "dilation passes (0 = off)"),
      AW_PARAM(S, min_area_px, K::kInt, 1, 100000, 1, "smallest blob kept (px^2)"),
      AW_PARAM(S, max_area_px, K::kInt, 1, 10000000, 1, "largest blob kept (px^2)"),
      AW_PARAM(S, min_raw_px, K::kInt, 0, 10000, 1,
               "fewest above-threshold pixels (before morphology) in a kept blob (0 = off)"),
  };
  return fields;
}

bool DetectParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  if (min_area_px > max_area_px)
    errors->push_back("detect.min_area_px must not exceed detect.max_area_px");
  if (edge_allowance_scale > 0 && edge_allowance <= 0)
    errors->push_back("detect.edge_allowance_scale needs detect.edge_allowance > 0");
  if (weak_seed_ratio > 0 && weak_seed_ratio < 1)
    errors->push_back("detect.weak_seed_ratio must be 0 (off) or at least 1");
  return errors->size() == before;
}

}  // namespace aw
