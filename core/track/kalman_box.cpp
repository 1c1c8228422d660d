#include "core/track/kalman_box.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace aw {

BoxMeas MeasFromRect(const cv::Rect2d& r) {
  return {r.x + r.width / 2.0, r.y + r.height / 2.0, r.width, r.height};
}

cv::Rect2d RectFromState(const BoxState& s) {
  const double w = std::max(s(4), 0.0);
  const double h = std::max(s(6), 0.0);
  return {s(0) - w / 2.0, s(2) - h / 2.0, w, h};
}

cv::Point2d MapPoint(const cv::Matx33d& h, const cv::Point2d& p) {
  const double x = h(0, 0) * p.x + h(0, 1) * p.y + h(0, 2);
  const double y = h(1, 0) * p.x + h(1, 1) * p.y + h(1, 2);
  const double w = h(2, 0) * p.x + h(2, 1) * p.y + h(2, 2);
  if (std::abs(w) < 1e-12) return p;
  return {x / w, y / w};
}

namespace {

Eigen::Matrix<double, 4, 8> MeasMatrix() {
  Eigen::Matrix<double, 4, 8> H = Eigen::Matrix<double, 4, 8>::Zero();
  H(0, 0) = H(1, 2) = H(2, 4) = H(3, 6) = 1.0;
  return H;
}

// Measurement noise of a detection box of size (w, h): the fixed stds, raised to
// meas_rel_size times the box side along that axis (an extended blob's box jitters with it).
Eigen::Matrix4d MeasNoise(const KalmanParams& p, double w, double h) {
  const double sx = std::max(p.meas_pos_px, p.meas_rel_size * std::max(w, 0.0));
  const double sy = std::max(p.meas_pos_px, p.meas_rel_size * std::max(h, 0.0));
  const double sw = std::max(p.meas_size_px, p.meas_rel_size * std::max(w, 0.0));
  const double sh = std::max(p.meas_size_px, p.meas_rel_size * std::max(h, 0.0));
  Eigen::Vector4d d(sx, sy, sw, sh);
  Eigen::Matrix4d R = d.cwiseProduct(d).asDiagonal();
  return R;
}

}  // namespace

KalmanBox::KalmanBox(const BoxMeas& z, const KalmanParams& p) {
  x_ << z(0), 0, z(1), 0, z(2), 0, z(3), 0;
  P_.setZero();
  const Eigen::Matrix4d R = MeasNoise(p, z(2), z(3));
  const double v = p.init_vel_std_px * p.init_vel_std_px;
  P_.diagonal() << R(0, 0), v, R(1, 1), v, R(2, 2), v, R(3, 3), v;
}

void KalmanBox::InitVelocity(const BoxMeas& z_prev, const BoxMeas& z, const KalmanParams& p) {
  x_ << z(0), z(0) - z_prev(0), z(1), z(1) - z_prev(1), z(2), z(2) - z_prev(2), z(3),
      z(3) - z_prev(3);
  P_.setZero();
  const Eigen::Matrix4d R = MeasNoise(p, z(2), z(3));
  for (int k = 0; k < 4; ++k) {  // velocity = z - z_prev shares z's error
    const double r = R(k, k);
    P_(2 * k, 2 * k) = r;
    P_(2 * k + 1, 2 * k + 1) = 2 * r;
    P_(2 * k, 2 * k + 1) = P_(2 * k + 1, 2 * k) = r;
  }
  if (!p.eq10_size_velocity) {
    const double q = p.accel_size_px * p.accel_size_px;
    for (int k = 2; k < 4; ++k) {
      x_(2 * k + 1) = 0;
      P_(2 * k + 1, 2 * k + 1) = q;
      P_(2 * k, 2 * k + 1) = P_(2 * k + 1, 2 * k) = 0;
    }
  }
}

void KalmanBox::Predict(const KalmanParams& p) {
  BoxCov F = BoxCov::Identity();
  BoxCov Q = BoxCov::Zero();
  for (int k = 0; k < 4; ++k) {
    F(2 * k, 2 * k + 1) = 1.0;
    const double s = k < 2 ? p.accel_pos_px : p.accel_size_px;
    const double q = s * s;
    Q(2 * k, 2 * k) = q / 4.0;
    Q(2 * k, 2 * k + 1) = Q(2 * k + 1, 2 * k) = q / 2.0;
    Q(2 * k + 1, 2 * k + 1) = q;
  }
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
}

void KalmanBox::Update(const BoxMeas& z, const KalmanParams& p) {
  const Eigen::Matrix<double, 4, 8> H = MeasMatrix();
  const Eigen::Matrix4d R = MeasNoise(p, z(2), z(3));
  const Eigen::Matrix4d S = H * P_ * H.transpose() + R;
  const Eigen::Matrix<double, 8, 4> K = P_ * H.transpose() * S.inverse();
  x_ += K * (z - H * x_);
  const BoxCov I_KH = BoxCov::Identity() - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();  // Joseph form
}

void KalmanBox::ApplyHomography(const cv::Matx33d& h) {
  const cv::Point2d c(x_(0), x_(2));
  const cv::Point2d mc = MapPoint(h, c);
  // Jacobian of the mapping at c by central differences (1 px).
  const cv::Point2d dx =
      (MapPoint(h, c + cv::Point2d(1, 0)) - MapPoint(h, c - cv::Point2d(1, 0))) * 0.5;
  const cv::Point2d dy =
      (MapPoint(h, c + cv::Point2d(0, 1)) - MapPoint(h, c - cv::Point2d(0, 1))) * 0.5;
  Eigen::Matrix2d J;
  J << dx.x, dy.x, dx.y, dy.y;
  const double scale = std::sqrt(std::max(std::abs(J.determinant()), 1e-12));
  BoxCov A = BoxCov::Zero();
  // position (0, 2) and velocity (1, 3) through J; sizes and their rates scaled.
  A(0, 0) = J(0, 0);
  A(0, 2) = J(0, 1);
  A(2, 0) = J(1, 0);
  A(2, 2) = J(1, 1);
  A(1, 1) = J(0, 0);
  A(1, 3) = J(0, 1);
  A(3, 1) = J(1, 0);
  A(3, 3) = J(1, 1);
  for (int i = 4; i < 8; ++i) A(i, i) = scale;
  BoxState nx = A * x_;
  nx(0) = mc.x;
  nx(2) = mc.y;
  x_ = nx;
  P_ = A * P_ * A.transpose();
}

Eigen::Matrix2d KalmanBox::CentreInnovationCov(const KalmanParams& p, double det_w,
                                               double det_h) const {
  Eigen::Matrix2d S;
  S << P_(0, 0), P_(0, 2), P_(2, 0), P_(2, 2);
  const Eigen::Matrix4d R = MeasNoise(p, std::max(x_(4), det_w), std::max(x_(6), det_h));
  S += R.topLeftCorner<2, 2>();
  return S;
}

}  // namespace aw
