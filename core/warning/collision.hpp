// Time to collision and miss distance of one track, with their uncertainties, and the warning
// decision built on them (CollisionParams).
//
// Model. In a camera frame that does not rotate with the camera (the reference frame: the
// camera's axes at some fixed instant, x right, y down, z forward) a target of linear size S
// at relative position P (m) projects to a box of linear size s = f S / P_z px centred at
// (cx + f P_x / P_z, cy + f P_y / P_z). In target sizes, p = P / S:
//   p_cam = ((x_c - cx) / s, (y_c - cy) / s, f / s),
// exact for a pinhole and a target facing the camera, and needing neither S nor the range. For
// constant relative velocity p(t) = p + v t is linear in time, so a constant-velocity Kalman
// filter on (p, v) (6 states, reference frame) is the whole estimator; each box is rotated into
// the reference frame with the camera's accumulated rotation (the rotation part of every
// frame-to-frame homography curr_from_prev). Closest approach: τ = -p.v / |v|² (s from now),
// miss vector m = p + v τ (target sizes, perpendicular to v). Their Gaussian (mean and
// covariance of (τ, m along two axes perpendicular to the mean v)) comes from the state's by the
// unscented transform; P(0 <= τ <= H and |m| <= M) is then integrated numerically (Simpson over
// τ, and over the disc |m| <= M of the conditional Gaussian of m given τ): deterministic.
//
// A box with a side within edge_margin_px of the frame edge is clipped along that axis: its
// size comes from the unclipped side and the track's aspect ratio (the mean log(h / w) of its
// unclipped boxes), its centre along that axis from the unclipped edge; a clipped box before
// any unclipped one, or one clipped along both axes or at both ends of one, is not measured.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/homography/camera_rotation.hpp"
#include "core/warning/collision_params.hpp"

namespace aw {

// Sides of a box (top-left x, y, w, h; px) within margin_px of the frame's edges, or whose
// corners curr_from_prev^-1 carries to within margin_px of (or beyond) the previous frame's
// edges (the strip the warped difference does not cover).
struct ClippedSides {
  bool left = false, right = false, top = false, bottom = false;
  bool Any() const { return left || right || top || bottom; }
};
ClippedSides FindClippedSides(const cv::Rect2d& box_px, cv::Size frame_px, double margin_px,
                              const cv::Matx33d& curr_from_prev = cv::Matx33d::eye());

struct CollisionEstimate {
  // At least min_measurements boxes measured, or min_measurements_imminent and the collision
  // (ttc + 2 ttc_sigma) due before the rest would be.
  bool ok = false;
  int measurements = 0;
  // Time to closest approach from now (s; negative: closest approach is past) and its std.
  double ttc_s = 0, ttc_sigma_s = 0;
  // Miss distance |m| (target sizes) and its std along m (sqrt of half the trace at m = 0).
  double miss_sizes = 0, miss_sigma_sizes = 0;
  double range_sizes = 0;  // |p| (target sizes)
  // P(0 <= τ <= alert_horizon_s and |m| <= max_miss_sizes) under the Gaussian of (τ, m).
  double p_collision = 0;
};

// P(0 <= τ <= horizon_s and m1² + m2² <= miss_bound²) for (τ, m1, m2) ~ N(mean, cov).
double CollisionProbability(const Eigen::Vector3d& mean, const Eigen::Matrix3d& cov,
                            double horizon_s, double miss_bound);

class CollisionFilter {
 public:
  // Not usable until assigned one built with intrinsics (started() stays false).
  CollisionFilter() = default;
  // k: the camera's intrinsics (IntrinsicsFromFov), frame_px its frame size.
  CollisionFilter(const CollisionParams& params, const cv::Matx33d& k, cv::Size frame_px);
  void Reset();
  // Moves the state dt_s seconds forward (constant velocity, white acceleration).
  void Predict(double dt_s);
  // Fuses one box (current-frame px) seen with the camera at ref_from_cam, in a frame whose
  // homography is curr_from_prev (for the clipped sides); false when the box gives no
  // measurement (clipped as described above, degenerate). The first measured box starts the
  // filter. A box outside the gate (CollisionParams::gate_nis_per_dof) is left out too (false).
  bool Update(const cv::Rect2d& box_px, const cv::Matx33d& ref_from_cam,
              const cv::Matx33d& curr_from_prev = cv::Matx33d::eye());
  double noise_scale() const { return noise_scale_; }  // λ (noise_prior_boxes)
  CollisionEstimate Estimate() const;
  bool started() const { return started_; }
  // State (p, v) in the reference frame (target sizes, target sizes / s) and its covariance.
  const Eigen::Matrix<double, 6, 1>& state() const { return x_; }
  const Eigen::Matrix<double, 6, 6>& covariance() const { return cov_; }

 private:
  CollisionParams p_;
  double f_px_ = 0, cx_px_ = 0, cy_px_ = 0;  // focal length and principal point of k (px)
  cv::Size frame_px_;
  bool started_ = false;
  int measurements_ = 0;
  double log_aspect_sum_ = 0;  // sum of log(h / w) over unclipped boxes
  int aspect_count_ = 0;
  double nis_sum_ = 0;  // Σ NIS / 3 over the updates after the first
  int nis_count_ = 0;
  int gated_in_row_ = 0;  // boxes left out by the gate since the last fused one
  double last_dt_s_ = 0;  // the latest Predict interval (s): the frame interval
  double noise_scale_ = 1.0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> cov_ = Eigen::Matrix<double, 6, 6>::Identity();
};

// The decision: p_warn = sigmoid(logit(p_collision) + aircraft_weight x
// logit(paper_probability)) (both clamped to [1e-9, 1 - 1e-9]; a NaN paper probability counts as
// 0.5, no evidence); true when the estimate is ok and p_warn >= p_star.
bool CollisionWarns(const CollisionEstimate& e, double paper_probability,
                    const CollisionParams& params, double* p_warn = nullptr);

}  // namespace aw
