// The camera's rotation read from frame-to-frame homographies (core/homography/camera_rotation):
// intrinsics from a field of view, the rotation of a homography, and the orientation accumulated
// over a clip, as the track-before-detect channel and the collision estimate use them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/homography/camera_rotation.hpp"

namespace {

const cv::Size kFrame(640, 480);

cv::Matx33d RotY(double a) {
  return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
}
cv::Matx33d RotX(double a) {
  return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
}

double AngleDeg(const cv::Vec3d& a, const cv::Vec3d& b) {
  return std::acos(std::clamp(a.dot(b) / (cv::norm(a) * cv::norm(b)), -1.0, 1.0)) * 180.0 / CV_PI;
}

TEST(CameraRotation, IntrinsicsSpanTheFieldOfViewAcrossTheFrame) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  const cv::Matx33d k_inv = k.inv();
  // The left and right frame edges (x = -0.5 and w - 0.5, pixel centres at integers) are 60 deg
  // apart, the principal point's ray is the optical axis.
  const cv::Vec3d left = k_inv * cv::Vec3d(-0.5, 239.5, 1),
                  right = k_inv * cv::Vec3d(639.5, 239.5, 1);
  EXPECT_NEAR(AngleDeg(left, right), 60.0, 1e-9);
  EXPECT_NEAR(AngleDeg(k_inv * cv::Vec3d(319.5, 239.5, 1), cv::Vec3d(0, 0, 1)), 0.0, 1e-9);
}

TEST(CameraRotation, RecoversTheRotationOfAPureRotationHomographyAtAnyScale) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  const cv::Matx33d r = RotY(0.02) * RotX(-0.01);
  const cv::Matx33d h = (k * r * k.inv()) * 1.7;
  EXPECT_LE(cv::norm(aw::RotationFromHomography(h, k, kFrame) - r), 1e-6);
  const cv::Matx33d only = aw::RotationOnlyHomography(h, k, kFrame);
  EXPECT_LE(cv::norm(only - (k * r * k.inv()) * (1.0 / (k * r * k.inv())(2, 2))), 1e-6);
}

// A camera flying forward over the ground while it turns: the accumulated orientation follows
// the turn, and the ground's parallax does not add up into a spurious rotation.
TEST(CameraOrientation, FollowsTheTurnOverGroundParallax) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  const double pitch = 30.0 * CV_PI / 180.0;
  const cv::Vec3d n(0, std::cos(pitch), std::sin(pitch));  // ground normal, camera axes
  aw::CameraOrientation orient;
  cv::Matx33d ref_from_cam = cv::Matx33d::eye();
  constexpr int kFrames = 90;
  for (int i = 0; i < kFrames; ++i) {
    const cv::Matx33d r = RotY(0.004) * RotX(0.001 * std::sin(0.2 * i));  // curr_from_prev
    const cv::Vec3d t(0.2, 0.0, -1.0);  // forward and sideways, in camera units of ground depth
    const cv::Matx33d h = k * (r + (t * n.t()) * (1.0 / 40.0)) * k.inv();
    orient.Advance(h, k, kFrame);
    ref_from_cam = ref_from_cam * r.t();
  }
  EXPECT_LE(cv::norm(orient.ref_from_cam() - ref_from_cam), 1e-6);
  orient.Reset();
  EXPECT_EQ(orient.ref_from_cam(), cv::Matx33d::eye());
}

}  // namespace
