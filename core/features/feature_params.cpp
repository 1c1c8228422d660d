#include "core/features/feature_params.hpp"

namespace aw {

const std::vector<FieldDesc<FeatureParams>>& FeatureParams::Fields() {
  using S = FeatureParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, target_total, K::kInt, 8, 4000, 1, "features kept alive in the frame (count)"),
      AW_PARAM(S, min_per_quadrant, K::kInt, 1, 1000, 1,
               "a quadrant below this many features is replenished (count; paper: 1)"),
      AW_PARAM(S, replenish_fraction, K::kFloat, 0.0, 1.0, 0.05,
               "below this fraction of target_total, quadrants under their share are topped up"),
      AW_PARAM(S, quality_level, K::kFloat, 0.0001, 1.0, 0.0001,
               "Shi-Tomasi min eigenvalue relative to the strongest corner (ratio)"),
      AW_PARAM(S, min_corner_strength, K::kFloat, 0.0, 10000.0, 0.5,
               "absolute floor of the corner's min eigenvalue ((grey levels/px)^2)"),
      AW_PARAM(S, min_distance_px, K::kFloat, 1.0, 200.0, 0.5,
               "minimum distance between corners (px)"),
      AW_PARAM(S, block_size_px, K::kInt, 3, 31, 2, "Shi-Tomasi gradient window (px, odd)"),
      AW_PARAM(S, border_margin_px, K::kInt, 0, 500, 1,
               "features this close to the image edge are discarded (px)"),
      AW_PARAM(S, lk_levels, K::kInt, 0, 8, 1, "LK pyramid levels above the base image (count)"),
      AW_PARAM(S, lk_window_px, K::kInt, 5, 101, 2, "LK search window side (px, odd)"),
      AW_PARAM(S, lk_iterations, K::kInt, 1, 200, 1, "LK iterations per pyramid level (count)"),
      AW_PARAM(S, lk_epsilon_px, K::kFloat, 0.0001, 1.0, 0.0001,
               "LK stops when the update is below this (px)"),
      AW_PARAM(S, fb_max_error_px, K::kFloat, 0.0, 50.0, 0.1,
               "forward-backward error above which a feature is dropped (px; 0 = off)"),
      AW_PARAM(S, fb_levels, K::kInt, 0, 8, 1,
               "pyramid levels of the backward track (count; capped at lk_levels)"),
      AW_PARAM(S, fb_window_px, K::kInt, 5, 101, 2,
               "LK window side of the backward track (px, odd; capped at lk_window_px)"),
      AW_PARAM(S, lk_guide_features, K::kInt, 0, 1000, 1,
               "features tracked over all LK levels to predict the others' flow (count; 0 = off)"),
      AW_PARAM(S, lk_guided_levels, K::kInt, 0, 8, 1,
               "LK levels searched from the guides' prediction (count; capped at lk_levels)"),
      AW_PARAM(S, lk_guided_window_px, K::kInt, 5, 101, 2,
               "LK window side of the search from the guides' prediction (px, odd; capped at "
               "lk_window_px)"),
      AW_PARAM(S, lk_gain_normalize, K::kBool, 0, 1, 1,
               "scale each frame to the previous frame's mean brightness before LK"),
  };
  return fields;
}

bool FeatureParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  if (block_size_px % 2 == 0) errors->push_back("features.block_size_px must be odd");
  if (lk_window_px % 2 == 0) errors->push_back("features.lk_window_px must be odd");
  if (fb_window_px % 2 == 0) errors->push_back("features.fb_window_px must be odd");
  if (lk_guided_window_px % 2 == 0) errors->push_back("features.lk_guided_window_px must be odd");
  if (lk_guide_features > 0 && lk_guide_features < 8)
    errors->push_back("features.lk_guide_features must be 0 (off) or at least 8");
  if (4 * min_per_quadrant > target_total)
    errors->push_back("features.min_per_quadrant x 4 must not exceed features.target_total");
  return errors->size() == before;
}

}  // namespace aw
