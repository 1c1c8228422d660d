// The detection stage (paper §II.C and the blobs): warp the base frame (the previous one, or
// frame t-N with baseline.frames = N: core/detect/baseline.hpp) onto the current one with
// curr_from_base, compensate a global brightness change, take |difference| (eq. 6; these
// three in core/detect/difference.hpp), threshold (fixed, or adaptive at k x robust noise sigma),
// erode and dilate, and label connected components into Detections. Pure function of its inputs and
// DetectParams: the GUI reruns it alone when a detect.* slider moves.
#pragma once

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "core/detect/detect_params.hpp"
#include "core/detect/difference.hpp"
#include "core/detect/perspective_warp.hpp"
#include "core/detect/sparse_morphology.hpp"
#include "core/pipeline/frame_result.hpp"
#include "core/pipeline/image_pool.hpp"

namespace aw {

// Median of the CV_8U values of `image` where `valid` is non-zero (-1 when none).
int MaskedMedian(const cv::Mat& image, const cv::Mat& valid);
// The same median with sub-grey-level resolution: value i is taken as uniform over
// [i - 0.5, i + 0.5) and the median interpolated inside its bin (-1 when none). The adaptive
// threshold uses it so that k x MAD does not jump by k x 1.48 grey levels at a time.
double MaskedMedianInterpolated(const cv::Mat& image, const cv::Mat& valid);
// The same interpolation for the q-quantile (0 < q < 1), also giving the number of valid
// pixels (count may be null).
double MaskedQuantileInterpolated(const cv::Mat& image, const cv::Mat& valid, double q,
                                  long long* count);
// z with P(|N(0, 1)| < z) = q: the q-quantile of |difference| over z estimates sigma.
double HalfNormalQuantile(double q);

class Detector {
 public:
  // Runs the stage on curr_gray against its baseline frame (base.gray warped by
  // base.curr_from_base; the threshold's noise estimate is taken from that difference, so a
  // longer baseline's larger registration noise raises its own bar). When !base.usable(),
  // `out` says so (ran = false, no images, no detections). Images in `out` come from this
  // detector's pool and are never written again while anyone holds them.
  void Run(const cv::Mat& curr_gray, const BaselineFrame& base, const DetectParams& params,
           DetectionFrame* out, StageTimings* timings);
  // The paper's pair: curr_gray against prev_gray (a baseline of 1 frame when homography.ok).
  void Run(const cv::Mat& prev_gray, const cv::Mat& curr_gray, const HomographyResult& homography,
           const DetectParams& params, DetectionFrame* out, StageTimings* timings);

 private:
  ImagePool pool_;
  FrameDifferencer differencer_;
  cv::Mat weak_seed_, weak_recon_, weak_mask_;
  cv::Mat labels_, stats_, centroids_, tmp_, recon_, kernel_erode_, kernel_dilate_;
  SparseMorphologyScratch morph_scratch_;
  int kernel_key_[3] = {-1, -1, -1};
  cv::Mat edge_curr_, edge_prev_, edge_kernel_, edge_lut_;
};

}  // namespace aw
