#include "core/track/track_params.hpp"

namespace aw {

const std::vector<FieldDesc<TrackParams>>& TrackParams::Fields() {
  using S = TrackParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, max_match_distance_px, K::kFloat, 1.0, 1000.0, 1.0,
               "nearest-neighbour gate between consecutive frames (px)"),
      AW_PARAM(S, min_area_growth, K::kFloat, 0.5, 3.0, 0.01,
               "per-frame area ratio an approaching object must reach (ratio)"),
  };
  return fields;
}

bool TrackParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

}  // namespace aw
