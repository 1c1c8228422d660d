#include "core/synth/renderer.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/synth/ground_texture.hpp"

namespace aw::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kG = 9.81;
constexpr int kShift = 4;
constexpr double kMinDepthM = 0.3;
// Wrapped border of each sampled texture level (pixels); see SceneRenderer::padded_.
constexpr int kTexturePadPx = 256;

uint64_t Mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

cv::Matx33d ToCv(const Eigen::Matrix3d& m) {
  return cv::Matx33d(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1),
                     m(2, 2));
}

using V3 = Eigen::Vector3d;

// Fills the convex hull of a piece's projected vertices into img (antialiased, kShift fixed
// point); hull and fixed are scratch buffers.
void FillPiece(const std::vector<cv::Point2f>& piece, const cv::Scalar& colour, cv::Mat* img,
               std::vector<cv::Point2f>* hull, std::vector<cv::Point>* fixed) {
  cv::convexHull(piece, *hull);
  fixed->clear();
  for (const auto& q : *hull)
    fixed->emplace_back(static_cast<int>(std::lround(q.x * (1 << kShift))),
                        static_cast<int>(std::lround(q.y * (1 << kShift))));
  cv::fillConvexPoly(*img, *fixed, colour, cv::LINE_AA, kShift);
}

// Rec. 601 luma of a BGR pixel (as cv::COLOR_BGR2GRAY).
double Luma(const cv::Vec3b& p) {
  return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
}

// Convex prism: planform (x, y) between heights z0 and z1.
std::vector<V3> Prism(const std::vector<Eigen::Vector2d>& xy, double z0, double z1) {
  std::vector<V3> v;
  for (const auto& p : xy) {
    v.emplace_back(p.x(), p.y(), z0);
    v.emplace_back(p.x(), p.y(), z1);
  }
  return v;
}
// Vertical fin: profile (x, z) between y0 and y1.
std::vector<V3> Fin(const std::vector<Eigen::Vector2d>& xz, double y0, double y1) {
  std::vector<V3> v;
  for (const auto& p : xz) {
    v.emplace_back(p.x(), y0, p.y());
    v.emplace_back(p.x(), y1, p.y());
  }
  return v;
}
std::vector<Eigen::Vector2d> MirrorY(std::vector<Eigen::Vector2d> xy) {
  for (auto& p : xy) p.y() = -p.y();
  return xy;
}

// *acc (CV_16UC3) = img (CV_8UC3, same size) when `first`, else *acc + img: exact integer sums,
// the same values as cv::add into CV_16U without its mixed-depth conversion buffers.
void Accumulate(const cv::Mat& img, bool first, cv::Mat* acc) {
  const int n = img.cols * img.channels();
  for (int y = 0; y < img.rows; ++y) {
    const uint8_t* src = img.ptr<uint8_t>(y);
    uint16_t* dst = acc->ptr<uint16_t>(y);
    if (first)
      for (int i = 0; i < n; ++i) dst[i] = src[i];
    else
      for (int i = 0; i < n; ++i) dst[i] = static_cast<uint16_t>(dst[i] + src[i]);
  }
}

// *img (CV_8UC3) += noise (CV_16SC3, same size), saturated to 0..255: the values of cv::add with
// dtype CV_8U, in one pass.
void AddNoise(const cv::Mat& noise, cv::Mat* img) {
  const int n = img->cols * img->channels();
  for (int y = 0; y < img->rows; ++y) {
    const int16_t* src = noise.ptr<int16_t>(y);
    uint8_t* dst = img->ptr<uint8_t>(y);
    for (int i = 0; i < n; ++i) dst[i] = cv::saturate_cast<uint8_t>(dst[i] + src[i]);
  }
}

// CPU time of the calling thread (s).
double ThreadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

SceneRenderer::SceneRenderer(const Scenario& scenario) : sc_(scenario) {
  Init(MakeGroundTexture(sc_.ground, sc_.seed, sc_.source));
}

SceneRenderer::SceneRenderer(const Scenario& scenario, const cv::Mat& ground_bgr) : sc_(scenario) {
  Init(ground_bgr);
}

void SceneRenderer::Init(const cv::Mat& ground_bgr) {
  in_ = Intrinsics::FromFov(sc_.width_px, sc_.height_px, sc_.camera.hfov_deg);
  const double mpp = sc_.ground.m_per_px;
  tex_from_ground_ << 1.0 / mpp, 0, 0, 0, -1.0 / mpp, 0, 0, 0, 1;
  BuildTexturePyramid(ground_bgr);

  std::mt19937_64 rng(Mix(sc_.seed ^ 0x51ull));
  MakeJitter(&rng);
  if (sc_.sky.clouds > 0) MakeClouds(&rng);

  if (sc_.imaging.noise_sigma > 0) {
    noise_bank_.create(sc_.height_px + 128, sc_.width_px + 128, CV_16SC3);
    cv::RNG cvrng(Mix(sc_.seed ^ 0x77ull));
    cvrng.fill(noise_bank_, cv::RNG::NORMAL, 0, sc_.imaging.noise_sigma);
  }

  grid_step_ = 8;
  while (grid_step_ > 1 && (sc_.width_px % grid_step_ || sc_.height_px % grid_step_))
    grid_step_ /= 2;

  models_.clear();
  for (const ObjectSpec& o : sc_.objects) {
    std::vector<Piece> m = Silhouette(o);
    for (Piece& p : m)
      for (V3& v : p.verts) v *= o.span_m;
    models_.push_back(std::move(m));
  }
  FindClosestApproaches();
}

void SceneRenderer::BuildTexturePyramid(const cv::Mat& ground_bgr) {
  // Texture pyramid whose borders wrap like the texture itself.
  levels_.clear();
  levels_.push_back(ground_bgr.clone());
  while (levels_.back().cols >= 32 && levels_.back().rows >= 32 && levels_.back().cols % 2 == 0 &&
         levels_.back().rows % 2 == 0 && levels_.size() < 14) {
    const cv::Mat& src = levels_.back();
    cv::Mat padded, down;
    cv::copyMakeBorder(src, padded, 8, 8, 8, 8, cv::BORDER_WRAP);
    cv::pyrDown(padded, down);
    levels_.push_back(down(cv::Rect(4, 4, src.cols / 2, src.rows / 2)).clone());
  }
  // Each level with a wrapped border of kTexturePadPx, so that a footprint of up to that much
  // beyond the tile is sampled inside the image (OpenCV's border path is several times slower).
  padded_.assign(levels_.size(), cv::Mat());
  for (size_t k = 0; k < levels_.size(); ++k)
    cv::copyMakeBorder(levels_[k], padded_[k], kTexturePadPx, kTexturePadPx, kTexturePadPx,
                       kTexturePadPx, cv::BORDER_WRAP);
}

void SceneRenderer::MakeJitter(std::mt19937_64* rng_in) {
  std::mt19937_64& rng = *rng_in;
  std::uniform_real_distribution<double> u01(0, 1);
  // Turbulence: 8 sinusoids per axis, log-uniform frequencies, amplitude ~ 1/sqrt(f), scaled
  // to the requested RMS.
  const double rms[3] = {sc_.camera.jitter.roll_deg, sc_.camera.jitter.pitch_deg,
                         sc_.camera.jitter.yaw_deg};
  for (int a = 0; a < 3; ++a) {
    jitter_[a].clear();
    double power = 0;
    for (int k = 0; k < 8; ++k) {
      const double hz = sc_.camera.jitter.min_hz *
                        std::pow(sc_.camera.jitter.max_hz / sc_.camera.jitter.min_hz, u01(rng));
      const double amp = 1.0 / std::sqrt(hz);
      jitter_[a].push_back({amp, hz, 2 * M_PI * u01(rng)});
      power += 0.5 * amp * amp;
    }
    const double scale = power > 0 ? rms[a] * kDeg / std::sqrt(power) : 0.0;
    for (auto& s : jitter_[a]) s.amp_rad *= scale;
  }
}

void SceneRenderer::MakeClouds(std::mt19937_64* rng_in) {
  std::mt19937_64& rng = *rng_in;
  std::uniform_real_distribution<double> u01(0, 1);
  // Tileable soft clouds: a few octaves of smooth noise.
  const int n = 256;
  cloud_ = cv::Mat::zeros(n, n, CV_32F);
  double w = 1.0;
  for (int cells = 4; cells <= 32; cells *= 2, w *= 0.5) {
    cv::Mat grid(cells, cells, CV_32F), padded, big;
    for (int y = 0; y < cells; ++y)
      for (int x = 0; x < cells; ++x) grid.at<float>(y, x) = static_cast<float>(u01(rng));
    cv::copyMakeBorder(grid, padded, 2, 2, 2, 2, cv::BORDER_WRAP);
    const int k = n / cells;
    cv::resize(padded, big, cv::Size((cells + 4) * k, (cells + 4) * k), 0, 0, cv::INTER_CUBIC);
    cloud_ += big(cv::Rect(2 * k, 2 * k, n, n)) * w;
  }
  cloud_ /= 1.875;
  cloud_m_per_px_ = 30.0;
}

std::vector<SceneRenderer::Piece> SceneRenderer::Silhouette(const ObjectSpec& o) {
  std::vector<Piece> m;
  using P = Eigen::Vector2d;
  if (o.model == "bwb") {
    m.push_back({Prism({P(0.32, 0), P(0.22, 0.10), P(-0.05, 0.16), P(-0.22, 0.14), P(-0.26, 0),
                        P(-0.22, -0.14), P(-0.05, -0.16), P(0.22, -0.10)},
                       -0.045, 0.045),
                 1.0, 0});
    const std::vector<P> wing = {P(0.10, 0.13), P(-0.13, 0.5), P(-0.23, 0.5), P(-0.20, 0.13)};
    m.push_back({Prism(wing, -0.012, 0.012), 0.93, 0});
    m.push_back({Prism(MirrorY(wing), -0.012, 0.012), 0.93, 0});
    const std::vector<P> winglet = {P(-0.14, 0.0), P(-0.20, 0.08), P(-0.24, 0.08), P(-0.23, 0)};
    m.push_back({Fin(winglet, 0.495, 0.505), 0.85, 0});
    m.push_back({Fin(winglet, -0.505, -0.495), 0.85, 0});
  } else if (o.model == "fixed_wing") {
    m.push_back(
        {Prism({P(0.25, 0.04), P(-0.42, 0.03), P(-0.42, -0.03), P(0.25, -0.04)}, -0.045, 0.045),
         1.0, 0});
    std::vector<V3> nose = Prism({P(0.25, 0.04), P(0.25, -0.04)}, -0.045, 0.045);
    nose.emplace_back(0.36, 0, 0);
    m.push_back({nose, 1.0, 0});
    const std::vector<P> wing = {P(0.07, 0.03), P(0.04, 0.5), P(-0.06, 0.5), P(-0.09, 0.03)};
    m.push_back({Prism(wing, 0.02, 0.035), 0.92, 0});
    m.push_back({Prism(MirrorY(wing), 0.02, 0.035), 0.92, 0});
    m.push_back({Prism({P(-0.33, 0.02), P(-0.36, 0.17), P(-0.42, 0.17), P(-0.42, -0.17),
                        P(-0.36, -0.17), P(-0.33, -0.02)},
                       0.0, 0.012),
                 0.9, 0});
    m.push_back(
        {Fin({P(-0.32, 0.04), P(-0.40, 0.17), P(-0.44, 0.17), P(-0.43, 0.04)}, -0.007, 0.007), 0.85,
         0});
  } else if (o.model == "bird") {
    m.push_back({Prism({P(0.20, 0), P(0.14, 0.035), P(0.0, 0.055), P(-0.14, 0.04), P(-0.2, 0),
                        P(-0.14, -0.04), P(0.0, -0.055), P(0.14, -0.035)},
                       -0.04, 0.04),
                 1.0, 0});
    m.push_back(
        {Prism({P(-0.16, 0.03), P(-0.30, 0.07), P(-0.30, -0.07), P(-0.16, -0.03)}, -0.01, 0.01),
         0.95, 0});
    const std::vector<P> wing = {P(0.07, 0.04), P(0.02, 0.5), P(-0.07, 0.44), P(-0.09, 0.04)};
    m.push_back({Prism(wing, -0.008, 0.008), 0.9, +1});
    m.push_back({Prism(MirrorY(wing), -0.008, 0.008), 0.9, -1});
  } else if (o.model == "helicopter") {
    // Cabin, tail boom, tail fin, and the main rotor disc (a thin 12-gon, span = its diameter).
    m.push_back({Prism({P(0.30, 0), P(0.24, 0.09), P(0.05, 0.11), P(-0.08, 0.08), P(-0.10, 0),
                        P(-0.08, -0.08), P(0.05, -0.11), P(0.24, -0.09)},
                       -0.10, 0.06),
                 1.0, 0});
    m.push_back(
        {Prism({P(-0.08, 0.025), P(-0.52, 0.012), P(-0.52, -0.012), P(-0.08, -0.025)}, 0.0, 0.04),
         0.95, 0});
    m.push_back(
        {Fin({P(-0.44, 0.03), P(-0.50, 0.16), P(-0.55, 0.16), P(-0.53, 0.0)}, -0.006, 0.006), 0.85,
         0});
    std::vector<P> disc;
    for (int k = 0; k < 12; ++k)
      disc.emplace_back(0.5 * std::cos(k * M_PI / 6), 0.5 * std::sin(k * M_PI / 6));
    m.push_back({Prism(disc, 0.085, 0.09), 0.80, 0});
  } else if (o.model == "quadrotor") {
    // Centre body, two crossed arms, four rotor discs at the arm ends (span = tip to tip).
    m.push_back(
        {Prism({P(0.09, 0.06), P(-0.09, 0.06), P(-0.09, -0.06), P(0.09, -0.06)}, -0.05, 0.04), 1.0,
         0});
    const double a = 0.25;  // arm end, each axis
    for (int s = -1; s <= 1; s += 2) {
      m.push_back({Prism({P(a, s * a + 0.02), P(a, s * a - 0.02), P(-a, -s * a - 0.02),
                          P(-a, -s * a + 0.02)},
                         -0.01, 0.01),
                   0.9, 0});
    }
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2) {
        std::vector<P> rotor;
        for (int k = 0; k < 8; ++k)
          rotor.emplace_back(sx * a + 0.2 * std::cos(k * M_PI / 4),
                             sy * a + 0.2 * std::sin(k * M_PI / 4));
        m.push_back({Prism(rotor, 0.015, 0.02), 0.75, 0});
      }
  } else {  // car
    m.push_back(
        {Prism({P(0.5, 0.2), P(-0.5, 0.2), P(-0.5, -0.2), P(0.5, -0.2)}, 0.05, 0.30), 1.0, 0});
    m.push_back(
        {Prism({P(0.12, 0.18), P(-0.32, 0.18), P(-0.32, -0.18), P(0.12, -0.18)}, 0.30, 0.44), 0.45,
         0});
  }
  return m;
}

// Closest approach of each object: a fine scan of range over the clip (ties go to the earlier
// time), extended up to 30 s beyond the clip when the minimum sits at one of its ends, then
// refined by golden-section search.
void SceneRenderer::FindClosestApproaches() {
  cpa_.clear();
  const double t_end = (frame_count() - 1) / sc_.fps;
  for (size_t k = 0; k < sc_.objects.size(); ++k) {
    double best_t = 0, best_r = 1e300;
    auto scan = [&](double from, double to, double step) {
      for (double t = from; step > 0 ? t <= to : t >= to; t += step) {
        const double r = RangeAt(k, t);
        if (r < best_r - 1e-7 * best_r) best_r = r, best_t = t;
      }
    };
    scan(0.0, t_end, 0.01);
    if (best_t < 0.01) scan(-0.01, -30.0, -0.01);
    if (best_t > t_end - 0.01) scan(t_end + 0.01, t_end + 30.0, 0.01);
    double a = best_t - 0.01, b = best_t + 0.01;
    const double gr = 0.5 * (std::sqrt(5.0) - 1);
    for (int it = 0; it < 60; ++it) {
      const double c = b - gr * (b - a), d = a + gr * (b - a);
      if (RangeAt(k, c) < RangeAt(k, d))
        b = d;
      else
        a = c;
    }
    const double tc = 0.5 * (a + b);
    if (RangeAt(k, tc) < best_r)
      cpa_.push_back({tc, RangeAt(k, tc)});
    else
      cpa_.push_back({best_t, best_r});
  }
}

double SceneRenderer::Jitter(int axis, double t_s) const {
  double s = 0;
  for (const Sine& w : jitter_[axis]) s += w.amp_rad * std::sin(2 * M_PI * w.hz * t_s + w.phase);
  return s;
}

SceneRenderer::AircraftState SceneRenderer::CameraAircraftAt(double t) const {
  const PathSpec& p = sc_.camera.path;
  AircraftState s;
  s.speed_mps = p.speed_mps;
  if (p.kind == "circle") {
    const double dir = p.clockwise ? -1.0 : 1.0;
    const double alpha = p.phase_deg * kDeg + dir * p.speed_mps / p.radius_m * t;
    s.position_m = V3(p.center_m.x() + p.radius_m * std::cos(alpha),
                      p.center_m.y() + p.radius_m * std::sin(alpha), p.altitude_m);
    s.heading_rad = alpha + dir * M_PI / 2;
    s.bank_rad = p.bank ? -dir * std::atan(p.speed_mps * p.speed_mps / (kG * p.radius_m)) : 0.0;
    s.velocity_mps = V3(std::cos(s.heading_rad), std::sin(s.heading_rad), 0) * p.speed_mps;
  } else {
    s.heading_rad = p.heading_deg * kDeg;
    s.velocity_mps = V3(std::cos(s.heading_rad) * p.speed_mps,
                        std::sin(s.heading_rad) * p.speed_mps, p.climb_mps);
    s.position_m = p.start_m + s.velocity_mps * t;
    s.bank_rad = 0;
  }
  return s;
}

CameraPose SceneRenderer::PoseAt(double t_s) const {
  const AircraftState a = CameraAircraftAt(t_s);
  const PathSpec& p = sc_.camera.path;
  const double pitch =
      p.kind == "straight" && p.speed_mps > 0 ? std::atan2(p.climb_mps, p.speed_mps) : 0.0;
  const MountSpec& m = sc_.camera.mount;
  CameraPose pose;
  pose.position_m = a.position_m;
  pose.world_from_cam = WorldFromBody(a.bank_rad + Jitter(0, t_s), pitch + Jitter(1, t_s),
                                      a.heading_rad + Jitter(2, t_s)) *
                        WorldFromBody(m.roll_deg * kDeg, m.pitch_deg * kDeg, m.yaw_deg * kDeg) *
                        BodyFromCameraAxes();
  return pose;
}

Eigen::Matrix3d SceneRenderer::ImageFromGroundAt(double t_s) const {
  return synth::ImageFromGround(in_, PoseAt(t_s));
}

Eigen::Matrix3d SceneRenderer::CurrFromPrev(int frame) const {
  if (frame <= 0) return Eigen::Matrix3d::Identity();
  return NormalizeHomography(ImageFromGroundAt(TimeOfFrame(frame)) *
                             ImageFromGroundAt(TimeOfFrame(frame - 1)).inverse());
}

Eigen::Vector2d SceneRenderer::GroundFromTexture(const Eigen::Vector2d& uv) const {
  return Eigen::Vector2d(uv.x() * sc_.ground.m_per_px, -uv.y() * sc_.ground.m_per_px);
}

Eigen::Vector3d SceneRenderer::ObjectPositionAt(size_t k, double t) const {
  const TrajectorySpec& tr = sc_.objects[k].trajectory;
  auto frame_at = [&](double tt, V3* f, V3* r) {
    const double h = CameraAircraftAt(tt).heading_rad;
    *f = V3(std::cos(h), std::sin(h), 0);
    *r = V3(std::sin(h), -std::cos(h), 0);
  };
  const V3 up(0, 0, 1);
  if (tr.kind == "encounter") {
    V3 f, r;
    frame_at(tr.cpa_time_s, &f, &r);
    const AircraftState c = CameraAircraftAt(tr.cpa_time_s);
    const V3 p0 =
        c.position_m + f * tr.cpa_offset_m.x() + r * tr.cpa_offset_m.y() + up * tr.cpa_offset_m.z();
    const V3 v = c.velocity_mps + f * tr.rel_velocity_mps.x() + r * tr.rel_velocity_mps.y() +
                 up * tr.rel_velocity_mps.z();
    return p0 + v * (t - tr.cpa_time_s);
  }
  if (tr.kind == "arc") {
    V3 f, r;
    frame_at(0.0, &f, &r);
    const double b = (tr.bearing_deg + tr.bearing_rate_dps * t) * kDeg;
    const double e = tr.elevation_deg * kDeg;
    const V3 dir = (f * std::cos(b) + r * std::sin(b)) * std::cos(e) + up * std::sin(e);
    return CameraAircraftAt(t).position_m + dir * tr.range_m;
  }
  if (tr.kind == "circle") {
    const double dir = tr.clockwise ? -1.0 : 1.0;
    const double alpha = tr.phase_deg * kDeg + dir * tr.speed_mps / tr.radius_m * t;
    return V3(tr.center_m.x() + tr.radius_m * std::cos(alpha),
              tr.center_m.y() + tr.radius_m * std::sin(alpha), tr.altitude_m);
  }
  if (tr.kind == "linear") return tr.position_m + tr.velocity_mps * t;
  // ground
  V3 f, r;
  frame_at(0.0, &f, &r);
  const V3 c0 = CameraAircraftAt(0.0).position_m;
  const V3 g0 = V3(c0.x(), c0.y(), 0) + f * tr.start_m.x() + r * tr.start_m.y();
  const double h = tr.heading_deg * kDeg;
  return g0 + (f * std::cos(h) + r * std::sin(h)) * (tr.speed_mps * t);
}

double SceneRenderer::RangeAt(size_t k, double t_s) const {
  return (ObjectPositionAt(k, t_s) - CameraAircraftAt(t_s).position_m).norm();
}

Eigen::Matrix3d SceneRenderer::ObjectAttitude(size_t k, double t) const {
  const double dt = 0.01;
  const V3 v = (ObjectPositionAt(k, t + dt) - ObjectPositionAt(k, t - dt)) / (2 * dt);
  const double horiz = std::hypot(v.x(), v.y());
  double heading = horiz > 1e-6 ? std::atan2(v.y(), v.x()) : 0.0;
  if (horiz <= 1e-6 && sc_.objects[k].trajectory.kind == "ground")
    heading = CameraAircraftAt(0).heading_rad - sc_.objects[k].trajectory.heading_deg * kDeg;
  const double pitch = std::atan2(v.z(), std::max(horiz, 1e-6));
  double bank = 0;
  const TrajectorySpec& tr = sc_.objects[k].trajectory;
  if (tr.kind == "circle")
    bank =
        (tr.clockwise ? 1.0 : -1.0) * std::atan(tr.speed_mps * tr.speed_mps / (kG * tr.radius_m));
  return WorldFromBody(bank, sc_.objects[k].model == "car" ? 0.0 : pitch, heading);
}

bool SceneRenderer::ProjectObject(size_t k, double t, const CameraPose& pose,
                                  std::vector<std::vector<cv::Point2f>>* pts,
                                  std::vector<double>* depth, ObjectTruth* truth) const {
  const ObjectSpec& o = sc_.objects[k];
  truth->id = o.id;
  truth->cls = o.cls;
  truth->visible = false;
  truth->range_m = RangeAt(k, t);
  truth->time_to_cpa_s = cpa_[k].time_s - t;
  const V3 pos = ObjectPositionAt(k, t);
  const Eigen::Matrix3d rot = ObjectAttitude(k, t);
  const double flap = o.flap_deg * kDeg * std::sin(2 * M_PI * o.flap_hz * t);
  pts->assign(models_[k].size(), {});
  depth->assign(models_[k].size(), 0.0);
  double minx = 1e300, maxx = -1e300, miny = 1e300, maxy = -1e300;
  for (size_t p = 0; p < models_[k].size(); ++p) {
    const Piece& piece = models_[k][p];
    const double ang = piece.flap * flap;
    const double ca = std::cos(ang), sa = std::sin(ang);
    const double root = 0.04 * o.span_m * piece.flap;
    double dsum = 0;
    for (const V3& v0 : piece.verts) {
      V3 v = v0;
      if (piece.flap != 0) {
        const double y = v.y() - root, z = v.z();
        v.y() = root + y * ca - z * sa * piece.flap;
        v.z() = y * sa * piece.flap + z * ca;
      }
      Eigen::Vector2d px;
      double d = 0;
      if (!ProjectPoint(in_, pose, pos + rot * v, &px, &d, kMinDepthM)) return false;
      dsum += d;
      (*pts)[p].emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
      minx = std::min(minx, px.x()), maxx = std::max(maxx, px.x());
      miny = std::min(miny, px.y()), maxy = std::max(maxy, px.y());
    }
    (*depth)[p] = dsum / static_cast<double>(piece.verts.size());
  }
  if (std::max(maxx - minx, maxy - miny) < 1.0) return false;
  // Pixels touched by the silhouette (pixel i covers [i - 0.5, i + 0.5) in centre coordinates).
  const double x0 = std::floor(minx + 0.5), x1 = std::ceil(maxx + 0.5);
  const double y0 = std::floor(miny + 0.5), y1 = std::ceil(maxy + 0.5);
  const double cx0 = std::max(x0, 0.0), cx1 = std::min(x1, double(in_.width_px));
  const double cy0 = std::max(y0, 0.0), cy1 = std::min(y1, double(in_.height_px));
  if (cx1 - cx0 < 1 || cy1 - cy0 < 1) return true;  // drawn (partly) but not in the image
  truth->visible = true;
  truth->x_px = cx0;
  truth->y_px = cy0;
  truth->w_px = cx1 - cx0;
  truth->h_px = cy1 - cy0;
  truth->visibility = (truth->w_px * truth->h_px) / ((x1 - x0) * (y1 - y0));
  return true;
}

double SceneRenderer::GroundContrast(const Eigen::Matrix3d& ray_from_px, double cam_z, double x,
                                     double y) const {
  const V3 d = ray_from_px * V3(x, y, 1.0);
  const double sin_el = d.z() / d.norm();
  if (!(sin_el < -1e-4)) return 0.0;  // the renderer's sky test
  return std::exp(-(cam_z / -sin_el) / sc_.sky.visibility_m);
}

void SceneRenderer::FillGroundTruth(const CameraPose& pose, FrameTruth* ft) const {
  const int w = in_.width_px, h = in_.height_px;
  const Eigen::Matrix3d ray_from_px = pose.world_from_cam * in_.K().inverse();
  const double cam_z = pose.position_m.z();
  // Horizon: pixels whose ray is horizontal, l . (x, y, 1) = 0 with l = row z of ray_from_px.
  const V3 l = ray_from_px.row(2).transpose();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool defined = std::abs(l.y()) > 1e-12 * l.norm();
  ft->horizon_left_y_px = defined ? -l.z() / l.y() : nan;
  ft->horizon_right_y_px = defined ? -(l.x() * (w - 1) + l.z()) / l.y() : nan;
  // Shares of ground and textured ground on a grid of 4 x 4 px cells (their centres).
  const int step = 4;
  long ground = 0, textured = 0, cells = 0;
  for (int y = step / 2; y < h; y += step)
    for (int x = step / 2; x < w; x += step) {
      const double c = GroundContrast(ray_from_px, cam_z, x, y);
      ++cells;
      const V3 d = ray_from_px * V3(x, y, 1.0);
      if (d.z() / d.norm() < -1e-4) ++ground;
      if (c >= kTexturedMinContrast) ++textured;
    }
  ft->ground_fraction = cells ? static_cast<double>(ground) / static_cast<double>(cells) : 0.0;
  ft->textured_fraction = cells ? static_cast<double>(textured) / static_cast<double>(cells) : 0.0;
  ft->textured_top_y_px.assign(kGroundProfileColumns, h);
  for (int k = 0; k < kGroundProfileColumns; ++k) {
    const double x = static_cast<double>(k) * (w - 1) / (kGroundProfileColumns - 1);
    int top = h;
    while (top > 0 && GroundContrast(ray_from_px, cam_z, x, top - 1) >= kTexturedMinContrast) --top;
    ft->textured_top_y_px[static_cast<size_t>(k)] = top;
  }
  for (ObjectTruth& o : ft->objects) {
    o.ground_share = 0;
    if (!o.visible || o.w_px < 1 || o.h_px < 1) continue;
    const int nx = std::min(8, static_cast<int>(o.w_px)),
              ny = std::min(8, static_cast<int>(o.h_px));
    int on = 0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        // Pixel centres spread over the box (pixel i covers [i, i + 1) in MOT coordinates).
        const double px = std::floor(o.x_px + (i + 0.5) * o.w_px / nx);
        const double py = std::floor(o.y_px + (j + 0.5) * o.h_px / ny);
        on += GroundContrast(ray_from_px, cam_z, px, py) >= kTexturedMinContrast ? 1 : 0;
      }
    o.ground_share = static_cast<double>(on) / (nx * ny);
  }
}

FrameTruth SceneRenderer::Truth(int frame) const {
  FrameTruth ft;
  ft.frame = frame;
  ft.time_s = TimeOfFrame(frame);
  ft.curr_from_prev = CurrFromPrev(frame);
  const CameraPose pose = PoseAt(ft.time_s);
  std::vector<std::vector<cv::Point2f>> pts;
  std::vector<double> depth;
  for (size_t k = 0; k < sc_.objects.size(); ++k) {
    ObjectTruth ot;
    ProjectObject(k, ft.time_s, pose, &pts, &depth, &ot);
    ft.objects.push_back(ot);
  }
  FillGroundTruth(pose, &ft);
  return ft;
}

bool SceneRenderer::ShadeGrid(const CameraPose& pose, const Eigen::Matrix3d& tex_from_img) {
  const int s = grid_step_, gw = grid_atm_.cols, gh = grid_atm_.rows;
  const double lmax = static_cast<int>(levels_.size()) - 1;
  const Eigen::Matrix3d ray_from_px = pose.world_from_cam * in_.K().inverse();
  const double cam_z = pose.position_m.z();
  const V3 hor = sc_.sky.horizon_rgb, zen = sc_.sky.zenith_rgb;
  const V3 cloud_col(235, 236, 240);
  const double vis = sc_.sky.visibility_m;
  bool any_ground = false;
  // Coarse grid: haze, sky colour and texture level at the centres of s x s cells.
  for (int gy = 0; gy < gh; ++gy) {
    cv::Vec4f* atm = grid_atm_.ptr<cv::Vec4f>(gy);
    float* lod = grid_lod_.ptr<float>(gy);
    for (int gx = 0; gx < gw; ++gx) {
      const double px = (gx + 0.5) * s - 0.5, py = (gy + 0.5) * s - 0.5;
      const V3 d = ray_from_px * V3(px, py, 1.0);
      const double dn = d.norm();
      const double sin_el = d.z() / dn;
      double haze = 1.0;
      V3 col;
      float level = static_cast<float>(lmax);
      if (sin_el < -1e-4) {
        const double dist = cam_z / -sin_el;
        haze = 1.0 - std::exp(-dist / vis);
        col = hor;
        // Texture footprint: the larger column of the Jacobian of tex_from_img.
        const V3 q = tex_from_img * V3(px, py, 1.0);
        const double iw = 1.0 / q.z(), u = q.x() * iw, v = q.y() * iw;
        const double dux = (tex_from_img(0, 0) - u * tex_from_img(2, 0)) * iw;
        const double dvx = (tex_from_img(1, 0) - v * tex_from_img(2, 0)) * iw;
        const double duy = (tex_from_img(0, 1) - u * tex_from_img(2, 1)) * iw;
        const double dvy = (tex_from_img(1, 1) - v * tex_from_img(2, 1)) * iw;
        const double fp = std::max(std::hypot(dux, dvx), std::hypot(duy, dvy));
        level = static_cast<float>(std::clamp(std::log2(std::max(fp, 1e-9)) - 0.3, 0.0, lmax));
        if (haze < 0.999) any_ground = true;
      } else {
        const double el = std::max(sin_el, 0.0);
        col = hor + (zen - hor) * (1.0 - std::exp(-el / 0.3));
        if (!cloud_.empty() && sin_el > 1e-3) {
          const double lam = (sc_.sky.cloud_altitude_m - cam_z) / d.z();
          if (lam > 0) {
            const V3 c = pose.position_m + d * lam;
            const double cu = c.x() / cloud_m_per_px_, cv_ = c.y() / cloud_m_per_px_;
            const int n = cloud_.cols;
            const int iu = static_cast<int>(std::floor(cu)), iv = static_cast<int>(std::floor(cv_));
            const double fu = cu - iu, fv = cv_ - iv;
            auto at = [&](int a, int b) {
              return cloud_.at<float>(((b % n) + n) % n, ((a % n) + n) % n);
            };
            const double dens = (at(iu, iv) * (1 - fu) + at(iu + 1, iv) * fu) * (1 - fv) +
                                (at(iu, iv + 1) * (1 - fu) + at(iu + 1, iv + 1) * fu) * fv;
            const double thr = 1.0 - 0.7 * sc_.sky.clouds;
            double cov = std::clamp((dens - thr) / 0.25, 0.0, 1.0);
            cov *= std::exp(-lam * dn / (3 * vis));
            col = col * (1 - cov) + cloud_col * cov;
          }
        }
      }
      atm[gx] = cv::Vec4f(static_cast<float>(haze * col.z()), static_cast<float>(haze * col.y()),
                          static_cast<float>(haze * col.x()), static_cast<float>(1.0 - haze));
      lod[gx] = level;
    }
  }
  return any_ground;
}

void SceneRenderer::ComposeGroundBand(int by, const Eigen::Matrix3d& tex_from_img,
                                      std::vector<int>* xmin, std::vector<int>* xmax,
                                      cv::Mat* out) {
  const int w = in_.width_px, s = grid_step_, gw = grid_atm_.cols, gh = grid_atm_.rows;
  const int nlev = static_cast<int>(levels_.size());
  const int r0 = by * s, ga = std::max(by - 1, 0), gb = std::min(by + 1, gh - 1);
  std::fill(xmin->begin(), xmin->end(), gw);
  std::fill(xmax->begin(), xmax->end(), -1);
  int ux0 = gw, ux1 = -1;
  for (int gx = 0; gx < gw; ++gx) {
    float lo = 1e9f, hi = -1e9f, bmax = 0.f;
    for (int gy = ga; gy <= gb; ++gy)
      for (int cx = std::max(gx - 1, 0); cx <= std::min(gx + 1, gw - 1); ++cx) {
        const float l = grid_lod_.at<float>(gy, cx);
        lo = std::min(lo, l), hi = std::max(hi, l);
        bmax = std::max(bmax, grid_atm_.at<cv::Vec4f>(gy, cx)[3]);
      }
    if (bmax <= 0.f) continue;
    ux0 = std::min(ux0, gx), ux1 = std::max(ux1, gx);
    for (int k = std::max(0, static_cast<int>(std::floor(lo)));
         k <= std::min(nlev - 1, static_cast<int>(std::ceil(hi))); ++k)
      (*xmin)[k] = std::min((*xmin)[k], gx), (*xmax)[k] = std::max((*xmax)[k], gx);
  }
  const int px0 = ux1 >= 0 ? ux0 * s : w, px1 = ux1 >= 0 ? (ux1 + 1) * s : w;
  if (ux1 >= 0) acc_(cv::Rect(px0, r0, px1 - px0, s)).setTo(cv::Scalar::all(0));
  for (int k = 0; k < nlev; ++k) {
    if ((*xmax)[k] < 0) continue;
    const cv::Rect r((*xmin)[k] * s, r0, ((*xmax)[k] + 1 - (*xmin)[k]) * s, s);
    Eigen::Matrix3d sk = Eigen::Matrix3d::Identity();
    sk(0, 0) = sk(1, 1) = std::ldexp(1.0, -k);
    Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
    shift(0, 2) = r.x;
    shift(1, 2) = r.y;
    WarpLevel(k, sk * tex_from_img * shift, 0, r.width, warp_tmp_(r));
    const float fk = static_cast<float>(k);
    for (int y = r.y; y < r.y + r.height; ++y) {
      const cv::Vec3b* src = warp_tmp_.ptr<cv::Vec3b>(y);
      const float* lod = lod_.ptr<float>(y);
      cv::Vec3f* acc = acc_.ptr<cv::Vec3f>(y);
      for (int x = r.x; x < r.x + r.width; ++x) {
        const float wgt = 1.f - std::abs(lod[x] - fk);
        if (wgt <= 0.f) continue;
        acc[x][0] += wgt * src[x][0];
        acc[x][1] += wgt * src[x][1];
        acc[x][2] += wgt * src[x][2];
      }
    }
  }
  for (int y = r0; y < r0 + s; ++y) {
    const cv::Vec4f* atm = atm_.ptr<cv::Vec4f>(y);
    cv::Vec3b* o = out->ptr<cv::Vec3b>(y);
    const cv::Vec3f* acc = acc_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < w; ++x) {
      const bool g = x >= px0 && x < px1;
      const float b = atm[x][3];
      o[x] = g ? cv::Vec3b(cv::saturate_cast<uint8_t>(acc[x][0] * b + atm[x][0]),
                           cv::saturate_cast<uint8_t>(acc[x][1] * b + atm[x][1]),
                           cv::saturate_cast<uint8_t>(acc[x][2] * b + atm[x][2]))
               : cv::Vec3b(cv::saturate_cast<uint8_t>(atm[x][0]),
                           cv::saturate_cast<uint8_t>(atm[x][1]),
                           cv::saturate_cast<uint8_t>(atm[x][2]));
    }
  }
}

void SceneRenderer::WarpLevel(int k, const Eigen::Matrix3d& tex_from_rect, int x0, int width,
                              cv::Mat dst) {
  const cv::Mat& level = levels_[k];
  const double lw = level.cols, lh = level.rows;
  const int h = dst.rows;
  Eigen::Matrix3d m = tex_from_rect;
  m.col(2) += m.col(0) * x0;  // piece-local pixel -> texture pixel
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  int positive = 0;
  bool finite = true;
  for (const double cx : {0.0, width - 1.0})
    for (const double cy : {0.0, h - 1.0}) {
      const V3 q = m * V3(cx, cy, 1.0);
      positive += q.z() > 1e-12;
      finite = finite && std::abs(q.z()) > 1e-12;
      const double u = q.x() / q.z(), v = q.y() / q.z();
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
  // With W of one sign over the piece its image is the convex hull of the corners' images.
  finite = finite && (positive == 0 || positive == 4) && std::isfinite(u0 + u1 + v0 + v1);
  const double half = 2 + 0.5 * std::max(u1 - u0, v1 - v0);
  cv::Mat piece = dst.colRange(x0, x0 + width);
  if (finite && half <= kTexturePadPx) {
    Eigen::Matrix3d wrap = Eigen::Matrix3d::Identity();
    wrap(0, 2) = kTexturePadPx - lw * std::floor(0.5 * (u0 + u1) / lw);
    wrap(1, 2) = kTexturePadPx - lh * std::floor(0.5 * (v0 + v1) / lh);
    cv::warpPerspective(padded_[k], piece, ToCv(wrap * m), piece.size(),
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_WRAP);
    return;
  }
  if (finite && width >= 32) {  // footprint too wide for the border: halve the piece
    WarpLevel(k, tex_from_rect, x0, width / 2, dst);
    WarpLevel(k, tex_from_rect, x0 + width / 2, width - width / 2, dst);
    return;
  }
  // Near the horizon: wrap every sample (move the centre into the tile first).
  const V3 c = m * V3(0.5 * width, 0.5 * h, 1.0);
  if (std::abs(c.z()) > 1e-12) {
    Eigen::Matrix3d wrap = Eigen::Matrix3d::Identity();
    wrap(0, 2) = -lw * std::floor(c.x() / c.z() / lw);
    wrap(1, 2) = -lh * std::floor(c.y() / c.z() / lh);
    if (std::isfinite(wrap(0, 2)) && std::isfinite(wrap(1, 2))) m = wrap * m;
  }
  cv::warpPerspective(level, piece, ToCv(m), piece.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_WRAP);
}

void SceneRenderer::RenderBackground(const CameraPose& pose, cv::Mat* out) {
  const int w = in_.width_px, h = in_.height_px, s = grid_step_;
  const int gw = w / s, gh = h / s;
  const int nlev = static_cast<int>(levels_.size());
  grid_atm_.create(gh, gw, CV_32FC4);
  grid_lod_.create(gh, gw, CV_32F);

  const Eigen::Matrix3d img_from_tex = ImageFromGround(in_, pose) * tex_from_ground_.inverse();
  const Eigen::Matrix3d tex_from_img = img_from_tex.inverse();
  const bool any_ground = ShadeGrid(pose, tex_from_img);
  cv::resize(grid_atm_, atm_, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  out->create(h, w, CV_8UC3);

  if (any_ground) {
    cv::resize(grid_lod_, lod_, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
    acc_.create(h, w, CV_32FC3);
    warp_tmp_.create(h, w, CV_8UC3);
    std::vector<int> xmin(nlev), xmax(nlev);
    for (int by = 0; by < gh; ++by) ComposeGroundBand(by, tex_from_img, &xmin, &xmax, out);
  } else {
    for (int y = 0; y < h; ++y) {
      const cv::Vec4f* atm = atm_.ptr<cv::Vec4f>(y);
      cv::Vec3b* o = out->ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x)
        o[x] =
            cv::Vec3b(cv::saturate_cast<uint8_t>(atm[x][0]), cv::saturate_cast<uint8_t>(atm[x][1]),
                      cv::saturate_cast<uint8_t>(atm[x][2]));
    }
  }
}

void SceneRenderer::DrawObjects(double t, const CameraPose& pose, cv::Mat* out,
                                std::vector<double>* contrast_gl) {
  contrast_gl->assign(sc_.objects.size(), std::numeric_limits<double>::quiet_NaN());
  struct Item {
    double depth;
    size_t obj, piece;
  };
  std::vector<std::vector<std::vector<cv::Point2f>>> all(sc_.objects.size());
  std::vector<Item> items;
  std::vector<double> depth;
  for (size_t k = 0; k < sc_.objects.size(); ++k) {
    ObjectTruth ot;
    if (!ProjectObject(k, t, pose, &all[k], &depth, &ot)) {
      all[k].clear();
      continue;
    }
    for (size_t p = 0; p < depth.size(); ++p) items.push_back({depth[p], k, p});
  }
  std::sort(items.begin(), items.end(),
            [](const Item& a, const Item& b) { return a.depth > b.depth; });
  if (!items.empty()) out->copyTo(background_);
  std::vector<cv::Point2f> hull;
  std::vector<cv::Point> fixed;
  for (const Item& it : items) {
    const ObjectSpec& o = sc_.objects[it.obj];
    const V3 pos = ObjectPositionAt(it.obj, t);
    // Underside in shade when seen from below; haze with distance.
    const Eigen::Matrix3d rot = ObjectAttitude(it.obj, t);
    const V3 view_body = rot.transpose() * (pose.position_m - pos);
    const double under =
        o.model == "car" ? 1.0 : (view_body.z() < 0 ? o.shade_below : o.shade_above);
    const double range = (pos - pose.position_m).norm();
    const double haze = 1.0 - std::exp(-range / sc_.sky.visibility_m);
    const double shade = models_[it.obj][it.piece].shade * under;
    const V3 c = o.color_rgb * shade * (1 - haze) + sc_.sky.horizon_rgb * haze;
    FillPiece(all[it.obj][it.piece], cv::Scalar(c.z(), c.y(), c.x()), out, &hull, &fixed);
  }
  // Contrast: each object's pixels (covered at least half, drawn as the frame draws them)
  // against the background saved before the first object was drawn.
  silhouette_.create(out->size(), CV_8U);
  const cv::Rect image(0, 0, out->cols, out->rows);
  for (size_t k = 0; k < all.size(); ++k) {
    if (all[k].empty()) continue;
    cv::Rect roi;
    for (const auto& piece : all[k]) roi |= cv::boundingRect(piece);
    roi = cv::Rect(roi.x - 1, roi.y - 1, roi.width + 2, roi.height + 2) & image;
    if (roi.empty()) continue;
    silhouette_(roi).setTo(0);
    for (const auto& piece : all[k]) FillPiece(piece, cv::Scalar(255), &silhouette_, &hull, &fixed);
    double sum = 0;
    long n = 0;
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      const uint8_t* m = silhouette_.ptr<uint8_t>(y);
      const cv::Vec3b* a = out->ptr<cv::Vec3b>(y);
      const cv::Vec3b* b = background_.ptr<cv::Vec3b>(y);
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        if (m[x] < 128) continue;
        sum += std::abs(Luma(a[x]) - Luma(b[x]));
        ++n;
      }
    }
    if (n > 0) (*contrast_gl)[k] = sum / static_cast<double>(n);
  }
}

void SceneRenderer::MotionBlur(double t, cv::Mat* out) {
  const int n = sc_.imaging.blur_samples;
  const double span = sc_.imaging.blur_exposure / sc_.fps;
  if (n < 2 || span <= 0) return;
  std::vector<Eigen::Matrix3d> hs;
  double max_disp = 0;
  const double w = in_.width_px - 1, h = in_.height_px - 1;
  const Eigen::Vector2d corners[4] = {{0, 0}, {w, 0}, {0, h}, {w, h}};
  for (int j = 0; j < n; ++j) {
    const double tj = t + span * (static_cast<double>(j) / (n - 1) - 0.5);
    // Pixel at time tj -> pixel at t (for the inverse map of the warp).
    const Eigen::Matrix3d hj =
        NormalizeHomography(ImageFromGroundAt(t) * ImageFromGroundAt(tj).inverse());
    for (const auto& c : corners)
      max_disp = std::max(max_disp, (ApplyHomography(hj, c) - c).norm());
    hs.push_back(hj);
  }
  if (max_disp < 0.3) return;
  out->copyTo(blur_src_);
  blur_acc_.create(out->size(), CV_16UC3);
  bool first = true;
  for (size_t j = 0; j < hs.size(); ++j) {
    if (2 * j + 1 == hs.size()) {  // the middle sample (odd counts) is the frame itself
      Accumulate(blur_src_, first, &blur_acc_);
      first = false;
      continue;
    }
    cv::warpPerspective(blur_src_, *out, ToCv(hs[j]), out->size(),
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    Accumulate(*out, first, &blur_acc_);
    first = false;
  }
  blur_acc_.convertTo(*out, CV_8U, 1.0 / n);
}

void SceneRenderer::Expose(int frame, double t, cv::Mat* out) {
  const ExposureSpec& e = sc_.exposure;
  double gain = e.gain * (1 + e.drift_per_s * t) *
                (1 + e.flicker_amp * std::sin(2 * M_PI * e.flicker_hz * t));
  double offset = e.offset;
  const uint64_t hsh = Mix(sc_.seed * 1000003ull + static_cast<uint64_t>(frame));
  if (e.random_amp > 0)
    gain *= 1 + e.random_amp * (2.0 * static_cast<double>(hsh >> 11) / 9007199254740992.0 - 1);
  for (const ExposureStep& st : e.steps)
    if (t >= st.time_s) gain *= st.gain, offset += st.offset;
  if (std::abs(gain - 1) > 1e-9 || std::abs(offset) > 1e-9) out->convertTo(*out, -1, gain, offset);
  if (!noise_bank_.empty()) {
    const uint64_t h2 = Mix(hsh);
    const cv::Rect r(static_cast<int>(h2 % 128), static_cast<int>((h2 >> 20) % 128), out->cols,
                     out->rows);
    AddNoise(noise_bank_(r), out);
  }
}

void SceneRenderer::Render(int frame, cv::Mat* out_bgr, FrameTruth* truth) {
  const double t = TimeOfFrame(frame);
  const CameraPose pose = PoseAt(t);
  const double t0 = ThreadCpuS();
  RenderBackground(pose, out_bgr);
  const double t1 = ThreadCpuS();
  std::vector<double> contrast_gl;
  DrawObjects(t, pose, out_bgr, &contrast_gl);
  const double t2 = ThreadCpuS();
  MotionBlur(t, out_bgr);
  const double t3 = ThreadCpuS();
  Expose(frame, t, out_bgr);
  const double t4 = ThreadCpuS();
  timings_.background_s += t1 - t0;
  timings_.objects_s += t2 - t1;
  timings_.blur_s += t3 - t2;
  timings_.expose_s += t4 - t3;
  if (!truth) return;
  *truth = Truth(frame);
  for (size_t k = 0; k < truth->objects.size() && k < contrast_gl.size(); ++k)
    if (truth->objects[k].visible) truth->objects[k].contrast_gl = contrast_gl[k];
}

}  // namespace aw::synth
