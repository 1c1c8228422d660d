// Parameters of the collision decision (core/warning/collision.hpp): a per-track estimate of
// time to collision τ and of the miss distance, with their uncertainties, from the box's size
// and bearing over time in a camera frame compensated for the camera's rotation; a warning
// when P(0 <= τ <= alert horizon and miss <= miss bound) reaches p*.
//
// Units: lengths in target sizes (the target's linear size S, the one whose projection is the
// box's sqrt(w h)): range / S = focal / size_px, so the estimate needs no target size and no
// range. Times in seconds.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

struct CollisionParams {
  // Camera: horizontal field of view (deg); the focal length is (width / 2) / tan(fov / 2) px,
  // the principal point the image centre, square pixels.
  double hfov_deg = 60.0;
  // Box measurement noise (px): the centre's std is max(meas_pos_px, meas_rel_size x size), the
  // linear size's std max(meas_size_px, meas_rel_size x size) (size = sqrt(w h) px). A blob's
  // box jitters by a fraction of its size between frames.
  double meas_pos_px = 1.5;
  double meas_size_px = 1.5;
  double meas_rel_size = 0.08;
  // A side of the box within this distance of the frame's edge, or of the edge of the previous
  // frame carried into this one by curr_from_prev (the warped difference sees nothing beyond
  // it), is clipped (px): its extent along that axis is not measured, the other side and the
  // track's aspect ratio stand in.
  double edge_margin_px = 6.0;
  // Extra relative std of a size inferred from one side and the aspect ratio (ratio).
  double clipped_rel_size = 0.15;
  // Adaptive measurement noise: detection boxes jitter more on some tracks (fragmenting blobs,
  // clutter) than the stds above say. Each box's normalised innovation squared (NIS, 3 dof)
  // feeds a scale λ = (noise_prior_boxes + Σ NIS / 3) / (noise_prior_boxes + boxes), at least 1,
  // that multiplies the measurement covariance (and the state covariance, when λ rises): a
  // track whose boxes jump more than the model allows gets a wider τ and miss. Weight of the
  // stated stds, in boxes.
  double noise_prior_boxes = 5.0;
  // Gate on each box: its NIS per degree of freedom (position and, for an unclipped box, log
  // aspect; under the current noise scale) above gate_nis_per_dof leaves the box out, at most
  // max_gated_in_row boxes in a row (0: no gate, every box is fused). A detection blob that
  // covers a fragment of the target on one frame and all of it (or the target merged with a
  // neighbour) on the next changes size by a factor of 2-3, which the filter would read as
  // looming.
  double gate_nis_per_dof = 4.0;
  int max_gated_in_row = 3;
  // Relative motion: white acceleration std per axis (target sizes / s²).
  double accel_sizes_s2 = 3.0;
  // Prior std of each velocity component at a track's first measurement (target sizes / s).
  double init_speed_sizes_s = 15.0;
  // Measurements (box updates) before the estimate is used (count).
  int min_measurements = 20;
  // An estimate from at least this many boxes is used before min_measurements when waiting for
  // the rest would outlast the collision: ttc + 2 ttc_sigma < (min_measurements - boxes) x the
  // frame interval (count; min_measurements or more: never).
  int min_measurements_imminent = 5;
  // The decision: warn when p_warn >= p_star, p_warn = sigmoid(logit(p_collision) +
  // aircraft_weight x logit(paper probability)); p_collision = P(0 <= τ <= alert_horizon_s and
  // miss <= max_miss_sizes). The paper's approach probability (eqs. 7-8 and the sigmoid) is the
  // sigmoid of a log-likelihood ratio (aircraft against a chance object), so it enters as that
  // ratio's weighted log-odds: 0.5 (no evidence) leaves p_collision as it is, 0.22 (its floor
  // with hypothesis.max_abs_log_likelihood 5) lowers it (0.95 -> 0.91 at weight 0.5), and a
  // clear looming case (p_collision near 1) is never vetoed. aircraft_weight 0 ignores it.
  double alert_horizon_s = 6.0;
  double max_miss_sizes = 10.0;
  double p_star = 0.9;
  double aircraft_weight = 0.5;

  static constexpr const char* kStage = "collision";
  static const std::vector<FieldDesc<CollisionParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
