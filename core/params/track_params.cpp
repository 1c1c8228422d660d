#include "core/params/track_params.hpp"

namespace aw {

const std::vector<FieldDesc<TrackParams>>& TrackParams::Fields() {
  using S = TrackParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM_CHOICE(S, association,
                      "nearest = paper's greedy nearest neighbour; hungarian = gated optimal",
                      "nearest", "hungarian"),
      AW_PARAM(S, camera_compensation, K::kBool, 0, 1, 1,
               "carry tracks through the frame's homography before association"),
      AW_PARAM(S, max_match_distance_px, K::kFloat, 1.0, 1000.0, 1.0,
               "nearest-neighbour gate between consecutive frames (px)"),
      AW_PARAM(S, gate_mahalanobis_sq, K::kFloat, 0.5, 100.0, 0.1,
               "hungarian: squared Mahalanobis gate on the centre (chi2, 2 dof)"),
      AW_PARAM(S, max_area_ratio, K::kFloat, 1.1, 100.0, 0.1,
               "hungarian: largest area change between prediction and detection (ratio)"),
      AW_PARAM(S, min_area_growth, K::kFloat, 0.5, 3.0, 0.01,
               "per-frame area ratio an approaching object must reach (ratio)"),
      AW_PARAM(S, reset_on_no_growth, K::kBool, 0, 1, 1,
               "paper Fig. 3: restart a track whose area does not grow"),
      AW_PARAM(S, lifecycle, K::kBool, 0, 1, 1,
               "tentative/confirmed/coasting/deleted lifecycle (off: delete on first miss)"),
      AW_PARAM(S, confirm_hits, K::kInt, 1, 30, 1,
               "consecutive detections before a track is confirmed (frames)"),
      AW_PARAM(S, max_coast_frames, K::kInt, 0, 100, 1,
               "frames a confirmed track coasts without detection (frames)"),
      AW_PARAM(S, max_tentative_coast_frames, K::kInt, 0, 100, 1,
               "frames a tentative track survives without detection (frames; 0 = none)"),
      AW_PARAM(S, coast_gate_px_per_frame, K::kFloat, 0.0, 100.0, 0.5,
               "distance gate widening per missed frame (px/frame; 0 = fixed gate)"),
      AW_PARAM(S, rebirth_frames, K::kInt, 0, 100, 1,
               "an unambiguous detection continues a track deleted at most this many frames "
               "ago, keeping its history (frames; 0 = off)"),
      AW_PARAM(S, group_margin_rel, K::kFloat, 0.0, 2.0, 0.01,
               "merge detections inside a confirmed track's predicted box grown by this "
               "fraction of its side (ratio; 0 = off)"),
      AW_PARAM(S, weak_max_per_frame, K::kInt, 0, 1000, 1,
               "a frame with more weak candidates than this uses none of them (0 = no limit)"),
      AW_PARAM(S, ghost_radius_rel, K::kFloat, 0.0, 2.0, 0.05,
               "drop a detection this close (fraction of the box side) to where a track was "
               "baseline.frames ago, once the track has moved away: the baseline's ghost "
               "(ratio; 0 = off)"),
      AW_PARAM(S, show_window_frames, K::kInt, 0, 64, 1,
               "show (and let warn) a confirmed track only while it was detected in "
               "show_min_hit_ratio of its last this many frames (frames; 0 = always)"),
      AW_PARAM(S, show_min_hit_ratio, K::kFloat, 0.0, 1.0, 0.05,
               "share of the last show_window_frames frames a shown track was detected in "
               "(ratio)"),
  };
  return fields;
}

bool TrackParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

const std::vector<FieldDesc<HypothesisParams>>& HypothesisParams::Fields() {
  using S = HypothesisParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, w_area, K::kFloat, 0.0, 1.0, 0.01, "eq. 7 weight of the area term w_Δa"),
      AW_PARAM(S, w_dist, K::kFloat, 0.0, 1.0, 0.01, "eq. 7 weight of the distance term w_p"),
      AW_PARAM_CHOICE(S, distance_shape, "normalisation of Δd into p_p", "gaussian", "exponential",
                      "linear"),
      AW_PARAM(S, distance_scale_px, K::kFloat, 0.1, 500.0, 0.1,
               "scale of the distance normalisation (px)"),
      AW_PARAM_CHOICE(S, area_shape, "normalisation of ΔA/A into p_Δa", "logistic", "linear"),
      AW_PARAM(S, area_mid, K::kFloat, -1.0, 1.0, 0.001,
               "relative area change per frame where p_Δa = 0.5 (ratio)"),
      AW_PARAM(S, area_scale, K::kFloat, 0.0001, 1.0, 0.001,
               "scale of the area normalisation (relative change per frame)"),
      AW_PARAM(S, p_obj_violation, K::kFloat, 0.001, 1.0, 0.01,
               "p_obj of a tracked object that is not growing / not nearest"),
      AW_PARAM(S, reference_probability, K::kFloat, 0.01, 1.0, 0.01,
               "eq. 8 log terms are log(p/p_ref); 1 = literal eq. 8"),
      AW_PARAM(S, min_probability, K::kFloat, 1e-9, 0.5, 1e-4,
               "floor of every normalised probability (keeps log finite)"),
      AW_PARAM(S, sigmoid_scale, K::kFloat, 0.01, 100.0, 0.1,
               "probability = sigmoid(l / sigmoid_scale)"),
      AW_PARAM(S, max_abs_log_likelihood, K::kFloat, 1.0, 1000.0, 1.0,
               "clamp of the accumulated log-likelihood |l|"),
      AW_PARAM(S, gap_per_frame, K::kBool, 0, 1, 1,
               "score a detection after a gap per frame (Δd/g, ΔA per frame; gap no violation)"),
  };
  return fields;
}

bool HypothesisParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  if (w_area + w_dist <= 0.0)
    errors->push_back("hypothesis.w_area + hypothesis.w_dist must be > 0 (eq. 7)");
  return errors->size() == before;
}

const std::vector<FieldDesc<KalmanParams>>& KalmanParams::Fields() {
  using S = KalmanParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, accel_pos_px, K::kFloat, 0.001, 100.0, 0.01,
               "process noise: centre acceleration std (px/frame^2)"),
      AW_PARAM(S, accel_size_px, K::kFloat, 0.001, 100.0, 0.01,
               "process noise: width/height acceleration std (px/frame^2)"),
      AW_PARAM(S, meas_pos_px, K::kFloat, 0.01, 100.0, 0.01,
               "measurement noise: detection centre std (px)"),
      AW_PARAM(S, meas_size_px, K::kFloat, 0.01, 100.0, 0.01,
               "measurement noise: detection width/height std (px)"),
      AW_PARAM(S, init_vel_std_px, K::kFloat, 0.01, 1000.0, 0.1,
               "velocity std of a new track before eq. 10 applies (px/frame)"),
      AW_PARAM(S, meas_rel_size, K::kFloat, 0.0, 1.0, 0.01,
               "measurement stds at least this fraction of the box side (0 = fixed)"),
      AW_PARAM(S, eq10_size_velocity, K::kBool, 0, 1, 1,
               "eq. 10 for the size rates too (off: they start at 0)"),
  };
  return fields;
}

bool KalmanParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

const std::vector<FieldDesc<WarningParams>>& WarningParams::Fields() {
  using S = WarningParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM_CHOICE(S, decision,
                      "warning decision: the paper's approach probability, or the collision "
                      "test of collision.*",
                      "paper", "collision"),
      AW_PARAM(S, probability_threshold, K::kFloat, 0.5, 0.999, 0.01,
               "decision paper: approach probability above which a track warns"),
  };
  return fields;
}

bool WarningParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

}  // namespace aw
