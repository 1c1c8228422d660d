// Renders a Scenario frame by frame with exact ground truth: the camera's pose, the true
// frame-to-frame ground homography, and each object's box, range and time to closest approach.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "core/io/mot_io.hpp"
#include "core/synth/camera.hpp"
#include "core/synth/scenario.hpp"

namespace aw::synth {

// One object in one frame. The box is the tight pixel box of its drawn silhouette in MOT
// convention (x, y: top-left corner, pixel i covers [i, i+1)), clipped to the image; visible is
// false when the object is behind the camera, outside the image, or smaller than 1 px.
struct ObjectTruth {
  int id = 0;
  ObjectClass cls = ObjectClass::kUnknown;
  bool visible = false;
  double x_px = 0, y_px = 0, w_px = 0, h_px = 0;
  double visibility = 0;     // clipped box area / unclipped box area
  double range_m = 0;        // distance from the camera
  double time_to_cpa_s = 0;  // time until closest approach (negative after it)
  // Share (0..1) of the box's pixels whose background (what the object hides) is textured
  // ground (see kTexturedMinContrast); 0 when not visible. Sampled on up to 8 x 8 pixel centres.
  double ground_share = 0;
  // How far the object stands out from what it hides (grey levels, 0..255): the mean, over the
  // pixels its antialiased silhouette covers at least half, of |Y(frame as drawn) -
  // Y(background)|, with Y = 0.299 R + 0.587 G + 0.114 B and the background the same frame
  // rendered without objects. Measured before motion blur, exposure and noise. NaN when not
  // visible, when it covers no pixel by half, and from Truth() (it needs the pixels).
  double contrast_gl = std::numeric_limits<double>::quiet_NaN();
};

// Ground pixels count as textured while the haze leaves at least this share of the ground
// texture's contrast (exp(-distance / visibility_m) >= kTexturedMinContrast); farther ground,
// and sky, do not.
inline constexpr double kTexturedMinContrast = 0.5;
// Image columns at which FrameTruth::textured_top_y_px samples the textured region's top
// boundary: x_k = k (width - 1) / (kGroundProfileColumns - 1).
inline constexpr int kGroundProfileColumns = 9;

struct FrameTruth {
  int frame = 0;  // 0-based
  double time_s = 0;
  // Ground-plane homography: previous-frame pixels -> current-frame pixels (identity for 0).
  Eigen::Matrix3d curr_from_prev = Eigen::Matrix3d::Identity();
  std::vector<ObjectTruth> objects;  // in scenario order
  // Where the ground is in this frame's image (pixel-centre coordinates). The horizon (the
  // image of the ground plane's line at infinity) as its row at column x = 0 and at x = width
  // - 1 (may lie outside the image; NaN when the horizon is (nearly) vertical in the image or
  // not defined). Ground lies on the side of the line the camera's downward rays fall on.
  double horizon_left_y_px = 0, horizon_right_y_px = 0;
  double ground_fraction = 0;    // share of the image's pixels that show ground (0..1)
  double textured_fraction = 0;  // share of the image's pixels that show textured ground
  // kGroundProfileColumns entries: at column x_k the top row of the textured ground region,
  // i.e. the smallest row y such that every pixel (x_k, y'), y <= y' < height, shows textured
  // ground; height when the column's bottom pixel is not textured ground.
  std::vector<double> textured_top_y_px;
};

struct ClosestApproach {
  double time_s = 0;  // may lie outside the clip
  double range_m = 0;
};

class SceneRenderer {
 public:
  // Builds the ground texture from the scenario (procedural or photo).
  explicit SceneRenderer(const Scenario& scenario);
  // Uses the given tileable BGR texture (scenario.ground.m_per_px metres per texture pixel).
  SceneRenderer(const Scenario& scenario, const cv::Mat& ground_bgr);

  const Scenario& scenario() const { return sc_; }
  const Intrinsics& intrinsics() const { return in_; }
  int frame_count() const { return sc_.frame_count(); }
  double TimeOfFrame(int frame) const { return frame / sc_.fps; }

  // Camera pose at time t (path, bank, mount and turbulence).
  CameraPose PoseAt(double t_s) const;
  // Ground (x, y metres) -> pixels at time t.
  Eigen::Matrix3d ImageFromGroundAt(double t_s) const;
  // The true curr_from_prev of frame `frame` (identity for frame 0).
  Eigen::Matrix3d CurrFromPrev(int frame) const;
  // Ground point of texture pixel (u, v) (pixel-centre convention).
  Eigen::Vector2d GroundFromTexture(const Eigen::Vector2d& uv) const;

  // World position of object k (scenario order) at time t, and its range from the camera.
  Eigen::Vector3d ObjectPositionAt(size_t k, double t_s) const;
  double RangeAt(size_t k, double t_s) const;
  const std::vector<ClosestApproach>& closest_approaches() const { return cpa_; }

  // Renders frame `frame` (0-based) into *out_bgr (CV_8UC3, reallocated only when its size or
  // type differs) and fills *truth (with each object's contrast_gl). Frames are independent: any
  // order gives the same pixels.
  void Render(int frame, cv::Mat* out_bgr, FrameTruth* truth);

  // Truth without rendering pixels (boxes computed from the same projection; contrast_gl NaN).
  FrameTruth Truth(int frame) const;

  const cv::Mat& ground_texture() const { return levels_.front(); }

  // CPU seconds of the rendering thread spent per stage over all Render() calls so far (work
  // OpenCV hands to its worker threads is not counted; --threads 1 counts everything).
  struct Timings {
    double background_s = 0, objects_s = 0, blur_s = 0, expose_s = 0;
  };
  const Timings& timings() const { return timings_; }

 private:
  struct Piece {
    std::vector<Eigen::Vector3d> verts;  // body frame, units of span
    double shade = 1.0;
    int flap = 0;  // +1 left wing, -1 right wing (rotated by the wing beat)
  };
  struct AircraftState {
    Eigen::Vector3d position_m;
    double heading_rad, speed_mps, bank_rad;
    Eigen::Vector3d velocity_mps;
  };

  // The steps of construction, in this order (the random streams depend on it).
  void Init(const cv::Mat& ground_bgr);
  // levels_ (wrap-consistent pyramid of the ground texture) and padded_ (levels as sampled).
  void BuildTexturePyramid(const cv::Mat& ground_bgr);
  // jitter_: per axis 8 sinusoids, log-uniform frequencies in camera.jitter's band, amplitude
  // ~ 1/sqrt(f), scaled to the axis's RMS (degrees in the scenario, radians here).
  void MakeJitter(std::mt19937_64* rng);
  // cloud_: tileable soft cloud density (a few octaves of smooth noise, 0..1).
  void MakeClouds(std::mt19937_64* rng);
  // The object model's pieces, in units of its span (car: of its length).
  static std::vector<Piece> Silhouette(const ObjectSpec& o);
  // cpa_: each object's time and range of closest approach to the camera.
  void FindClosestApproaches();
  AircraftState CameraAircraftAt(double t_s) const;
  Eigen::Matrix3d ObjectAttitude(size_t k, double t_s) const;
  // Projects object k; false when not drawable. pts: per piece, projected vertices.
  bool ProjectObject(size_t k, double t_s, const CameraPose& pose,
                     std::vector<std::vector<cv::Point2f>>* pts, std::vector<double>* depth,
                     ObjectTruth* truth) const;
  void RenderBackground(const CameraPose& pose, cv::Mat* out);
  // The steps of RenderBackground (tex_from_img: image pixels -> ground-texture pixels).
  // Fills grid_atm_ (BGR haze-and-sky colour x (1 - transmission), transmission) and grid_lod_
  // (texture level) at the centres of the grid_step_ x grid_step_ cells; true when some cell
  // sees the ground through the haze.
  bool ShadeGrid(const CameraPose& pose, const Eigen::Matrix3d& tex_from_img);
  // Rows by x grid_step_ .. + grid_step_ - 1 of *out: the texture levels the band needs,
  // blended by lod_ into acc_ and composed with atm_ (xmin, xmax: scratch, one per level).
  // Samples texture level k bilinearly into columns x0 .. x0 + width - 1 of dst (one band of
  // rows; tex_from_rect maps dst's pixels to level-k texture pixels), from padded_ where the
  // footprint fits its border, else with wrapped samples.
  void WarpLevel(int k, const Eigen::Matrix3d& tex_from_rect, int x0, int width, cv::Mat dst);
  void ComposeGroundBand(int by, const Eigen::Matrix3d& tex_from_img, std::vector<int>* xmin,
                         std::vector<int>* xmax, cv::Mat* out);
  // Draws the objects over the background in *out; contrast_gl[k] = object k's contrast
  // (ObjectTruth::contrast_gl) against that background.
  void DrawObjects(double t_s, const CameraPose& pose, cv::Mat* out,
                   std::vector<double>* contrast_gl);
  void MotionBlur(double t_s, cv::Mat* out);
  void Expose(int frame, double t_s, cv::Mat* out);
  double Jitter(int axis, double t_s) const;
  // Contrast left to the ground texture seen at pixel (x, y) (exp(-distance / visibility));
  // 0 for sky. ray_from_px = world_from_cam K^-1 of the pose.
  double GroundContrast(const Eigen::Matrix3d& ray_from_px, double cam_z, double x, double y) const;
  void FillGroundTruth(const CameraPose& pose, FrameTruth* ft) const;

  Scenario sc_;
  Intrinsics in_;
  Timings timings_;
  Eigen::Matrix3d tex_from_ground_;
  std::vector<cv::Mat> levels_;  // wrap-consistent texture pyramid, level 0 = texture
  // levels_ with a wrapped border of kTexturePadPx on every side (what WarpLevel samples).
  std::vector<cv::Mat> padded_;
  cv::Mat cloud_;  // CV_32F tileable cloud density
  double cloud_m_per_px_ = 20.0;
  cv::Mat noise_bank_;                      // CV_16SC3, larger than the frame
  std::vector<std::vector<Piece>> models_;  // per object
  std::vector<ClosestApproach> cpa_;
  struct Sine {
    double amp_rad, hz, phase;
  };
  std::vector<Sine> jitter_[3];

  int grid_step_ = 8;
  cv::Mat grid_atm_, grid_lod_;      // coarse: CV_32FC4 (haze*colour, 1-haze), CV_32F level
  cv::Mat atm_, lod_;                // full size
  cv::Mat acc_;                      // CV_32FC3 texture accumulator
  cv::Mat warp_tmp_;                 // CV_8UC3
  cv::Mat blur_acc_, blur_src_;      // CV_16UC3, CV_8UC3
  cv::Mat background_, silhouette_;  // CV_8UC3 frame before objects, CV_8U object mask
};

}  // namespace aw::synth
