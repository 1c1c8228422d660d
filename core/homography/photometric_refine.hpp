// Direct (intensity-based) refinement of a frame-to-frame homography (issue 3, beyond the
// paper): after the feature-based estimate, a few robust Gauss-Newton steps of inverse-
// compositional image alignment (Baker & Matthews) on one pyramid level, over the previous
// frame's pixels with the strongest gradient. Corners give the feature estimate; every textured
// pixel constrains this one, so it is less sensitive to noisy or motion-blurred flow.
//
// Contract
// - prev_level, curr_level: CV_8UC1 images of the same pyramid level L of the previous and the
//   current frame; pixel (x, y) of level L is full-resolution pixel (2^L x, 2^L y).
// - *curr_from_prev: on input the feature estimate (previous-frame pixels -> current-frame
//   pixels, full resolution); on output the refined model when `applied`, else unchanged.
// - Brightness: the current level is modelled as gain x previous + offset, fitted per step, so
//   an exposure change between the frames does not bias the geometry.
// - Robust: Huber weights on the residuals (scale from their median absolute deviation), so a
//   moving object or parallax covering a minority of the samples does not pull the model.
// - Rejected (input kept, `applied` false, `reason` set) when too few samples are textured, the
//   weighted residual grows, or the refined model moves the full-resolution image corners by more
//   than homography.photometric_max_shift_px on average from the feature estimate.
// - Deterministic; scratch buffers are reused across calls.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/homography/homography_params.hpp"

namespace aw {

struct PhotometricRefineResult {
  bool applied = false;
  int iterations = 0;     // Gauss-Newton steps taken
  int samples = 0;        // template pixels used
  double shift_px = 0;    // mean full-resolution corner move from the input model (px)
  double rms_before = 0;  // weighted RMS intensity residual of the input model (grey)
  double rms_after = 0;   // same for the output model (grey)
  std::string reason;     // why it was not applied; empty when applied
};

class PhotometricRefiner {
 public:
  // `full` is the full-resolution frame size (for the corner shift). Uses
  // params.photometric_iterations (> 0), photometric_samples, photometric_max_shift_px.
  PhotometricRefineResult Refine(const cv::Mat& prev_level, const cv::Mat& curr_level, int level,
                                 cv::Size full, const HomographyParams& params,
                                 cv::Matx33d* curr_from_prev);

 private:
  struct Sample {
    float u, v;   // normalised template coordinates
    float t;      // template intensity
    float sd[8];  // steepest-descent row: grad T . dW/dp at p = 0 (normalised coordinates)
  };
  static_assert(sizeof(Sample) == 11 * sizeof(float));
  void SelectSamples(const cv::Mat& prev, int wanted, double sc, double cx, double cy);
  // Sample selection grid: samples are spread over kCellsX x kCellsY cells of the template.
  static constexpr int kCellsX = 8, kCellsY = 6;
  // Bins of the per-cell gradient histogram of the selection's pre-pass (the last one holds
  // every larger gradient).
  static constexpr int kHistBins = 256;
  std::vector<Sample> samples_;
  // (gradient magnitude, pixel index) candidates of each cell of one cell row.
  std::array<std::vector<std::pair<int, int>>, kCellsX> cand_;
  std::vector<uint16_t> row_grad_;     // gradient of one level row
  std::array<int, kHistBins> hist_{};  // pre-pass gradient histogram of one cell
  std::vector<float> warped_, resid_, weight_, scratch_;
  std::vector<float> wsd_;  // w sd, 8 per sample (normal equations)
};

}  // namespace aw
