#include "core/homography/camera_rotation.hpp"

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

namespace aw {

cv::Matx33d IntrinsicsFromFov(cv::Size image, double hfov_deg) {
  const double f = 0.5 * image.width / std::tan(0.5 * hfov_deg * CV_PI / 180.0);
  return cv::Matx33d(f, 0, 0.5 * (image.width - 1), 0, f, 0.5 * (image.height - 1), 0, 0, 1);
}

cv::Matx33d RotationFromRays(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k,
                             cv::Size image) {
  const cv::Matx33d k_inv = k.inv();
  cv::Matx33d m = cv::Matx33d::zeros();  // sum of b a^T over the grid
  constexpr int kGrid = 5;
  int used = 0;
  for (int j = 0; j < kGrid; ++j) {
    for (int i = 0; i < kGrid; ++i) {
      const cv::Vec3d p((image.width - 1) * i / (kGrid - 1.0),
                        (image.height - 1) * j / (kGrid - 1.0), 1.0);
      cv::Vec3d q = curr_from_prev * p;
      if (!(std::abs(q[2]) > 1e-12) || !std::isfinite(q[0]) || !std::isfinite(q[1])) continue;
      q *= 1.0 / q[2];
      cv::Vec3d a = k_inv * p, b = k_inv * q;
      a *= 1.0 / cv::norm(a);
      b *= 1.0 / cv::norm(b);
      m += b * a.t();
      ++used;
    }
  }
  if (used < 3) return cv::Matx33d::eye();
  cv::Matx31d w;
  cv::Matx33d u, vt;
  cv::SVD::compute(m, w, u, vt);
  const double d = cv::determinant(u * vt) < 0 ? -1.0 : 1.0;
  return u * cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, d) * vt;
}

cv::Matx33d RotationFromHomography(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k,
                                   cv::Size image) {
  std::vector<cv::Mat> rotations, translations, normals;
  int n = 0;
  try {
    n = cv::decomposeHomographyMat(cv::Mat(curr_from_prev), cv::Mat(k), rotations, translations,
                                   normals);
  } catch (const cv::Exception&) {
    n = 0;
  }
  int best = -1;
  double best_ny = -1;
  for (int i = 0; i < n; ++i) {
    const cv::Matx33d r(rotations[i]);
    const cv::Vec3d nv(normals[i]);
    const double ny = std::abs(nv[1]) / std::max(1e-12, cv::norm(nv));
    if (std::isfinite(ny) && std::abs(cv::determinant(r) - 1.0) < 1e-6 && ny > best_ny) {
      best_ny = ny;
      best = i;
    }
  }
  if (best >= 0) return cv::Matx33d(rotations[best]);
  return RotationFromRays(curr_from_prev, k, image);
}

cv::Matx33d RotationOnlyHomography(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k,
                                   cv::Size image) {
  cv::Matx33d h = k * RotationFromHomography(curr_from_prev, k, image) * k.inv();
  return h * (1.0 / h(2, 2));
}

void CameraOrientation::Advance(const cv::Matx33d& curr_from_prev, const cv::Matx33d& k,
                                cv::Size image) {
  // ray_curr = R ray_prev, so ref_from_curr = ref_from_prev R^T.
  ref_from_cam_ = ref_from_cam_ * RotationFromHomography(curr_from_prev, k, image).t();
}

}  // namespace aw
