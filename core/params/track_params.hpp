// Parameters of the tracking stages (paper §III): association and track lifecycle (MTIM,
// §III.A), the hypothesis probabilities (§III.B, eqs. 7-8), the Kalman filter (§III.C, eqs.
// 9-10), and the warning decision.
//
// The paper's method as written is the profile assets/params/paper.json (`--config paper`);
// every other value of the switches it sets is beyond the paper.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

enum class AssociationMode : int {
  kNearest = 0,    // paper: greedy mutual nearest neighbour on centre distance
  kHungarian = 1,  // Mahalanobis-gated optimal assignment on the Kalman prediction
};

struct TrackParams {
  AssociationMode association = AssociationMode::kHungarian;
  // Carry each track's state through the frame's curr_from_prev homography before association.
  bool camera_compensation = true;
  // Assumption 2: a detection farther than this from the track's predicted (hungarian) or last
  // (nearest) centre is never its nearest labelled contour (current-frame px).
  double max_match_distance_px = 40.0;
  // Hungarian mode: gate on the squared Mahalanobis distance of the detection centre under the
  // Kalman innovation covariance (chi-square, 2 dof; 9.21 = 99 %).
  double gate_mahalanobis_sq = 9.21;
  // Hungarian mode: a detection whose box area differs from the prediction by more than this
  // factor (either way) is not the track's contour (ratio).
  double max_area_ratio = 4.0;
  // Assumption 3: the area must grow by at least this ratio per frame to count as approaching
  // (1 = the paper). Below 1 the hypothesis tolerates a box that shrinks a little between frames
  // (a temporal baseline's blob alternating between the object and the object with its ghost).
  double min_area_growth = 0.8;
  // Paper (Fig. 3): a track whose object breaks assumption 3 is reset (restarted as a new track
  // from the current detection). Off: the identity is kept and only the hypothesis suffers.
  bool reset_on_no_growth = false;
  // Explicit lifecycle tentative -> confirmed -> coasting -> deleted. Off (paper, assumption 1):
  // a track not detected in a frame is deleted at once.
  bool lifecycle = true;
  // Consecutive detections before a tentative track is confirmed (frames). Without the
  // lifecycle a track is confirmed at its second detection (the first with Δd and ΔA).
  int confirm_hits = 3;
  // Frames a confirmed track may coast on its prediction before it is deleted (frames).
  int max_coast_frames = 5;
  // Frames a tentative track may go undetected before it is dropped (frames; lifecycle only).
  // Above 0 a small target that the detector sees only every few frames still accumulates
  // detections; it is confirmed at its confirm_hits-th detection (not necessarily
  // consecutive). 0: a tentative track is dropped at its first miss.
  int max_tentative_coast_frames = 4;
  // Gate widening for a track that has missed detections: max_match_distance_px grows by this
  // much per missed frame (px/frame), so a small target whose prediction is uncertain (a
  // tentative track has no velocity yet) can still be found a few frames later. 0 = fixed gate.
  double coast_gate_px_per_frame = 0.0;
  // Re-birth that keeps the evidence: a detection left over after association that lies in the
  // gate (as above, widened per frame since its last detection) of exactly one track deleted for
  // missing detections at most this many frames ago, and is the only such detection for that
  // track, continues it: same id, its collision filter, detection count and log-likelihood. The
  // deleted track's prediction is carried through the homographies meanwhile. Frames; 0 = off
  // (a detection after a deletion starts a new track with no history, paper Fig. 3).
  int rebirth_frames = 10;
  // Fragment grouping (core/track/fragments.hpp), before association. Track rule: detections
  // lying inside a confirmed or coasting track's predicted box grown on every side by this
  // fraction of its larger side are merged into one measurement of that track (union box,
  // summed area), and a track left without detection whose predicted box lies inside such a
  // grown box of a larger matched track is merged into it (ended). Ratio; 0 = off (paper).
  double group_margin_rel = 0.25;
  // Weak candidates (detect.weak_seed_ratio; beyond the paper): a frame with more of them than
  // this is taken for clutter (parallax edges, compression noise on textured ground) and none
  // of its weak candidates is used; 0 = no limit. Clean footage has under one a frame, real
  // ground clutter 10-16 (detect.weak_seed_ratio = 2).
  int weak_max_per_frame = 2;
  // Ghost rejection (beyond the paper), for a temporal baseline (baseline.frames = N > 1):
  // the difference against frame t-N also shows each
  // moving object where it was in frame t-N (its ghost). A detection is a track's ghost, and is
  // dropped before grouping and association (it neither feeds nor starts a track), when
  //  - its centre lies within this fraction r of the larger side of the track's detection box
  //    of frame t-N (carried into frame t's pixels), closer to it than to the track's predicted
  //    centre, and the prediction has moved from that box by at least r of its width or of
  //    its height (a prediction that lags an accelerating object still counts as moved); or
  //  - (for a track whose old boxes are unions of object and ghost) its centre lies within r
  //    of its larger side of another detection near the prediction minus N frames of the
  //    track's velocity, that shift again being at least 2r of its width or height.
  // Otherwise the ghost is merged into the object's box, pulls the track back N frames, or
  // starts a second track trailing the object. Ratio; 0 = off (paper).
  double ghost_radius_rel = 0.5;
  // Shown tracks (beyond the paper): a confirmed or coasting track is shown (a tracks.csv row,
  // TrackReport::shown) and may warn only while it was detected in at least show_min_hit_ratio
  // of its last show_window_frames frames (of all its frames while it is younger). Clutter
  // (parallax, misregistered edges; more of it with a temporal baseline) flickers: it is
  // confirmed by three hits in a row, then coasts and is re-detected, and draws a box in most
  // frames although it is detected in few. Frames, at most 64; 0 = off (every confirmed or
  // coasting track is shown, paper).
  int show_window_frames = 20;
  double show_min_hit_ratio = 0.75;  // ratio of frames with a detection in the window

  static constexpr const char* kStage = "track";
  static const std::vector<FieldDesc<TrackParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

enum class DistanceShape : int { kGaussian = 0, kExponential = 1, kLinear = 2 };
enum class AreaShape : int { kLogistic = 0, kLinear = 1 };

// Eq. 7 and 8. Normalisation functions (each maps into [0, 1], then floored at min_probability):
//   distance d = Δd (px), scale s = distance_scale_px:
//     gaussian     p_p = exp(-0.5 (d/s)^2)
//     exponential  p_p = exp(-d/s)
//     linear       p_p = max(0, 1 - d/s)
// p_con of eq. 7 is clamped to [min_probability, 1] (weights summing above 1 saturate).
//   relative area change r = ΔA / A(k-1), midpoint m = area_mid, scale c = area_scale:
//     logistic     p_Δa = 1 / (1 + exp(-(r - m)/c))
//     linear       p_Δa = clamp(0.5 + (r - m)/(2c), 0, 1)
// Each log term of eq. 8 is taken relative to reference_probability (log p - log p_ref): with
// p_ref = 1 eq. 8 is literal, but every term is then <= 0, l never rises and sigmoid(l) never
// exceeds 0.5; p_ref = 0.5 (the first-detection value of p_obj) makes l a log-likelihood ratio
// against "a chance object", starting at 0 (probability 0.5) on first detection.
// Probability = 1 / (1 + exp(-l / sigmoid_scale)).
struct HypothesisParams {
  double w_area = 0.5;  // w_Δa of eq. 7
  double w_dist = 0.5;  // w_p of eq. 7
  DistanceShape distance_shape = DistanceShape::kGaussian;
  double distance_scale_px = 10.0;
  AreaShape area_shape = AreaShape::kLogistic;
  double area_mid = 0.01;        // relative area change per frame where p_Δa = 0.5
  double area_scale = 0.02;      // relative area change per frame
  double p_obj_violation = 0.1;  // p_obj of a matched object that is not growing (no reset)
  double reference_probability = 0.5;
  double min_probability = 1e-3;
  double sigmoid_scale = 4.0;
  // l is clamped to ±this after every update (eq. 8 has no bound). A bound lets a track whose
  // early frames were noisy (l far below 0) climb back once its object starts to approach:
  // at 5 the probability spans sigmoid(±5 / sigmoid_scale) = 0.22-0.78. With 30 (the paper's
  // configuration: practically unbounded) and the plain-erosion detections (preset
  // plain_erosion) sky_dominant's target is never warned: its track is born 2.3 s before it
  // looms clearly, from noisy detections; with 5 it is warned 1.50 s before closest approach.
  // On the default whole-blob detections no bundled lead depends on it. Log units.
  double max_abs_log_likelihood = 5.0;
  // Gap-aware terms: a detection g > 1 frames after the track's previous one is scored per frame
  // (Δd/g, relative area change (A/A_prev)^(1/g) - 1, growth against min_area_growth^g) and the
  // gap alone does not make p_obj a violation. Off (paper, assumption 1): the raw Δd and ΔA,
  // and any gap gives p_obj = p_obj_violation.
  bool gap_per_frame = true;

  static constexpr const char* kStage = "hypothesis";
  static const std::vector<FieldDesc<HypothesisParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

// Constant-velocity model on (x, y, w, h) of the box centre and size, one step per frame.
// Process noise: white acceleration with these standard deviations; measurement noise: the
// detection box's centre and size errors.
struct KalmanParams {
  double accel_pos_px = 1.0;      // centre acceleration std (px/frame^2)
  double accel_size_px = 0.5;     // width/height acceleration std (px/frame^2)
  double meas_pos_px = 2.0;       // detection centre std (px)
  double meas_size_px = 3.0;      // detection width/height std (px)
  double init_vel_std_px = 10.0;  // velocity std before the second detection (px/frame)
  // Size-relative measurement noise: each std above is raised to at least this fraction of
  // the box side along its axis (an extended, fragmented blob's box jumps by a fraction of its
  // size between frames; a 150 px wing's box by tens of px). 0 = fixed stds (paper).
  double meas_rel_size = 0.15;
  // Eq. 10 also for the size rates ẇ, ḣ (paper). Off: the size rates start at 0 (std
  // accel_size_px) — two noisy boxes of a small target (a 9 px blob, then a 20 px one) would
  // otherwise set a growth that coasting extrapolates to a hundred pixels in ten frames.
  bool eq10_size_velocity = false;

  static constexpr const char* kStage = "kalman";
  static const std::vector<FieldDesc<KalmanParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

// Which decision warns (WarningParams::decision). A track that is not shown never warns.
enum class WarningDecision : int {
  kPaper = 0,      // the paper: approach probability above probability_threshold
  kCollision = 1,  // P(τ <= horizon and miss <= bound) >= p* (collision.*, core/warning)
};

struct WarningParams {
  WarningDecision decision = WarningDecision::kCollision;
  // decision = paper: a shown track warns while its approach probability (the sigmoid of its
  // log-likelihood, eqs. 7-8) is above this. The paper: 0.75.
  double probability_threshold = 0.75;

  static constexpr const char* kStage = "warning";
  static const std::vector<FieldDesc<WarningParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
