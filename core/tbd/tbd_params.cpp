#include "core/tbd/tbd_params.hpp"

namespace aw {

const std::vector<FieldDesc<TbdParams>>& TbdParams::Fields() {
  using S = TbdParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, enabled, K::kBool, 0, 1, 1,
               "run the track-before-detect channel; its candidates feed tracks as weak ones"),
      AW_PARAM(S, hfov_deg, K::kFloat, 5.0, 170.0, 1.0,
               "horizontal field of view for the rotation-only homography (degrees)"),
      AW_PARAM(S, structuring_px, K::kInt, 3, 31, 2,
               "close-minus-open structuring element side per pyramid level (px, odd)"),
      AW_PARAM(S, levels, K::kInt, 1, 3, 1,
               "pyramid levels filtered (1 = full resolution; 3 = targets up to 4 x element)"),
      AW_PARAM(S, cell_px, K::kInt, 1, 16, 1,
               "integration grid cell side (px, a multiple of 2^(levels - 1))"),
      AW_PARAM_CHOICE(S, pooling, "a cell's response: its pixels' largest or mean response", "max",
                      "mean"),
      AW_PARAM(S, clutter_window_cells, K::kInt, 3, 63, 2,
               "window for the local clutter mean and spread (cells, odd)"),
      AW_PARAM(S, noise_floor_gl, K::kFloat, 0.1, 50.0, 0.1,
               "smallest clutter spread used to standardise the response (grey levels)"),
      AW_PARAM(S, z_clip_sigma, K::kFloat, 0.5, 100.0, 0.5,
               "standardised response clipped to this before integration (clutter spreads)"),
      AW_PARAM(S, bias_sigma, K::kFloat, 0.0, 10.0, 0.05,
               "drift subtracted per frame from the standardised response (clutter spreads)"),
      AW_PARAM(S, memory, K::kFloat, 0.0, 1.0, 0.01,
               "share of the statistic kept per frame (effective length 1 / (1 - memory))"),
      AW_PARAM(S, search_radius_cells, K::kInt, 0, 3, 1,
               "Viterbi predecessor search radius after rotation compensation (cells)"),
      AW_PARAM(S, threshold, K::kFloat, 0.1, 1000.0, 0.5,
               "statistic a candidate reaches (clutter spreads x frames)"),
      AW_PARAM(S, max_candidates, K::kInt, 1, 1000, 1, "most candidates per frame"),
  };
  return fields;
}

bool TbdParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  if (structuring_px % 2 == 0) errors->push_back("tbd.structuring_px must be odd");
  if (clutter_window_cells % 2 == 0) errors->push_back("tbd.clutter_window_cells must be odd");
  if (levels >= 1 && levels <= 3 && cell_px % (1 << (levels - 1)) != 0)
    errors->push_back("tbd.cell_px must be a multiple of 2^(tbd.levels - 1)");
  return errors->size() == before;
}

}  // namespace aw
