#include "core/support/support_params.hpp"

// Default off (the paper). Measured on `eval-detect --suite` (recall over object-frames >= 3x3
// px / false detections per frame, adaptive threshold): with the default blob stage support
// only lowers recall (its false detections are few already); together with a more sensitive
// blob stage it meets the rule, e.g. detect.kernel_shape=rect, detect.erode_size_px=2,
// detect.hysteresis_ratio=0.6 and support.enabled=true, window_frames=4, min_hits=4,
// radius_px=1: bird_only 0.931 / 0.15, ground_vehicle_only 0.958 / 0.09, paper_head_on_circle
// 0.917 / 0.27, crossing_only 0.968 / 0.17, background_only_turn - / 0.14, and in `eval-suite`
// no warned object lost and no false warning added. Not the default: an object is reported
// only from its 4th consecutive detection (30-frame excerpts drop below 0.9), and two real
// clips get worse (docs/experiments/2026-12-24-removed-switches.md).
namespace aw {

const std::vector<FieldDesc<SupportParams>>& SupportParams::Fields() {
  using S = SupportParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, enabled, K::kBool, 0, 1, 1,
               "report and track only detections seen at the same compensated place before "
               "(off = the paper: every detection)"),
      AW_PARAM(S, window_frames, K::kInt, 1, 30, 1,
               "N: frames in the window, the current one included"),
      AW_PARAM(S, min_hits, K::kInt, 1, 30, 1,
               "M: frames of the window with a detection at the place, the current one included"),
      AW_PARAM(S, radius_px, K::kFloat, 0.0, 50.0, 0.5,
               "match gate per frame of gap: centroid distance after compensation (px)"),
      AW_PARAM(S, size_slack, K::kFloat, 0.0, 2.0, 0.05,
               "match gate grows by this x the larger box side (fraction)"),
  };
  return fields;
}

bool SupportParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  if (min_hits > window_frames)
    errors->push_back("support.min_hits=" + std::to_string(min_hits) +
                      " must not exceed support.window_frames=" + std::to_string(window_frames));
  return errors->size() == before;
}

}  // namespace aw
