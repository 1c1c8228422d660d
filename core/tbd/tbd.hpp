// Track-before-detect channel (issue 35): finds small aircraft by appearance and persistence
// rather than by frame-to-frame change, for the target on a collision course that holds its
// bearing and so leaves almost no warped frame difference.
//
// Per frame:
// 1. SmallTargetFilter (core/tbd/small_target_filter.hpp): the dark and the bright close-minus-
//    open responses over the pyramid, pooled (mean or max, TbdParams::pooling) into cells of
//    cell_px px.
// 2. Standardisation per polarity of the pooled response r: z = min(z_clip_sigma, (r - m) / max(s,
//    noise_floor_gl)), m and s the mean and standard deviation of r over clutter_window_cells^2
//    cells around the cell, so textured ground and smooth sky are held to their own clutter.
// 3. Dynamic-programming (Viterbi) integration per polarity on the cell grid, in image
//    coordinates carried from frame to frame by the camera's rotation only:
//      S_k(c) = max(0, memory x max_{|d| <= search_radius_cells} S_{k-1}(H^-1 c + d)
//                      + z_k(c) - bias_sigma)
//    with H the rotation-only homography K R K^-1 (core/homography/camera_rotation.hpp: R from
//    decomposing the pipeline's curr_from_prev as a plane-induced homography, K from hfov_deg) in
//    grid coordinates, 0 outside the previous frame. S is kept on a canvas, the grid of an anchor
//    frame, into which each frame's z is carried through the chained rotations as the largest z of
//    the (up to) four cells around the carried point (a target falling between cells reaches all of
//    them, and is not averaged with its neighbours), so the statistic itself is not resampled frame
//    after frame (which would average a peak down under sub-cell motion); the anchor moves to the
//    current frame (one bilinear resampling of S) once the view has turned by an eighth of the grid
//    or warped by two cells at a corner. The statistic of the current grid is read from the canvas
//    the same way (largest of four). The max over the neighbourhood is the Viterbi
//    step over the velocity hypotheses |v| <= search_radius_cells cells per frame; the clamp at
//    0 and the drift make it a CUSUM: a cell whose standardised response stays above
//    bias_sigma for about threshold / (z - bias_sigma) frames reaches the threshold, even when
//    its single-frame response is below the clutter's peaks, while clutter streaming past
//    (ground moving in these coordinates) does not stay on one path long enough. On a frame
//    without a usable homography the rotation is taken as the identity.
// 4. Candidates: cells with S >= threshold that are the largest statistic (over both
//    polarities) within +-(search_radius_cells + 1) cells, the highest first, at most
//    max_candidates, each boxed from the filter response around the cell (the 4-connected
//    pixels of at least half the peak response at the level that gave the cell's response).
// Deterministic (no randomness, no threads of its own). After the first frame of a size, Process
// allocates only the homography decomposition's few 3x3 matrices and the candidates' vector
// growth.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "core/tbd/small_target_filter.hpp"
#include "core/tbd/tbd_params.hpp"
#include "core/types/detection.hpp"

namespace aw {

// Which detection channel produced a detection: a tracker association step that takes both
// channels' lists records this per track and frame.
enum class DetectionChannel : uint8_t {
  kFrameDifference = 0,  // core/detect: warped frame difference (paper §II.C)
  kTrackBeforeDetect = 1,
};

// One candidate of the TBD channel in the current frame.
struct TbdCandidate {
  DetectionChannel channel = DetectionChannel::kTrackBeforeDetect;
  cv::Rect2d bbox_px;      // current-frame pixels (top-left x, y; w, h)
  cv::Point2d centre_px;   // centre of bbox_px
  double statistic = 0;    // S of the cell (clutter spreads x frames), >= TbdParams::threshold
  double z = 0;            // this frame's standardised response of the cell (clutter spreads)
  double response_gl = 0;  // peak filter response in the box this frame (grey levels)
  Polarity polarity = Polarity::kDark;
  int level = 0;     // pyramid level whose response boxed it
  int scale_px = 0;  // structuring element at that level in full-resolution px
  cv::Point cell;    // grid cell (x, y) of the statistic's peak
};

// The candidate as a frame-difference-style Detection for a tracker that takes both lists:
// bbox_px, area_px = box area, centroid_px = box centre, mean_diff = response_gl (the grey
// levels it stands out by, the role mean_diff plays for a difference blob).
Detection ToDetection(const TbdCandidate& c);

class TbdChannel {
 public:
  // One frame. `curr_from_prev` maps the previous frame's pixels to this frame's (the
  // pipeline's homography, core/homography); ignored on the first frame and when
  // !homography_ok. `gray` is CV_8UC1; a change of size restarts the integration. `params`
  // must pass Check(). Fills *out (cleared first), highest statistic first.
  void Process(const cv::Mat& gray, const cv::Matx33d& curr_from_prev, bool homography_ok,
               const TbdParams& params, std::vector<TbdCandidate>* out);
  // Forgets the integration (the next frame is a first frame).
  void Reset() { frames_ = 0; }

  // The statistic S of polarity p after the last frame (CV_32F, cells; see grid()).
  const cv::Mat& statistic(Polarity p) const { return stat_[static_cast<int>(p)]; }
  // The last frame's standardised response z of polarity p (CV_32F, cells).
  const cv::Mat& standardised(Polarity p) const { return z_[static_cast<int>(p)]; }
  const SmallTargetFilter& filter() const { return filter_; }
  // The rotation-only curr_from_prev used on the last frame (px).
  const cv::Matx33d& rotation_homography() const { return rot_h_; }
  int frames() const { return frames_; }
  // Maps the last frame's grid (cells) into the canvas the statistic is integrated on.
  const cv::Matx33d& canvas_from_curr() const { return canvas_from_curr_; }

 private:
  void MoveCanvas(const cv::Matx33d& grid_prev_from_curr, cv::Size grid);
  void Standardise(int p, const TbdParams& params);
  void Integrate(int p, const TbdParams& params);
  void Extract(const TbdParams& params, std::vector<TbdCandidate>* out);
  bool Box(Polarity pol, cv::Point cell, const TbdParams& params, TbdCandidate* c);

  SmallTargetFilter filter_;
  int frames_ = 0;
  cv::Size size_;
  cv::Matx33d rot_h_ = cv::Matx33d::eye();
  // The statistic lives on a canvas: the grid of an anchor frame, carried by the rotation only.
  // canvas_from_curr_ maps this frame's grid into it (cells); reanchor_: this frame becomes the
  // anchor.
  cv::Matx33d canvas_from_curr_ = cv::Matx33d::eye();
  bool reanchor_ = false;
  cv::Mat canvas_[kPolarities], zc_;
  cv::Mat z_[kPolarities], stat_[kPolarities];
  cv::Mat mean_, sq_, mean_sq_, warped_, best_, combined_, combined_max_;
  struct Peak {
    float s;
    int x, y, p;
  };
  std::vector<Peak> peaks_;
  std::vector<cv::Point> stack_;
  cv::Mat visited_;
};

}  // namespace aw
