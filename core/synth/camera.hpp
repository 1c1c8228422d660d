// Pinhole camera over the ground plane z = 0 (world frame of scenario.hpp: metres, x east,
// y north, z up). Camera frame: x right, y down, z forward (optical axis). Pixel coordinates:
// 0-based, the centre of pixel (i, j) is at (i, j) (OpenCV's convention).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace aw::synth {

struct Intrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;

  // Square pixels, principal point at the image centre, horizontal field of view hfov_deg.
  static Intrinsics FromFov(int width_px, int height_px, double hfov_deg);
  Eigen::Matrix3d K() const;
};

// Rotation world_from_body for an aircraft body frame (x forward, y left, z up) with heading
// yaw_rad (from +x towards +y), pitch_rad (nose up > 0) and roll_rad (right wing down > 0),
// applied yaw, then pitch, then roll.
Eigen::Matrix3d WorldFromBody(double roll_rad, double pitch_rad, double yaw_rad);
// Rotation body_from_camera for a camera looking along body +x (no mount angles).
Eigen::Matrix3d BodyFromCameraAxes();

struct CameraPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_from_cam = Eigen::Matrix3d::Identity();
};

// Projects a world point; false when it is not in front of the camera (depth <= min_depth_m).
bool ProjectPoint(const Intrinsics& in, const CameraPose& pose, const Eigen::Vector3d& world_m,
                  Eigen::Vector2d* px, double* depth_m = nullptr, double min_depth_m = 1e-6);

// Homography mapping ground-plane points (x, y metres on z = 0, homogeneous) to pixels:
// K [r1 r2 t] with cam_from_world = [R | t]. Normalised so that its (2,2) entry is 1 when it is
// not near zero.
Eigen::Matrix3d ImageFromGround(const Intrinsics& in, const CameraPose& pose);

// Normalises a homography to H(2,2) = 1 (or unit Frobenius norm when H(2,2) is near zero).
Eigen::Matrix3d NormalizeHomography(const Eigen::Matrix3d& h);

// Applies a homography to a pixel.
Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& h, const Eigen::Vector2d& p);

}  // namespace aw::synth
