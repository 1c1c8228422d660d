// Parameters of the track-before-detect channel (core/tbd/tbd.hpp): a small-target filter on
// every frame and a dynamic-programming integration of its response over time in image
// coordinates compensated for the camera's rotation only.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

enum class TbdPooling {
  kMax = 0,   // a cell's response is the largest of its pixels' (a target smaller than a cell)
  kMean = 1,  // their mean (clutter's peaks averaged down; a target filling the cell keeps its)
};

struct TbdParams {
  // Run the channel (core/pipeline: after the frame-difference detector, on every frame) and
  // give its candidates to the tracker as weak measurements (TrackerInput::tbd_detections).
  bool enabled = false;
  // Horizontal field of view of the camera (degrees): the focal length of K = diag(f, f, 1) with
  // the principal point at the image centre, used to take the rotation-only part of each
  // frame-to-frame homography (core/homography/camera_rotation.hpp).
  double hfov_deg = 60.0;
  // Side (px, odd) of the square structuring element of the close-minus-open filter at every
  // pyramid level. At level l (image halved l times) the filter passes dark and bright
  // structures whose narrow side is below about structuring_px x 2^l full-resolution px.
  int structuring_px = 7;
  // Pyramid levels filtered (1 = full resolution only; 3 = also half and quarter resolution,
  // targets up to about 4 x structuring_px px across).
  int levels = 3;
  // Side (px) of one cell of the integration grid: the filter response is max-pooled into
  // cells, and the statistic lives on cells. A multiple of 2^(levels - 1).
  int cell_px = 4;
  // How a cell's pixels' responses are pooled into the cell's.
  TbdPooling pooling = TbdPooling::kMean;
  // Side (cells, odd) of the square window over which each cell's clutter mean and spread are
  // measured (the response is standardised to z = (r - mean) / spread per cell and polarity).
  int clutter_window_cells = 15;
  // The spread in z never drops below this (grey levels of filter response): on smooth sky the
  // response is coder noise, and a target must stand out from it by a few grey levels.
  double noise_floor_gl = 2.0;
  // The standardised response is clipped to at most this (clutter spreads) before it is
  // integrated, so a statistic is reached by persistence over frames, not by one strong frame.
  double z_clip_sigma = 3.0;
  // Drift subtracted from z every frame (units of the clutter spread): a cell whose standardised
  // response averages below this decays to 0; one averaging above it builds up.
  double bias_sigma = 1.0;
  // Memory of the statistic per frame (0..1; the integration's effective length is about
  // 1 / (1 - memory) frames).
  double memory = 0.95;
  // The Viterbi step takes the best predecessor within +-this many cells of a cell's position
  // in the previous frame after rotation compensation (the velocity hypotheses: 0 = a target
  // holding its bearing exactly; 1 = up to cell_px px per frame in either axis).
  int search_radius_cells = 0;
  // A cell whose statistic reaches this (units of clutter spread x frames) and is the largest
  // of its 3x3 cell neighbourhood over both polarities is a candidate.
  double threshold = 12.0;
  // At most this many candidates per frame, the highest statistics first.
  int max_candidates = 16;

  static constexpr const char* kStage = "tbd";
  static const std::vector<FieldDesc<TbdParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
