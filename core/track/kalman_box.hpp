// Kalman filter of one track's box (paper §III.C): 8-state constant velocity model
//   X = [x, ẋ, y, ẏ, w, ẇ, h, ḣ]   (eq. 9)
// x, y the box centre and w, h its size in current-frame pixels; velocities in px per frame;
// one predict step per video frame.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/params/track_params.hpp"

namespace aw {

using BoxState = Eigen::Matrix<double, 8, 1>;
using BoxCov = Eigen::Matrix<double, 8, 8>;
using BoxMeas = Eigen::Matrix<double, 4, 1>;  // [x, y, w, h] (centre and size, px)

BoxMeas MeasFromRect(const cv::Rect2d& r);
cv::Rect2d RectFromState(const BoxState& s);

class KalmanBox {
 public:
  KalmanBox() = default;
  // First detection: position and size from z, velocities 0 with std init_vel_std_px.
  KalmanBox(const BoxMeas& z, const KalmanParams& p);

  // Second detection (eq. 10): velocities = z - z_first, position/size = z; covariance from the
  // measurement noise (velocity variance = twice the measurement variance). With
  // p.eq10_size_velocity off the size rates start at 0 with variance accel_size_px^2.
  void InitVelocity(const BoxMeas& z_prev, const BoxMeas& z, const KalmanParams& p);
  void Predict(const KalmanParams& p);
  void Update(const BoxMeas& z, const KalmanParams& p);
  // Carries the state into the next frame's pixels through curr_from_prev (camera motion):
  // centre mapped by H, velocities and covariance by H's Jacobian at the centre, size scaled by
  // the square root of the Jacobian's determinant.
  void ApplyHomography(const cv::Matx33d& curr_from_prev);

  // Predicted measurement and its innovation covariance for the centre (2x2), with the
  // measurement noise of a box as large as the larger of the predicted box and a candidate
  // detection of size det_w x det_h (px; 0 = the prediction's): KalmanParams::meas_rel_size of
  // that box (the same noise Update uses).
  Eigen::Vector2d Centre() const { return {x_(0), x_(2)}; }
  Eigen::Matrix2d CentreInnovationCov(const KalmanParams& p, double det_w = 0,
                                      double det_h = 0) const;

  const BoxState& state() const { return x_; }
  const BoxCov& cov() const { return P_; }
  cv::Rect2d Box() const { return RectFromState(x_); }

 private:
  BoxState x_ = BoxState::Zero();
  BoxCov P_ = BoxCov::Identity();
};

// Maps a point through a homography (previous-frame to current-frame pixels).
cv::Point2d MapPoint(const cv::Matx33d& h, const cv::Point2d& p);

}  // namespace aw
