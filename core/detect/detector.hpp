// The detection stage (paper §II.C and the blobs), a chain of stages over one frame and its
// baseline frame (the previous one, or frame t-N with baseline.frames = N: core/detect/
// baseline.hpp):
//  1. difference: warp the base frame onto the current one with curr_from_base, compensate a
//     global brightness change, |difference| (eq. 6; core/detect/difference.hpp);
//  2. threshold: fixed (the paper) or adaptive (k x robust noise sigma), optionally edge-aware
//     (raised per pixel by the edge strength the two frames share);
//  3. morphology: erosion (none, plain, or with reconstruction of the surviving components),
//     then dilation;
//  4. blobs: connected components within the size filters become Detections;
//  5. post-filter: weak candidates (components erosion removed whole but strong in the
//     difference).
// Pure function of its inputs and DetectParams (never modified): the GUI reruns it alone when a
// detect.* slider moves.
#pragma once

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "core/detect/detect_params.hpp"
#include "core/detect/difference.hpp"
#include "core/detect/perspective_warp.hpp"
#include "core/detect/sparse_morphology.hpp"
#include "core/types/frame_result.hpp"
#include "core/types/image_pool.hpp"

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
  // The stages of Run, in order.
  // Difference: warp, brightness compensation and |difference| (core/detect/difference.hpp),
  // restricted to BaselineFrame::low_texture on a homography-fallback frame; sets out->gain,
  // offset.
  void Difference(const cv::Mat& curr_gray, const BaselineFrame& base, const DetectParams& params,
                  DifferenceImages* images, DetectionFrame* out, StageTimings* timings);
  // Threshold, fixed (detect.threshold) or adaptive (k x the robust noise sigma, floored), in grey
  // levels; sets out->threshold_used and, adaptive, out->noise_sigma.
  static double BaseThreshold(const DetectParams& params, const DifferenceImages& images,
                              DetectionFrame* out);
  // Edge-aware threshold: mask_raw = diff > thr + allowance x edge strength (the smaller of the
  // two frames' 3x3 grey range) per pixel; returns the allowance used (detect.edge_allowance,
  // or the frame's measured one with edge_allowance_scale).
  double EdgeAwareThreshold(const cv::Mat& curr_gray, const DifferenceImages& images,
                            const DetectParams& params, double thr, cv::Mat* mask_raw);
  // The erosion and dilation kernels of params (rebuilt only when shape or size change).
  void UpdateKernels(const DetectParams& params);
  // Morphology: erode_passes erosions (none when 0), the surviving components restored whole
  // with detect.erode_reconstruct, then dilation into *mask. Returns the mask dilation started
  // from (mask_raw itself without erosion; else this detector's buffer, valid until the next Run).
  const cv::Mat& Morphology(const cv::Mat& mask_raw, const DetectParams& params, int erode_passes,
                            cv::Mat* mask);
  // detect.dilate_iterations dilations of `in` into *out (a copy when 0).
  void Dilate(const cv::Mat& in, const DetectParams& params, cv::Mat* out);
  // Blobs: the connected components of mask(roi) (roi in frame pixels) that pass the size
  // filters, in label order, appended to *sink.
  void EmitComponents(const cv::Mat& mask, const cv::Rect& roi, const cv::Mat& diff,
                      const cv::Mat& mask_raw, const DetectParams& params,
                      std::vector<Detection>* sink);
  // Post-filter, weak candidates (detect.weak_seed_ratio): the components of mask_raw holding a
  // pixel above ratio x thr that erosion removed whole (absent from `kept`), dilated and
  // labelled as the detections, appended to *sink.
  void WeakCandidates(const cv::Mat& diff, const cv::Mat& mask_raw, const cv::Mat& kept,
                      const DetectParams& params, double thr, std::vector<Detection>* sink);

  ImagePool pool_;
  FrameDifferencer differencer_;
  cv::Mat weak_seed_, weak_recon_, weak_mask_;
  cv::Mat labels_, stats_, centroids_, tmp_, recon_, kernel_erode_, kernel_dilate_;
  SparseMorphologyScratch morph_scratch_;
  int kernel_key_[3] = {-1, -1, -1};
  cv::Mat edge_curr_, edge_prev_, edge_kernel_, edge_lut_;
};

}  // namespace aw
