// Parameters of the detection stage (paper §II.C): warp, difference, threshold, morphology,
// connected components.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

enum class ThresholdMode {
  kFixed = 0,     // the paper: a fixed grey-level threshold
  kAdaptive = 1,  // k x robust noise (MAD) of the difference, after brightness compensation
};
enum class KernelShape { kRect = 0, kEllipse = 1, kCross = 2 };

struct DetectParams {
  ThresholdMode threshold_mode = ThresholdMode::kAdaptive;
  // Fixed mode: difference above this grey level (0..255) is motion.
  double threshold = 25.0;
  // Adaptive mode: threshold = k x 1.4826 x MAD of the valid difference pixels.
  double adaptive_k = 13.0;
  // Adaptive mode: the noise sigma is this quantile of |difference| divided by the same
  // quantile of |N(0, 1)| (0.5 = the MAD). A higher quantile is not fooled when most pixels
  // difference to exactly 0 (video coders copy static blocks), which collapses the MAD.
  double noise_quantile = 0.5;
  // Adaptive mode: the threshold never drops below this grey level.
  double adaptive_min_threshold = 12.0;
  // Remove a global gain/offset between the warped previous and the current frame first.
  bool brightness_compensation = true;
  // Edge allowance (beyond the paper; 0 = off): the threshold at a pixel rises by this factor
  // times its edge strength, the smaller of the two frames' 3x3 grey range (max - min) there.
  // A registration error of d px differences an edge of static texture by about d x its
  // gradient, so such edges get a higher bar than smooth ground; a moving object's edge lies
  // where one of the two frames has none and keeps the plain bar. This lets erosion go
  // (erode_iterations 0, min_raw_px instead): a 2 px wide target that erosion would erase
  // survives while misregistered texture still makes no blob. Dimensionless (about the
  // registration error allowed for, px). Not applied on a homography-fallback frame, where
  // detection runs on the smooth sky only (BaselineFrame::low_texture) and the few edges are
  // mostly a target's own. Preset assets/params/edge_aware.json.
  double edge_allowance = 0.0;
  // Measured edge allowance (0 = off): the factor is at least this many times the frame's own
  // median of |difference| / edge strength over its valid pixels with an edge strength of at
  // least 16 grey levels, i.e. the registration error the frame shows (about 0.05 on a
  // well-registered synthetic frame, 0.1-0.5 under heavy shake). Needs edge_allowance > 0.
  double edge_allowance_scale = 0.0;
  // A frame whose (measured) edge allowance exceeds this is eroded anyway (one pass of the
  // erosion kernel, when erode_iterations is 0; 0 = never): under heavy shake or parallax most
  // of the difference is blur change and depth, not a registration error along edges, and the
  // allowance alone lets it through as clutter. Not on a homography-fallback frame (no
  // allowance there).
  double edge_allowance_erode_above = 0.0;
  KernelShape kernel_shape = KernelShape::kEllipse;
  // Erosion kernel side (px) and iterations; 0 iterations disables erosion.
  int erode_size_px = 3;
  int erode_iterations = 1;
  // Erosion decides which connected components of the thresholded mask survive, not how much of
  // each: a component that keeps any pixel through erosion is restored whole (opening by
  // reconstruction) before dilation. Thin parts of a target (wings, a fuselage seen edge-on),
  // which plain erosion cuts away into separate pieces, stay in its box. false = the paper.
  bool erode_reconstruct = true;
  // Weak candidates (0 = off; otherwise at least 1): a component of the thresholded mask that
  // erosion removes whole, but that holds a pixel whose difference exceeds this many times the
  // frame's threshold, is not a detection; after the same dilation it is a weak candidate
  // (DetectionFrame::weak_detections). It is never reported and never starts a track: only a
  // confirmed track that no detection matched may take one inside its gate, so a small target
  // that erosion erased in this frame keeps its evidence while the clutter that erosion is
  // there to remove still makes no track (the two-tier association of ByteTrack).
  // The detections themselves do not change. Ratio (of the frame's threshold).
  double weak_seed_ratio = 2.0;
  // Dilation kernel side (px) and iterations; 0 iterations disables dilation.
  int dilate_size_px = 5;
  int dilate_iterations = 2;
  // Connected components outside [min_area_px, max_area_px] are dropped (paper: size boundary).
  int min_area_px = 6;
  int max_area_px = 40000;
  // A component must also hold at least this many above-threshold pixels of the mask before
  // morphology (0 = off): an area filter that removes noise specks without eroding a
  // 3-px-wide target away.
  int min_raw_px = 0;
  static constexpr const char* kStage = "detect";
  static const std::vector<FieldDesc<DetectParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
