// Parameters of the detection stage (paper §II.C): warp, difference, threshold, morphology,
// connected components.
#pragma once

#include <string>
#include <vector>

#include "core/params/param_desc.hpp"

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
  // Adaptive mode: the threshold never drops below this grey level.
  double adaptive_min_threshold = 12.0;
  // Remove a global gain/offset between the warped previous and the current frame first.
  bool brightness_compensation = true;
  // A current pixel counts as different only by how far it lies outside the range of the warped
  // previous frame within +-this many px (0 = the paper's plain |difference|). Absorbs edge
  // misregistration from parallax, rolling shutter and interpolation.
  int misregistration_tolerance_px = 0;
  KernelShape kernel_shape = KernelShape::kEllipse;
  // Erosion kernel side (px) and iterations; 0 iterations disables erosion.
  int erode_size_px = 3;
  int erode_iterations = 1;
  // Dilation kernel side (px) and iterations; 0 iterations disables dilation.
  int dilate_size_px = 5;
  int dilate_iterations = 2;
  // Connected components outside [min_area_px, max_area_px] are dropped (paper: size boundary).
  int min_area_px = 6;
  int max_area_px = 40000;

  static constexpr const char* kStage = "detect";
  static const std::vector<FieldDesc<DetectParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
