// A synthetic encounter: one scenario file (JSON) describes the camera, its flight path, the
// ground, the sky, the imaging chain and the objects flying in 3-D around the camera.
//
// World frame: metres, x east, y north, z up; the ground is the plane z = 0. Angles in the file
// are degrees; headings are measured from +x towards +y (counter-clockwise seen from above).
// Times are seconds from the first frame (frame 0 is at t = 0, frame i at t = i / fps).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io/mot_io.hpp"

namespace aw::synth {

// How the camera's aircraft flies. "straight": from start_m along heading_deg at speed_mps
// (climb_mps vertical). "circle": a level circle of radius_m about center_m at altitude_m,
// clockwise or not, starting at angle phase_deg (from +x) on the circle, banked into the turn by
// atan(v^2 / (g r)) when bank is true.
struct PathSpec {
  std::string kind = "straight";
  Eigen::Vector3d start_m{0.0, 0.0, 300.0};
  double heading_deg = 90.0;
  double speed_mps = 25.0;
  double climb_mps = 0.0;
  Eigen::Vector2d center_m{0.0, 0.0};
  double radius_m = 40.0;
  double altitude_m = 150.0;
  bool clockwise = true;
  double phase_deg = 0.0;
  bool bank = true;
};

// Camera mounting relative to the aircraft body (pitch < 0 looks down; yaw > 0 looks left).
struct MountSpec {
  double pitch_deg = -20.0;
  double yaw_deg = 0.0;
  double roll_deg = 0.0;
};

// Turbulence: a smooth random attitude disturbance (sum of sinusoids between min_hz and max_hz
// with random phases), RMS amplitude per axis in degrees.
struct JitterSpec {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  double min_hz = 0.3;
  double max_hz = 4.0;
};

struct CameraSpec {
  double hfov_deg = 60.0;  // horizontal field of view
  PathSpec path;
  MountSpec mount;
  JitterSpec jitter;
};

// Ground texture. "procedural": fields, roads, villages, trees; "photo": an image file (photo_path,
// relative to the scenario file's folder when not absolute), mirror-tiled. m_per_px: ground
// metres per texture pixel; size_px: side of the procedural tile (a power of two).
struct GroundSpec {
  std::string kind = "procedural";
  std::string photo_path;
  int size_px = 2048;
  double m_per_px = 0.5;
  double buildings = 0.5;  // 0..1 density of villages
  double trees = 0.5;      // 0..1 density of trees and woods
  double roads = 0.5;      // 0..1 density of roads and tracks
};

// Sky colours (RGB 0..255), soft clouds coverage 0..1 on a layer at cloud_altitude_m, haze:
// the fraction of the horizon colour seen through distance d is 1 - exp(-d / visibility_m).
struct SkySpec {
  Eigen::Vector3d zenith_rgb{70.0, 120.0, 200.0};
  Eigen::Vector3d horizon_rgb{190.0, 205.0, 220.0};
  double clouds = 0.0;
  double cloud_altitude_m = 1500.0;
  double visibility_m = 4000.0;
};

// A sudden exposure change from time_s on (gain and offset multiply/add to the whole schedule).
struct ExposureStep {
  double time_s = 0.0;
  double gain = 1.0;
  double offset = 0.0;
};

// Exposure: image = gain(t) * scene + offset(t), with
// gain(t) = gain * (1 + drift_per_s t) * (1 + flicker_amp sin(2 pi flicker_hz t)) * (1 + u_i)
// where u_i is uniform in +-random_amp per frame, times the steps in effect.
struct ExposureSpec {
  double gain = 1.0;
  double offset = 0.0;
  double drift_per_s = 0.0;
  double flicker_amp = 0.0;
  double flicker_hz = 0.0;
  double random_amp = 0.0;
  std::vector<ExposureStep> steps;
};

// Sensor and encoder. noise_sigma: Gaussian noise (grey levels); blur_exposure: shutter open
// time as a fraction of the frame interval (camera-motion blur), blur_samples sub-frames;
// crf: libx264 quality.
struct ImagingSpec {
  double noise_sigma = 2.0;
  double blur_exposure = 0.5;
  int blur_samples = 3;
  int crf = 23;
};

// An object's motion.
//  "encounter": a straight constant-velocity flight defined by the encounter geometry: at time
//     cpa_time_s it is at cpa_offset_m (forward, right, up of the camera aircraft's heading frame
//     at that time) and it moves with velocity rel_velocity_mps relative to the camera aircraft
//     at that time (same frame). Collision course: offset (0,0,0).
//  "arc": constant range about the camera: range_m, elevation_deg, bearing_deg(t) =
//     bearing_deg + bearing_rate_dps t, bearing from the camera aircraft's initial heading
//     (positive = right).
//  "circle": a level circle (center_m, radius_m, altitude_m, speed_mps, clockwise, phase_deg).
//  "linear": world position_m at t = 0 and velocity_mps.
//  "ground": a vehicle on z = 0, starting at (forward, right) = start_m of the camera aircraft's
//     ground point at t = 0, driving at heading_deg (relative to the camera's initial heading)
//     at speed_mps.
struct TrajectorySpec {
  std::string kind = "encounter";
  double cpa_time_s = 5.0;
  Eigen::Vector3d cpa_offset_m{0.0, 0.0, 0.0};
  Eigen::Vector3d rel_velocity_mps{-40.0, 0.0, 0.0};
  double range_m = 100.0;
  double elevation_deg = 0.0;
  double bearing_deg = 0.0;
  double bearing_rate_dps = 0.0;
  Eigen::Vector2d center_m{0.0, 0.0};
  double radius_m = 40.0;
  double altitude_m = 150.0;
  double speed_mps = 15.0;
  bool clockwise = false;
  double phase_deg = 0.0;
  Eigen::Vector3d position_m{0.0, 0.0, 0.0};
  Eigen::Vector3d velocity_mps{0.0, 0.0, 0.0};
  Eigen::Vector2d start_m{200.0, 0.0};
  double heading_deg = 0.0;
};

// Silhouette models: "bwb" (blended wing body, the paper's UAV), "fixed_wing", "helicopter" (span
// = rotor diameter), "quadrotor" (span = rotor tip to tip), "bird", "car".
struct ObjectSpec {
  int id = 1;
  std::string model = "fixed_wing";
  ObjectClass cls = ObjectClass::kAirplane;
  double span_m = 2.0;  // wing span (car: length)
  bool approaching = false;
  Eigen::Vector3d color_rgb{200.0, 200.0, 205.0};
  double flap_hz = 0.0;   // bird wing beat
  double flap_deg = 0.0;  // bird wing beat amplitude
  // Brightness factors (0..1) of the colour seen from below and from above the object's body
  // plane (where the sun lights it: top-lit objects look darker from below). Not used for cars.
  double shade_below = 0.72;
  double shade_above = 1.0;
  TrajectorySpec trajectory;
};

struct Scenario {
  std::string name;
  std::string source;  // the file it came from (for messages)
  std::string description;
  uint64_t seed = 1;
  int width_px = 640;
  int height_px = 480;
  double fps = 30.0;
  double duration_s = 8.0;
  CameraSpec camera;
  GroundSpec ground;
  SkySpec sky;
  ExposureSpec exposure;
  ImagingSpec imaging;
  std::vector<ObjectSpec> objects;

  int frame_count() const;
};

// Parses and validates a scenario. Unknown keys, wrong types, out-of-range values and
// inconsistent settings throw aw::Error(kInputError) "SOURCE: key 'a.b.c': problem".
Scenario ParseScenario(const nlohmann::json& j, const std::string& source);
// Reads a scenario file (errors as ParseScenario, plus unreadable file / not JSON).
Scenario LoadScenario(const std::string& path);

// Class ids of assets/clips/real/README.md for a silhouette model's default class.
ObjectClass DefaultClassOfModel(const std::string& model);

}  // namespace aw::synth
