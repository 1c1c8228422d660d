#include "core/synth/camera.hpp"

#include <cmath>

namespace aw::synth {

Intrinsics Intrinsics::FromFov(int width_px, int height_px, double hfov_deg) {
  Intrinsics in;
  in.width_px = width_px;
  in.height_px = height_px;
  in.fx_px = 0.5 * width_px / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  in.fy_px = in.fx_px;
  in.cx_px = 0.5 * (width_px - 1);
  in.cy_px = 0.5 * (height_px - 1);
  return in;
}

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx_px, 0, cx_px, 0, fy_px, cy_px, 0, 0, 1;
  return k;
}

Eigen::Matrix3d WorldFromBody(double roll_rad, double pitch_rad, double yaw_rad) {
  // Rotation about body y (left) by -pitch lifts the nose; about x by +roll lowers the right wing.
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d BodyFromCameraAxes() {
  Eigen::Matrix3d b;
  // Columns: camera x (right) = body -y, camera y (down) = body -z, camera z (forward) = body x.
  b << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return b;
}

bool ProjectPoint(const Intrinsics& in, const CameraPose& pose, const Eigen::Vector3d& world_m,
                  Eigen::Vector2d* px, double* depth_m, double min_depth_m) {
  const Eigen::Vector3d c = pose.world_from_cam.transpose() * (world_m - pose.position_m);
  if (depth_m) *depth_m = c.z();
  if (c.z() <= min_depth_m) return false;
  *px = Eigen::Vector2d(in.fx_px * c.x() / c.z() + in.cx_px, in.fy_px * c.y() / c.z() + in.cy_px);
  return true;
}

Eigen::Matrix3d NormalizeHomography(const Eigen::Matrix3d& h) {
  if (std::abs(h(2, 2)) > 1e-12 * h.norm()) return h / h(2, 2);
  return h / h.norm();
}

Eigen::Matrix3d ImageFromGround(const Intrinsics& in, const CameraPose& pose) {
  const Eigen::Matrix3d cam_from_world = pose.world_from_cam.transpose();
  const Eigen::Vector3d t = -cam_from_world * pose.position_m;
  Eigen::Matrix3d m;
  m.col(0) = cam_from_world.col(0);
  m.col(1) = cam_from_world.col(1);
  m.col(2) = t;
  return NormalizeHomography(in.K() * m);
}

Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1.0);
  return q.head<2>() / q.z();
}

}  // namespace aw::synth
