// Parameters of the features stage (paper §II.A, Fig. 1): Shi-Tomasi corners, pyramidal
// Lucas-Kanade tracking with a forward-backward check, border/quadrant feature management.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

struct FeatureParams {
  // Total number of features the manager keeps alive across the frame.
  int target_total = 300;
  // A quadrant with fewer live features than this is replenished (the paper replenishes only
  // when a quadrant is empty, i.e. 1).
  int min_per_quadrant = 30;
  // When the live features fall below this fraction of target_total, every quadrant under its
  // share (target_total / 4) is topped up; otherwise only starved quadrants are.
  double replenish_fraction = 0.7;
  // Shi-Tomasi: minimum eigenvalue relative to the best corner's, 0..1.
  double quality_level = 0.01;
  // Shi-Tomasi: absolute floor of the minimum eigenvalue of the mean structure tensor, in
  // (grey levels / px)^2, so noise in featureless sky is not taken for corners.
  double min_corner_strength = 4.0;
  // Shi-Tomasi: minimum distance between corners, in pixels.
  double min_distance_px = 10.0;
  // Shi-Tomasi: gradient covariance window, in pixels (odd).
  int block_size_px = 5;
  // Features closer than this to the image edge are discarded (the "bounded area" of Fig. 1).
  int border_margin_px = 16;
  // Pyramidal LK: number of pyramid levels above the base image (0 = no pyramid); the top level
  // is at 1 / 2^lk_levels scale.
  int lk_levels = 4;
  // Pyramidal LK: search window side, in pixels (odd).
  int lk_window_px = 21;
  // Pyramidal LK: iteration cap per level.
  int lk_iterations = 30;
  // Pyramidal LK: stop when the update is below this, in pixels.
  double lk_epsilon_px = 0.01;
  // Forward-backward check: a feature whose back-tracked position misses its start by more
  // than this, in pixels, is discarded. 0 disables the check.
  double fb_max_error_px = 1.0;
  // Forward-backward check: pyramid levels above the base image searched when tracking back
  // (count; capped at lk_levels). The back-track starts at the feature's old position, which a
  // consistent track returns to, so it needs fewer levels than the forward search.
  int fb_levels = 0;
  // Forward-backward check: LK window side of the backward track (px, odd; capped at
  // lk_window_px). The back-track only accepts or drops a feature; its position is not used.
  int fb_window_px = 21;
  // Guided flow: this many features, spread over the live list, are searched over all lk_levels
  // first; a homography fitted to them predicts where every other feature went in this frame,
  // and those are searched from that prediction over only lk_guided_levels levels. A guided
  // feature that is lost or fails the forward-backward check is searched again over all
  // lk_levels without the prediction, and a frame whose guides give no homography (or with
  // fewer than 2 x this many features) searches every feature over all lk_levels.
  // 0 = off: every feature over all lk_levels (count).
  int lk_guide_features = 32;
  // Guided flow: pyramid levels above the base image searched from the guides' prediction
  // (count; capped at lk_levels). 0: the base image only, which finds a feature within about
  // half a window of its prediction; the others are searched again over all levels.
  int lk_guided_levels = 0;
  // Guided flow: LK window side of the search from the guides' prediction (px, odd; capped at
  // lk_window_px). The prediction is within a pixel or two on the ground, so a smaller window
  // converges there; a feature it loses is searched again with lk_window_px (above).
  int lk_guided_window_px = 21;
  // Pyramidal LK assumes constant brightness; a gain change between frames (exposure flicker)
  // biases every flow vector by up to a few px. When on, each frame is scaled before its LK
  // pyramid is built so that its mean grey level matches the previous frame's pyramid.
  // (when they differ by at least 1 %)
  bool lk_gain_normalize = true;

  static constexpr const char* kStage = "features";
  static const std::vector<FieldDesc<FeatureParams>>& Fields();
  // Appends one message per bad field (range and cross-field rules); true when none were added.
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
