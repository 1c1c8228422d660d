// The camera's rotation read from frame-to-frame homographies, for every stage that needs it
// (track-before-detect, the collision estimate): pinhole intrinsics from a field of view, the
// rotation R that best explains a homography, the homography K R K^-1 it induces on directions
// (points at infinity), and the orientation accumulated over a clip. A target on a collision
// course holds its bearing in the world, so it stays at the same place in image coordinates
// carried from frame to frame by K R K^-1, while ground clutter moves.
#pragma once

#include <opencv2/core.hpp>

namespace aw {

// Pinhole intrinsics with square pixels, the principal point at the image centre
// ((w - 1) / 2, (h - 1) / 2) and focal length f = (w / 2) / tan(hfov / 2) (px).
cv::Matx33d IntrinsicsFromFov(cv::Size image, double hfov_deg);

// The rotation R (cam_curr_from_cam_prev) of a frame-to-frame homography read as induced by a
// plane (the ground): curr_from_prev ~ K (R + t n^T) K^-1 is decomposed
// (cv::decomposeHomographyMat, Malis & Vargas) and, of its solutions, the one whose plane normal n
// lies closest to the image's vertical axis gives R (the ground below a forward-looking camera
// pitched less than 45 degrees down; a camera looking nearly straight down is outside this
// contract, and so is a camera pitched only ~10 degrees and sliding purely sideways, where the
// other solution's normal is the more vertical one). For a pure rotation (t = 0, curr_from_prev = K
// R K^-1) every solution has that R. The translational parallax of the ground (forward flight, side
// slip) is thus not taken as rotation. When the decomposition fails: RotationFromRays.
cv::Matx33d RotationFromHomography(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k,
                                   cv::Size image);

// The rotation that maps the viewing rays of a 5 x 5 grid of previous-frame points (spanning the
// image) closest, in least squares over unit rays, to the rays of their images under
// curr_from_prev (Kabsch / Wahba fit via SVD): R exactly for a pure rotation; for a ground-plane
// homography with translation it also absorbs part of the translational flow. Identity when
// fewer than 3 grid points map to finite points.
cv::Matx33d RotationFromRays(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k,
                             cv::Size image);

// K R K^-1 for that R, normalised to (2, 2) = 1: the rotation-only curr_from_prev (px).
cv::Matx33d RotationOnlyHomography(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k,
                                   cv::Size image);

// The camera's orientation over a clip: ref_from_cam() maps a ray of the current camera frame
// into the reference frame (the first frame's camera axes).
class CameraOrientation {
 public:
  // The next frame, from its curr_from_prev (its RotationFromHomography only).
  void Advance(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k, cv::Size image);
  void Reset() { ref_from_cam_ = cv::Matx33d::eye(); }
  const cv::Matx33d& ref_from_cam() const { return ref_from_cam_; }

 private:
  cv::Matx33d ref_from_cam_ = cv::Matx33d::eye();
};

}  // namespace aw
