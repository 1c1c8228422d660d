#include "core/warning/collision_params.hpp"

namespace aw {

const std::vector<FieldDesc<CollisionParams>>& CollisionParams::Fields() {
  using S = CollisionParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, hfov_deg, K::kFloat, 1.0, 170.0, 0.5,
               "camera horizontal field of view; focal = (width/2)/tan(fov/2) (deg)"),
      AW_PARAM(S, meas_pos_px, K::kFloat, 0.01, 100.0, 0.01, "box centre std floor (px)"),
      AW_PARAM(S, meas_size_px, K::kFloat, 0.01, 100.0, 0.01, "box linear size std floor (px)"),
      AW_PARAM(S, meas_rel_size, K::kFloat, 0.0, 1.0, 0.01,
               "box centre and size stds at least this fraction of the size (ratio)"),
      AW_PARAM(S, edge_margin_px, K::kFloat, 0.0, 100.0, 0.5,
               "a box side this close to the frame edge (or the warped previous frame's edge) "
               "is clipped (px)"),
      AW_PARAM(S, clipped_rel_size, K::kFloat, 0.0, 2.0, 0.01,
               "extra relative std of a size inferred from one side and the aspect (ratio)"),
      AW_PARAM(S, noise_prior_boxes, K::kFloat, 0.5, 10000.0, 0.5,
               "weight of the stated box stds against the innovations' own scale (boxes)"),
      AW_PARAM(S, gate_nis_per_dof, K::kFloat, 1.0, 1e6, 0.5,
               "a box whose NIS per degree of freedom exceeds this is left out (ratio)"),
      AW_PARAM(S, max_gated_in_row, K::kInt, 0, 1000, 1,
               "boxes the gate may leave out in a row before one is fused anyway (count)"),
      AW_PARAM(S, accel_sizes_s2, K::kFloat, 0.001, 1000.0, 0.01,
               "relative acceleration std per axis (target sizes/s^2)"),
      AW_PARAM(S, init_speed_sizes_s, K::kFloat, 0.1, 10000.0, 0.5,
               "prior velocity std per axis at a track's first box (target sizes/s)"),
      AW_PARAM(S, min_measurements, K::kInt, 2, 1000, 1,
               "box updates before the estimate is used (count)"),
      AW_PARAM(S, min_measurements_imminent, K::kInt, 2, 1000, 1,
               "box updates before the estimate is used when waiting for min_measurements would "
               "outlast the collision (count)"),
      AW_PARAM(S, alert_horizon_s, K::kFloat, 0.1, 600.0, 0.1,
               "warn of a collision expected within this time (s)"),
      AW_PARAM(S, max_miss_sizes, K::kFloat, 0.0, 1000.0, 0.1,
               "a miss distance below this is a collision (target sizes)"),
      AW_PARAM(S, p_star, K::kFloat, 0.01, 0.999, 0.01,
               "warn when P(collision within the horizon), weighed with the aircraft evidence, "
               "reaches this"),
      AW_PARAM(S, aircraft_weight, K::kFloat, 0.0, 1.0, 0.01,
               "weight of the paper's approach probability's log-odds added to "
               "P(collision)'s (0 = ignored)"),
  };
  return fields;
}

bool CollisionParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

}  // namespace aw
