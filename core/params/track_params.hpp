// Parameters of the tracking stages (paper §III): association and track lifecycle (MTIM,
// §III.A), the hypothesis probabilities (§III.B, eqs. 7-8), the Kalman filter (§III.C, eqs.
// 9-10), looming / time to collision, and the warning decision.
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
  // Assumption 3: the area must grow by at least this ratio per frame to count as approaching.
  double min_area_growth = 1.0;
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
  double coast_gate_px_per_frame = 6.0;
  // Re-birth that keeps the evidence: a detection left over after association that lies in the
  // gate (as above, widened per frame since its last detection) of exactly one track deleted for
  // missing detections at most this many frames ago, and is the only such detection for that
  // track, continues it: same id, its looming history, detection count and log-likelihood. The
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
  //    centre, and the prediction has moved from that box by at least 2r of its width or of
  //    its height (so the two cannot be one blob); or
  //  - (for a track whose old boxes are unions of object and ghost) its centre lies within r
  //    of its larger side of another detection near the prediction minus N frames of the
  //    track's velocity, that shift again being at least 2r of its width or height.
  // Otherwise the ghost is merged into the object's box, pulls the track back N frames, or
  // starts a second track trailing the object. Ratio; 0 = off (paper).
  double ghost_radius_rel = 0.0;
  // Shown tracks (beyond the paper): a confirmed or coasting track is shown (a tracks.csv row,
  // TrackReport::shown) and may warn only while it was detected in at least show_min_hit_ratio
  // of its last show_window_frames frames (of all its frames while it is younger). Clutter
  // (parallax, misregistered edges; more of it with a temporal baseline) flickers: it is
  // confirmed by three hits in a row, then coasts and is re-detected, and draws a box in most
  // frames although it is detected in few. Frames, at most 64; 0 = off (every confirmed or
  // coasting track is shown, paper). Default 20 at 0.5: on the real clips a third fewer false
  // boxes per frame, every recall and warning unchanged (0.75, as in long_baseline.json, hides
  // more clutter and loses IR_HELICOPTER_022's only track with the one-frame baseline).
  int show_window_frames = 20;
  double show_min_hit_ratio = 0.5;  // ratio of frames with a detection in the window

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

// Looming: the growth rate g = d log s / dt of a track's linear size s (1/s) gives τ = 1/g (s);
// the bearing rate is the Theil-Sen slope of the camera-compensated centre over the window
// (px/s). How g and its standard error are estimated (fit):
//   theil_sen  robust (Theil-Sen) line through log s against time over the last window_frames
//              detections; standard error from the residuals' MAD, floored by
//              min_log_size_sigma;
//   weighted   weighted least squares on the same samples with each sample's log-size std
//              from the Kalman measurement noise model (max(meas_size_px, meas_rel_size x side)
//              per side, floored by min_log_size_sigma), Huber-reweighted (robust); standard
//              error from the model, inflated when the residuals are larger than the model;
//   kalman     from the Kalman filter's size state: g = (ẇ/w + ḣ/h)/2 per frame, its std from
//              the state covariance (no window; ground_relative does not apply, the camera
//              compensation already scales the box);
//   inverse    robust (Theil-Sen) line through the inverse size 1/s against time over the
//              same window: for an object closing at constant speed 1/s is linear in time and
//              reaches 0 at collision, so g = 1/τ at the newest sample = -slope / (1/s there),
//              unbiased however long the window. A log-size line assumes a constant g and, as
//              g rises towards collision, reports the window's average: τ too long, later the
//              longer the window. Significance as theil_sen: the slope over its robust error
//              (min_log_size_sigma floors the per-sample noise, relative to the window's median
//              1/s); the side-growth test fits its smaller side the same way.
// size_source: box = sqrt(w h) of the detection box; area = sqrt of its pixel count.
enum class LoomingFit : int { kTheilSen = 0, kWeighted = 1, kKalman = 2, kInverse = 3 };
enum class SizeSource : int { kBox = 0, kArea = 1 };
struct LoomingParams {
  LoomingFit fit = LoomingFit::kTheilSen;
  SizeSource size_source = SizeSource::kBox;
  int window_frames = 45;  // sliding window (frames with a detection)
  int min_frames = 6;      // fewer detections in the window: τ unknown
  // Ground-relative growth: each earlier size sample is scaled, frame by frame, by the local
  // scale of curr_from_prev at its centre (the expansion of the ground texture there), so an
  // object that grows only as the ground under it does (a car below the horizon while the
  // camera flies towards it) shows no growth. The per-frame scale is clamped to
  // [1 - max_ground_scale_step, 1 + max_ground_scale_step] (the ground homography is
  // meaningless above the horizon). Off: raw image sizes.
  bool ground_relative = true;
  double max_ground_scale_step = 0.02;  // ratio per frame
  // Floor of the per-detection log-size noise used for the growth's standard error (log
  // units; 0.1 = a 10 % box-size jitter). With few samples the robust residual scale can come
  // out near 0 and make any slope "significant". 0 = the residual scale alone.
  double min_log_size_sigma = 0.11;
  static constexpr const char* kStage = "looming";
  static const std::vector<FieldDesc<LoomingParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

// Which decision warns (WarningParams::decision).
enum class WarningDecision : int {
  kGuards = 0,     // warning.mode over the paper probability and the looming tests, edge guard
  kCollision = 1,  // P(τ <= horizon and miss <= bound) >= p* (collision.*, core/warning)
};

enum class WarningMode : int {
  kProbability = 0,  // paper: approach probability above probability_threshold
  kLooming = 1,      // looming evidence: significant growth, τ short, bearing near-constant
  kBoth = 2,         // both of the above
  kEither = 3,       // either of the above
};

// The warning decision: mode combines the paper's probability rule (probability_threshold) and
// the looming evidence (the tests below); the edge guard applies in every mode. Measurements
// behind the defaults: docs/experiments/2026-12-24-parameter-history.md.
struct WarningParams {
  // guards: the tests below, combined by mode; collision: the collision test of the
  // collision.* stage (the tests below are still evaluated and reported, not used).
  WarningDecision decision = WarningDecision::kGuards;
  WarningMode mode = WarningMode::kBoth;
  double probability_threshold = 0.55;
  // Looming evidence: growth rate at least min_growth_z standard errors above zero, ...
  double min_growth_z = 3.5;
  // ... τ at most max_ttc_s (s) ...
  double max_ttc_s = 5.0;
  // Isotropic growth (beyond the paper): the looming evidence also needs the growth of the
  // box's smaller side, min(w, h), fitted as the size is (Theil-Sen on its log over the same
  // window, ground-relative when looming.ground_relative), at least this many standard errors
  // above zero. An approaching object grows along both axes; a blob that lengthens along one
  // axis only does not: with a temporal baseline (baseline.frames > 1) a moving object's blob
  // alternates between the object alone and the object joined to its ghost, N frames of motion
  // behind it (twice as long along the motion, as tall), and an object entering at the image
  // border lengthens as more of it comes in. 0 disables the test.
  double min_side_growth_z = 2.5;
  // New size (beyond the paper): the looming evidence also needs the track's current size (the
  // median of its last 5 looming samples) to be at least this ratio times the largest size it
  // had before the looming window (the largest median of 5 consecutive samples that have left
  // the window; sizes rescaled as the window's when looming.ground_relative). An approaching
  // object is larger now than it has ever been; a blob that covers more of an object frame by
  // frame (a drone whose detected part grows from 19 x 12 to 24 x 16 px while the drone stays
  // 38 x 24) grows like an approach inside the window, but only back to a size its track has
  // had before. A track with fewer than 5 samples past the window passes. Ratio; 0 disables.
  double min_size_over_past_peak = 1.1;
  // Projected miss (beyond the paper): the looming evidence also needs the distance the track
  // would drift before the collision, bearing rate × τ (the compensated bearing rate, px/s,
  // times the looming τ, s), to be at most this many times its current size (the median of its
  // last 5 looming samples, px). Range cancels out: the ratio is the miss distance in object
  // sizes that the line of sight's drift foretells, the detect-and-avoid literature's
  // range × LOS rate × τ. A bird or crossing object that only seems to grow (a wing beat, a
  // blob that fills in) drifts across the ground it is seen against: bird_only's flapping bird
  // at 40 m, at the frame where its looming fit first passed, 54 px/s × τ 4.56 s / 21.6 px =
  // 11.4 sizes. An approach's track at its first warning: at most 6.2 over the bundled renders
  // (long_range_approach@303: τ 3.5 s, 29 px/s; the ground-relative bearing rate of an aircraft
  // on a collision course is the ground's own flow where it is seen), so a bound of 5 or 6 delays
  // that warning and 8 does not. Ground clutter does not drift (about 0): this test does not
  // reject it. Unknown bearing rate or τ passes. Object sizes; 0 disables.
  double max_projected_miss_sizes = 8.0;
  // Edge guard (beyond the paper; any mode, not looming evidence): a track's first warning
  // needs its Kalman box at least this far from every edge of the frame, as a fraction of the
  // frame width (0.0625 = 40 px at 640 px, 80 px at 1280 px); a track that has warned keeps
  // passing, so an approach that grows out of the frame stays warned. A blob at the border is
  // part object and part image edge: it lengthens as more of whatever it is comes in (or as
  // the warp's undefined strip moves), which looks like growth. Not tested when the frame size
  // is unknown (TrackerInput::frame_size_px). Fraction of the width; 0 disables.
  double min_edge_distance_frac = 0.0625;

  static constexpr const char* kStage = "warning";
  static const std::vector<FieldDesc<WarningParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
