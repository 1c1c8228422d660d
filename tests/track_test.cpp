// Tracker: the paper's formulas, the Kalman filter, the assignment solver, the lifecycle,
// camera-motion compensation and the warning decisions on synthetic detection sequences.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "core/homography/camera_rotation.hpp"
#include "core/run/track_run.hpp"
#include "core/track/assignment.hpp"
#include "core/track/hypothesis.hpp"
#include "core/track/kalman_box.hpp"
#include "core/track/tracker.hpp"

namespace aw {
namespace {

Detection Det(double cx, double cy, double w, double h) {
  Detection d;
  d.bbox_px = cv::Rect2d(cx - w / 2, cy - h / 2, w, h);
  d.area_px = w * h;
  d.centroid_px = {cx, cy};
  d.mean_diff = 40;
  return d;
}

// Params of the paper's method as written.
Params PaperParams() {
  Params p;
  p.track.association = AssociationMode::kNearest;
  p.track.camera_compensation = false;
  p.track.lifecycle = false;
  p.track.reset_on_no_growth = true;
  p.kalman.eq10_size_velocity = true;
  p.kalman.meas_rel_size = 0.0;
  p.warning.decision = WarningDecision::kPaper;
  p.warning.probability_threshold = 0.75;
  p.track.group_margin_rel = 0;
  p.track.min_area_growth = 1.0;
  p.track.ghost_radius_rel = 0;
  p.baseline.frames = 1;
  p.track.rebirth_frames = 0;
  p.track.coast_gate_px_per_frame = 0;
  p.hypothesis.gap_per_frame = false;
  return p;
}

TEST(Hypothesis, Eq7NormalisationsAndWeights) {
  HypothesisParams p;  // gaussian s = 10 px; logistic mid 0.01, scale 0.02; w = 0.5 / 0.5
  // p_p = exp(-0.5 (5/10)^2) = 0.8824969
  EXPECT_NEAR(NormalizeDistance(5.0, p), 0.8824969, 1e-6);
  // p_Δa = 1 / (1 + exp(-(0.05 - 0.01)/0.02)) = 1 / (1 + e^-2) = 0.8807971
  EXPECT_NEAR(NormalizeAreaChange(0.05, p), 0.8807971, 1e-6);
  // p_con = 0.5 * 0.8807971 + 0.5 * 0.8824969 = 0.881647
  EXPECT_NEAR(ConnectionProbability(0.8807971, 0.8824969, p), 0.881647, 1e-6);
  p.w_area = 0.3;
  p.w_dist = 0.7;
  EXPECT_NEAR(ConnectionProbability(0.2, 0.9, p), 0.3 * 0.2 + 0.7 * 0.9, 1e-12);
  p.distance_shape = DistanceShape::kExponential;
  EXPECT_NEAR(NormalizeDistance(5.0, p), std::exp(-0.5), 1e-12);
  p.distance_shape = DistanceShape::kLinear;
  EXPECT_NEAR(NormalizeDistance(5.0, p), 0.5, 1e-12);
  EXPECT_NEAR(NormalizeDistance(50.0, p), p.min_probability, 1e-12);  // floored
  p.area_shape = AreaShape::kLinear;  // 0.5 + (0.03 - 0.01) / 0.04 = 1.0
  EXPECT_NEAR(NormalizeAreaChange(0.03, p), 1.0, 1e-12);
  EXPECT_NEAR(NormalizeAreaChange(0.0, p), 0.25, 1e-12);
}

TEST(Hypothesis, Eq8AndSigmoid) {
  HypothesisParams p;
  p.reference_probability = 1.0;  // literal eq. 8
  // l = 0.2 + ((log 0.8 + log 1) + (log 0.6 + log 0.5)) / 2
  const double l = UpdateLogLikelihood(0.2, {{0.8, 1.0}, {0.6, 0.5}}, p);
  EXPECT_NEAR(l, 0.2 + (std::log(0.8) + std::log(0.6) + std::log(0.5)) / 2.0, 1e-12);
  EXPECT_NEAR(l, -0.513558, 1e-5);
  p.reference_probability = 0.5;  // each log term relative to 0.5: adds 2 log 2 per object
  EXPECT_NEAR(UpdateLogLikelihood(0.2, {{0.8, 1.0}, {0.6, 0.5}}, p), l + 2.0 * std::log(2.0),
              1e-12);
  // First detection: p_con = p_ref, p_obj = 0.5 -> l = 0 -> probability 0.5.
  EXPECT_NEAR(UpdateLogLikelihood(0.0, {{0.5, 0.5}}, p), 0.0, 1e-12);
  p.sigmoid_scale = 1.0;
  EXPECT_NEAR(ApproachProbability(0.0, p), 0.5, 1e-12);
  EXPECT_NEAR(ApproachProbability(std::log(3.0), p), 0.75, 1e-12);  // 1/(1+1/3)
  p.sigmoid_scale = 2.0;
  EXPECT_NEAR(ApproachProbability(2.0, p), 1.0 / (1.0 + std::exp(-1.0)), 1e-12);
  p.max_abs_log_likelihood = 1.0;
  EXPECT_NEAR(UpdateLogLikelihood(0.9, {{1.0, 1.0}}, p), 1.0, 1e-12);  // clamped
}

TEST(Kalman, ConvergesOnConstantVelocityBox) {
  // Truth: centre (100 + 3k, 200 - 1.5k), size (20 + 0.2k, 12 + 0.1k); detections with 1 px
  // Gaussian noise on every coordinate. After 60 frames the estimate must be within 1 px in
  // position and size and 0.25 px/frame in velocity.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  KalmanParams kp;
  kp.meas_pos_px = 1.0;
  kp.meas_size_px = 1.0;
  kp.meas_rel_size = 0.0;  // the filter's R is the true 1 px noise
  kp.accel_pos_px = 0.05;
  kp.accel_size_px = 0.05;
  auto truth = [](int k) {
    return BoxMeas(100 + 3.0 * k, 200 - 1.5 * k, 20 + 0.2 * k, 12 + 0.1 * k);
  };
  auto meas = [&](int k) {
    BoxMeas z = truth(k);
    for (int i = 0; i < 4; ++i) z(i) += noise(rng);
    return z;
  };
  BoxMeas z0 = meas(0);
  KalmanBox kf(z0, kp);
  kf.Predict(kp);
  kf.InitVelocity(z0, meas(1), kp);
  for (int k = 2; k <= 60; ++k) {
    kf.Predict(kp);
    kf.Update(meas(k), kp);
  }
  const BoxState& s = kf.state();
  const BoxMeas t = truth(60);
  EXPECT_NEAR(s(0), t(0), 1.0);
  EXPECT_NEAR(s(2), t(1), 1.0);
  EXPECT_NEAR(s(4), t(2), 1.0);
  EXPECT_NEAR(s(6), t(3), 1.0);
  EXPECT_NEAR(s(1), 3.0, 0.25);
  EXPECT_NEAR(s(3), -1.5, 0.25);
  EXPECT_NEAR(s(5), 0.2, 0.25);
  EXPECT_NEAR(s(7), 0.1, 0.25);
}

TEST(Kalman, HomographyCarriesCentreAndScalesSize) {
  KalmanParams kp;
  KalmanBox kf(BoxMeas(50, 60, 10, 8), kp);
  cv::Matx33d h(2, 0, 5, 0, 2, -3, 0, 0, 1);  // zoom x2 and shift
  kf.ApplyHomography(h);
  EXPECT_NEAR(kf.state()(0), 105, 1e-9);
  EXPECT_NEAR(kf.state()(2), 117, 1e-9);
  EXPECT_NEAR(kf.state()(4), 20, 1e-6);
  EXPECT_NEAR(kf.state()(6), 16, 1e-6);
}

// Brute force over all injective partial assignments: max allowed pairs, then min cost.
void BruteForce(const CostMatrix& m, int row, std::vector<char>* used, int pairs, double cost,
                int* best_pairs, double* best_cost) {
  if (row == m.rows) {
    if (pairs > *best_pairs || (pairs == *best_pairs && cost < *best_cost - 1e-12)) {
      *best_pairs = pairs;
      *best_cost = cost;
    }
    return;
  }
  BruteForce(m, row + 1, used, pairs, cost, best_pairs, best_cost);
  for (int c = 0; c < m.cols; ++c) {
    if ((*used)[static_cast<size_t>(c)] || m.at(row, c) >= kForbiddenCost) continue;
    (*used)[static_cast<size_t>(c)] = 1;
    BruteForce(m, row + 1, used, pairs + 1, cost + m.at(row, c), best_pairs, best_cost);
    (*used)[static_cast<size_t>(c)] = 0;
  }
}

TEST(Assignment, EqualsBruteForceOnRandomMatrices) {
  std::mt19937 rng(123);
  std::uniform_int_distribution<int> size(1, 6);
  std::uniform_real_distribution<double> val(0.0, 10.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 400; ++trial) {
    CostMatrix m;
    m.rows = size(rng);
    m.cols = size(rng);
    const double forbid_rate = trial % 3 == 0 ? 0.0 : 0.35;
    for (int i = 0; i < m.rows * m.cols; ++i)
      m.cost.push_back(u(rng) < forbid_rate ? kForbiddenCost : std::round(val(rng) * 4) / 4);
    const std::vector<int> sol = SolveAssignment(m);
    ASSERT_EQ(sol.size(), static_cast<size_t>(m.rows));
    std::set<int> cols;
    int pairs = 0;
    double cost = 0;
    for (int r = 0; r < m.rows; ++r) {
      if (sol[static_cast<size_t>(r)] < 0) continue;
      const int c = sol[static_cast<size_t>(r)];
      ASSERT_LT(c, m.cols);
      ASSERT_TRUE(cols.insert(c).second) << "column used twice";
      ASSERT_LT(m.at(r, c), kForbiddenCost) << "forbidden pair returned";
      ++pairs;
      cost += m.at(r, c);
    }
    std::vector<char> used(static_cast<size_t>(m.cols), 0);
    int best_pairs = -1;
    double best_cost = 1e300;
    BruteForce(m, 0, &used, 0, 0.0, &best_pairs, &best_cost);
    EXPECT_EQ(pairs, best_pairs) << "trial " << trial;
    EXPECT_NEAR(cost, best_cost, 1e-9) << "trial " << trial;
  }
}

// Feeds one frame; returns the output.
TrackFrame Feed(Tracker* tr, int k, const std::vector<Detection>& d,
                const cv::Matx33d& h = cv::Matx33d::eye(), bool ok = true, double fps = 30,
                cv::Size frame_size_px = {}) {
  TrackerInput in;
  in.frame_index = k;
  in.time_s = k / fps;
  in.detections = &d;
  in.curr_from_prev = h;
  in.homography_ok = ok;
  in.frame_size_px = frame_size_px;
  return tr->Step(in);
}

const TrackReport* WithDetection(const TrackFrame& f) {
  for (const TrackReport& r : f.tracks)
    if (r.has_detection) return &r;
  return nullptr;
}

TEST(Tracker, OneMissedDetectionCoastsAndRecoversTheSameId) {
  Tracker tr{Params{}};
  int id = -1;
  for (int k = 0; k < 30; ++k) {
    std::vector<Detection> d;
    if (k != 15) d.push_back(Det(100 + 2.0 * k, 80 + 1.0 * k, 12, 8));
    const TrackFrame f = Feed(&tr, k, d);
    if (k == 15) {
      ASSERT_EQ(f.tracks.size(), 1u);
      EXPECT_EQ(f.tracks[0].state, TrackState::kCoasting);
      EXPECT_EQ(f.tracks[0].id, id);
      EXPECT_FALSE(f.tracks[0].has_detection);
      EXPECT_TRUE(f.tracks[0].has_prev_box);
      continue;
    }
    const TrackReport* r = WithDetection(f);
    ASSERT_NE(r, nullptr);
    if (k == 0) id = r->id;
    EXPECT_EQ(r->id, id) << "frame " << k;
    if (k >= 3) {
      EXPECT_EQ(r->state, TrackState::kConfirmed);
    }
  }
  // Without the lifecycle (paper, assumption 1) and without re-birth the miss ends the track.
  Params p;
  p.track.lifecycle = false;
  p.track.rebirth_frames = 0;
  Tracker paper(p);
  std::set<int> ids;
  for (int k = 0; k < 30; ++k) {
    std::vector<Detection> d;
    if (k != 15) d.push_back(Det(100 + 2.0 * k, 80 + 1.0 * k, 12, 8));
    const TrackFrame f = Feed(&paper, k, d);
    if (const TrackReport* r = WithDetection(f)) ids.insert(r->id);
  }
  EXPECT_EQ(ids.size(), 2u);
}

// A large blob (120 x 30 px) moving 3 px/frame whose detected box is alternately the whole
// object and a fragment of it: centre jumps of 15-25 px and width jumps of 40 px.
std::set<int> IdsOfJitteryLargeBlob(double meas_rel_size) {
  Params p;
  p.kalman.meas_rel_size = meas_rel_size;
  Tracker tr(p);
  std::set<int> ids;
  for (int k = 0; k < 40; ++k) {
    const double cx = 200 + 3.0 * k;
    const std::vector<Detection> d = {k % 2 == 0 ? Det(cx, 150, 120, 30)
                                                 : Det(cx + (k % 4 == 1 ? 20 : -20), 150, 80, 26)};
    const TrackFrame f = Feed(&tr, k, d);
    if (const TrackReport* r = WithDetection(f)) ids.insert(r->id);
  }
  return ids;
}

TEST(Tracker, SizeRelativeMeasurementNoiseKeepsAFragmentingLargeBlob) {
  EXPECT_EQ(IdsOfJitteryLargeBlob(0.15).size(), 1u);
  EXPECT_GT(IdsOfJitteryLargeBlob(0.0).size(), 3u);  // fixed 2 px stds: gated out, re-born
}

TEST(Kalman, SizeRelativeNoiseScalesTheGate) {
  KalmanParams fixed_p, rel_p;
  fixed_p.meas_rel_size = 0.0;
  rel_p.meas_rel_size = 0.15;
  const KalmanBox fixed(BoxMeas(100, 100, 120, 30), fixed_p);
  const KalmanBox rel(BoxMeas(100, 100, 120, 30), rel_p);
  // Innovation variance of the centre = prior position variance + measurement variance, each
  // max(meas_pos_px = 2, 0.15 x side)^2: 4 + 4 fixed; 18^2 + 18^2 along x, 4.5^2 + 4.5^2 along y.
  EXPECT_NEAR(fixed.CentreInnovationCov(fixed_p)(0, 0), 8.0, 1e-9);
  EXPECT_NEAR(rel.CentreInnovationCov(rel_p)(0, 0), 648.0, 1e-9);
  EXPECT_NEAR(rel.CentreInnovationCov(rel_p)(1, 1), 40.5, 1e-9);
  // A candidate detection larger than the prediction (200 px wide) brings its own noise.
  EXPECT_NEAR(rel.CentreInnovationCov(rel_p, 200, 10)(0, 0), 324.0 + 900.0, 1e-9);
  EXPECT_NEAR(rel.CentreInnovationCov(rel_p, 200, 10)(1, 1), 40.5, 1e-9);
}

// A static object while the camera suddenly starts panning 55 px/frame (the image content moves
// left by 55 px per frame; curr_from_prev is that translation).
std::set<int> IdsThroughPan(bool compensation) {
  Params p;
  p.track.camera_compensation = compensation;
  Tracker tr(p);
  std::set<int> ids;
  double x = 600;
  for (int k = 0; k < 20; ++k) {
    const double pan = k >= 8 ? 55.0 : 0.0;
    x -= pan;
    const cv::Matx33d h(1, 0, -pan, 0, 1, 0, 0, 0, 1);
    const TrackFrame f = Feed(&tr, k, {Det(x, 200, 14, 10)}, h, true);
    const TrackReport* r = WithDetection(f);
    if (r) ids.insert(r->id);
  }
  return ids;
}

TEST(Tracker, CameraCompensationKeepsIdThroughLargePan) {
  EXPECT_EQ(IdsThroughPan(true).size(), 1u);
  EXPECT_GT(IdsThroughPan(false).size(), 1u);
}

TEST(Tracker, HungarianResolvesCrossingPairThatGreedyWouldSwap) {
  // Two objects passing close to each other on parallel lines 6 px apart, one faster; the
  // Kalman-gated assignment keeps both ids on their own objects.
  Tracker tr{Params{}};
  std::map<int, std::set<int>> ids_per_object;
  for (int k = 0; k < 30; ++k) {
    std::vector<Detection> d = {Det(100 + 4.0 * k, 100, 10, 10), Det(220 - 4.0 * k, 106, 10, 10)};
    const TrackFrame f = Feed(&tr, k, d);
    for (const TrackReport& r : f.tracks)
      if (r.has_detection) ids_per_object[r.detection_index].insert(r.id);
  }
  EXPECT_EQ(ids_per_object[0].size(), 1u);
  EXPECT_EQ(ids_per_object[1].size(), 1u);
}

// An object at range R(t) = r0 - v t with size f L / R and 3 % noise, on a constant bearing.
std::vector<Detection> ApproachDet(int k, double fps, double r0, double v, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 0.03);
  const double range = r0 - v * k / fps;
  const double s = 800.0 * 8.0 / range * (1 + n(*rng));
  return {Det(400, 300, s, s * 0.4)};
}

// The first frame a tracker with P warns on the ApproachDet approach (400 m at 30 m/s, collision
// at 13.3 s, 30 fps), or -1 within 12 s; RNG draws the size noise and keeps its state.
// drift_px: the object's line of sight drifts this far along x each frame (px); at_warning: the
// frame's reports when it warns; frame_size_px: TrackerInput::frame_size_px.
int FirstWarningFrameOnApproach(const Params& p, std::mt19937* rng, double drift_px = 0.0,
                                std::vector<TrackReport>* at_warning = nullptr,
                                cv::Size frame_size_px = {}) {
  Tracker tr(p);
  for (int k = 0; k < 360; ++k) {
    std::vector<Detection> d = ApproachDet(k, 30, 400, 30, rng);
    d[0].centroid_px.x += drift_px * k;
    d[0].bbox_px.x += drift_px * k;
    const TrackFrame f = Feed(&tr, k, d, cv::Matx33d::eye(), true, 30, frame_size_px);
    if (!f.new_warning_ids.empty()) {
      if (at_warning) *at_warning = f.tracks;
      return k;
    }
  }
  return -1;
}

// warning.decision = collision on ApproachDet's approach (8 m object, 400 m at 30 m/s,
// collision at 13.3 s) seen by an 800 x 600 camera with f = 800 px (hfov 2 atan(1/2)) that yaws
// at yaw_rad_s: the object's bearing is fixed in the world, so its box moves across the image
// only by the turn (fed to the tracker as K R K^-1). The first warning frame, or -1.
// at_warning (when not null): the warned track's report in that frame; reports (when not null):
// every report of every frame until then.
int FirstCollisionWarningOnTurningApproach(const Params& p, double yaw_rad_s, unsigned seed,
                                           TrackReport* at_warning = nullptr,
                                           std::vector<TrackReport>* reports = nullptr) {
  const cv::Size frame(800, 600);
  const cv::Matx33d k = aw::IntrinsicsFromFov(frame, 2.0 * std::atan(0.5) * 180.0 / CV_PI);
  const auto rot_y = [](double a) {
    return cv::Matx33d(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
  };
  const cv::Matx33d step = k * rot_y(-yaw_rad_s / 30.0) * k.inv();  // curr_from_prev
  std::mt19937 rng(seed);
  Tracker tr(p);
  for (int i = 0; i < 390; ++i) {
    std::vector<Detection> d = ApproachDet(i, 30, 400, 30, &rng);
    const cv::Vec3d ray = rot_y(-yaw_rad_s * i / 30.0) * cv::Vec3d(0, 0, 1);
    const double dx = k(0, 0) * ray[0] / ray[2] + k(0, 2) - 400.0;
    d[0].centroid_px.x += dx;
    d[0].bbox_px.x += dx;
    const TrackFrame f = Feed(&tr, i, d, i > 0 ? step : cv::Matx33d::eye(), true, 30, frame);
    if (reports) reports->insert(reports->end(), f.tracks.begin(), f.tracks.end());
    if (!f.new_warning_ids.empty()) {
      for (const TrackReport& r : f.tracks)
        if (at_warning && r.id == f.new_warning_ids.front()) *at_warning = r;
      return i;
    }
  }
  return -1;
}

TEST(Tracker, CollisionDecisionWarnsWithinTheHorizonOnATurningApproachAndNotOnACrosser) {
  Params p;
  p.warning.decision = WarningDecision::kCollision;
  p.collision.hfov_deg = 2.0 * std::atan(0.5) * 180.0 / CV_PI;
  constexpr int kSeeds = 10;
  int on_time = 0;
  for (unsigned s = 0; s < kSeeds; ++s) {
    for (const double yaw : {0.0, 0.03}) {
      const int first = FirstCollisionWarningOnTurningApproach(p, yaw, 100 + s);
      const double tau = 40.0 / 3.0 - first / 30.0;  // true time to collision at the warning
      if (first >= 0 && tau <= p.collision.alert_horizon_s + 0.5 && tau >= 1.5) ++on_time;
    }
  }
  EXPECT_GE(on_time, 2 * kSeeds - 1) << "warned 1.5 s to horizon + 0.5 s before collision";

  // Crossing at constant range (size constant, 3 % noise), 3 px a frame across the frame.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.03);
  Tracker cross(p);
  int warnings = 0;
  for (int i = 0; i < 200; ++i) {
    const double s = 20 * (1 + n(rng));
    const TrackFrame f = Feed(&cross, i, {Det(50 + 3.0 * i, 200, s, s * 0.4)}, cv::Matx33d::eye(),
                              true, 30, {800, 600});
    warnings += static_cast<int>(f.new_warning_ids.size());
    for (const TrackReport& r : f.tracks) {
      if (r.warning_tests.shown) {
        EXPECT_EQ(r.warning_blocked_by, "collision") << i;
      }
      // No guard is part of this decision: the inspector lists them as unused, and the
      // collision test as failing.
      for (const WarningTestLine& line : DescribeWarningTests(r, p)) {
        const std::string name = line.name;
        EXPECT_EQ(line.used, name == "shown" || name == "collision") << name;
        if (name == "collision" && r.warning_tests.shown) {
          EXPECT_FALSE(line.holds) << line.text;
        }
      }
    }
  }
  EXPECT_EQ(warnings, 0);
}

// The report of a track under the collision decision carries the estimate the decision used
// (track_log.csv, the inspector): at the first warning p_warn has reached p*, and τ is near the
// true time to collision; under the paper's decision, and before the filter has an estimate, the
// fields are unknown (NaN).
TEST(Tracker, CollisionReportsCarryTheEstimateTheDecisionUsed) {
  Params p;
  p.warning.decision = WarningDecision::kCollision;
  p.collision.hfov_deg = 2.0 * std::atan(0.5) * 180.0 / CV_PI;
  TrackReport at;
  std::vector<TrackReport> reports;
  const int first = FirstCollisionWarningOnTurningApproach(p, 0.0, 100, &at, &reports);
  ASSERT_GE(first, 0);
  const double tau = 40.0 / 3.0 - first / 30.0;
  EXPECT_GE(at.p_warn, p.collision.p_star);
  EXPECT_GT(at.p_collision, 0.0);
  EXPECT_LE(at.p_collision, 1.0);
  EXPECT_NEAR(at.ttc_s, tau, 1.0);
  EXPECT_GT(at.ttc_sigma_s, 0.0);
  EXPECT_LT(at.miss_sizes, p.collision.max_miss_sizes + 3 * at.miss_sigma_sizes);
  const std::vector<WarningTestLine> lines = DescribeWarningTests(at, p);
  ASSERT_EQ(std::string(lines.back().name), "collision");
  EXPECT_TRUE(lines.back().used);
  EXPECT_TRUE(lines.back().holds);
  EXPECT_EQ(lines.back().text.rfind("p_warn ", 0), 0u) << lines.back().text;
  ASSERT_FALSE(reports.empty());
  EXPECT_TRUE(std::isnan(reports.front().p_warn));  // one box: no estimate yet
  int unknown_before = 0, known = 0;
  for (const TrackReport& r : reports) {
    unknown_before += std::isnan(r.p_collision) && known == 0;
    known += !std::isnan(r.p_collision);
    if (!std::isnan(r.p_collision)) {
      EXPECT_FALSE(std::isnan(r.ttc_s));
    }
  }
  EXPECT_GT(unknown_before, 0);
  EXPECT_GT(known, 0);

  // The paper's decision does not run the filter: nothing to report.
  Params paper = p;
  paper.warning.decision = WarningDecision::kPaper;
  std::vector<TrackReport> paper_reports;
  FirstCollisionWarningOnTurningApproach(paper, 0.0, 100, nullptr, &paper_reports);
  ASSERT_FALSE(paper_reports.empty());
  for (const TrackReport& r : paper_reports) {
    EXPECT_TRUE(std::isnan(r.p_warn));
    EXPECT_TRUE(std::isnan(r.ttc_s));
  }
}

TEST(Tracker, CollisionDecisionNeedsTheFrameSize) {
  Params p;
  p.warning.decision = WarningDecision::kCollision;
  std::mt19937 rng(5);
  EXPECT_EQ(FirstWarningFrameOnApproach(p, &rng), -1);  // no frame size: no intrinsics
}

TEST(Tracker, FailedWarningTestsNameWhatTheDecisionNeeds) {
  WarningTests t;
  t.shown = true;
  t.probability = false;
  t.collision = true;
  EXPECT_EQ(FailedWarningTests(t, WarningDecision::kPaper), "probability");
  EXPECT_EQ(FailedWarningTests(t, WarningDecision::kCollision), "");
  t.probability = true;
  t.collision = false;
  EXPECT_EQ(FailedWarningTests(t, WarningDecision::kPaper), "");
  EXPECT_EQ(FailedWarningTests(t, WarningDecision::kCollision), "collision");
  t.shown = false;
  EXPECT_EQ(FailedWarningTests(t, WarningDecision::kPaper), "shown");
  EXPECT_EQ(FailedWarningTests(t, WarningDecision::kCollision), "shown|collision");
}

// A report's collision estimate (TrackReport::ttc_s .. p_warn).
void SetEstimate(TrackReport* r, double ttc_s, double ttc_sigma_s, double miss_sizes,
                 double miss_sigma_sizes, double p_collision, double p_warn) {
  r->ttc_s = ttc_s;
  r->ttc_sigma_s = ttc_sigma_s;
  r->miss_sizes = miss_sizes;
  r->miss_sigma_sizes = miss_sigma_sizes;
  r->p_collision = p_collision;
  r->p_warn = p_warn;
}

TEST(TrackLog, RowEndsWithTheFailingTestsTheCollisionEstimateAndTheFeedingChannel) {
  TrackFrame f;
  TrackReport r;
  r.id = 4;
  r.show_hit_ratio = 0.35;
  r.has_detection = true;
  r.detection_weak = true;
  r.warning_blocked_by = "shown|collision";
  SetEstimate(&r, 3.25, 0.5, 1.5, 0.75, 0.875, 0.9375);
  f.tracks.push_back(r);
  std::string log;
  AppendTrackLog(f, &log);
  ASSERT_GE(log.size(), 1u);
  EXPECT_NE(log.find(",0,0.35,1,shown|collision,3.25,0.5,1.5,0.75,0.875,0.9375,weak\n"),
            std::string::npos)
      << log;
  // The header names the same columns.
  const std::string header = kTrackLogHeader;
  EXPECT_NE(header.find(",warning,show_hit_ratio,detected_weak,warning_blocked_by,ttc_s,"
                        "ttc_sigma_s,miss_sizes,miss_sigma_sizes,p_collision,p_warn,channel\n"),
            std::string::npos);
  // The channel that fed the track: a track-before-detect candidate, a frame-difference
  // detection, none.
  TrackReport tbd = r, difference = r, none = r;
  tbd.detection_tbd = true;
  difference.detection_weak = false;
  none.has_detection = false;
  none.detection_weak = false;
  f.tracks = {tbd, difference, none};
  log.clear();
  AppendTrackLog(f, &log);
  EXPECT_NE(log.find(",0.9375,tbd\n"), std::string::npos) << log;
  EXPECT_NE(log.find(",0.9375,difference\n"), std::string::npos) << log;
  EXPECT_NE(log.find(",0.9375,\n"), std::string::npos) << log;
  // Unknown values are empty fields.
  r.ttc_s = r.ttc_sigma_s = std::numeric_limits<double>::quiet_NaN();
  f.tracks = {r};
  log.clear();
  AppendTrackLog(f, &log);
  EXPECT_NE(log.find(",shown|collision,,,1.5,"), std::string::npos) << log;
}

// What an analyst reads for each test of the decision: the value against its bound, whether the
// configured decision uses the test at all, and the verdict the tracker reached.
TEST(Tracker, DescribeWarningTestsGivesEachValueAgainstItsBound) {
  Params p;  // the collision decision, p* 0.9
  TrackReport r;
  r.state = TrackState::kConfirmed;
  r.show_hit_ratio = 0.35;
  r.show_frames = 20;
  r.probability = 0.6;
  r.warning_tests.shown = false;
  r.warning_tests.probability = false;
  const std::vector<WarningTestLine> lines = DescribeWarningTests(r, p);
  ASSERT_EQ(lines.size(), 3u);
  const char* names[] = {"shown", "probability", "collision"};
  for (size_t i = 0; i < lines.size(); ++i) EXPECT_STREQ(lines[i].name, names[i]);
  EXPECT_EQ(lines[0].text, "detected in 0.35 of its last 20 frames (>= 0.75)");
  EXPECT_TRUE(lines[0].used);
  EXPECT_FALSE(lines[0].holds);
  EXPECT_EQ(lines[1].text, "p 0.600 (> 0.75)");
  EXPECT_FALSE(lines[1].used);
  EXPECT_EQ(lines[2].text, "no estimate yet (needs 20 measured boxes)");
  EXPECT_TRUE(lines[2].used);
  EXPECT_FALSE(lines[2].holds);
  SetEstimate(&r, 2.5, 0.25, 1.5, 0.5, 0.93, 0.95);
  r.warning_tests.collision = true;
  const std::vector<WarningTestLine> known = DescribeWarningTests(r, p);
  EXPECT_EQ(known[2].text,
            "p_warn 0.950 (>= 0.90): P(tau <= 6.0 s, miss <= 10.0) 0.930; tau 2.50 +- 0.25 s, "
            "miss 1.5 +- 0.5 sizes");
  EXPECT_TRUE(known[2].holds);
  // The paper's decision uses the probability alone; a tentative track is never shown.
  p.warning.decision = WarningDecision::kPaper;
  r.state = TrackState::kTentative;
  const std::vector<WarningTestLine> paper = DescribeWarningTests(r, p);
  EXPECT_TRUE(paper[0].used && paper[1].used);
  EXPECT_FALSE(paper[2].used);
  EXPECT_EQ(paper[2].text, "off (warning.decision = paper)");
  EXPECT_EQ(paper[0].text, "tentative (only confirmed or coasting tracks are shown)");
}

// A small target detected only every other frame (10 detections in 20 frames): the ids of the
// tracks that took a detection, and (when asked) whether any track was confirmed.
std::set<int> IdsWithGappyDetections(const Params& p, bool* confirmed = nullptr) {
  Tracker tr(p);
  std::set<int> ids;
  if (confirmed) *confirmed = false;
  for (int k = 0; k < 20; ++k) {
    std::vector<Detection> d;
    if (k % 2 == 0) d.push_back(Det(200 + 1.5 * k, 150, 8, 6));
    const TrackFrame f = Feed(&tr, k, d);
    for (const TrackReport& r : f.tracks) {
      if (r.has_detection) ids.insert(r.id);
      if (confirmed && r.state == TrackState::kConfirmed) *confirmed = true;
    }
  }
  return ids;
}

// Tentative coasting alone (no re-birth).
Params TentativeCoasting(int frames) {
  Params p;
  p.track.max_tentative_coast_frames = frames;
  p.track.rebirth_frames = 0;
  return p;
}

TEST(Tracker, TentativeCoastingAccumulatesAGappyTarget) {
  bool confirmed = false;
  // A new track per detection without it.
  EXPECT_EQ(IdsWithGappyDetections(TentativeCoasting(0), &confirmed).size(), 10u);
  EXPECT_FALSE(confirmed);
  EXPECT_EQ(IdsWithGappyDetections(TentativeCoasting(2), &confirmed).size(), 1u);
  EXPECT_TRUE(confirmed);
}

// A 9 px target seen every 1-3 frames while the camera pans 12 px/frame (the ground moves
// left), the target itself drifting 3 px/frame right over the ground: image velocity -9 px/frame.
struct GappyRun {
  std::set<int> ids;   // ids of tracks that took a detection
  int detections = 0;  // detections fed
  TrackReport last;    // report of the last detection
};
GappyRun RunPanningGappyTarget(const Params& p) {
  const int gaps[] = {2, 1, 3, 2, 1, 3, 3, 1, 2, 2, 3, 1};
  const cv::Matx33d pan(1, 0, -12, 0, 1, 0, 0, 0, 1);
  Tracker tr(p);
  GappyRun run;
  int next_detected = 0, g = 0;
  for (int k = 0; k < 60; ++k) {
    std::vector<Detection> d;
    if (k == next_detected) {
      d.push_back(Det(560 - 9.0 * k, 150 + 0.5 * k, 9, 9));
      next_detected += gaps[g++ % 12];
      ++run.detections;
    }
    const TrackFrame f = Feed(&tr, k, d, pan, k > 0);
    for (const TrackReport& r : f.tracks)
      if (r.has_detection) {
        run.ids.insert(r.id);
        run.last = r;
      }
  }
  return run;
}

TEST(Tracker, RebirthKeepsTheWholeHistoryOfASmallIntermittentTarget) {
  Params p;  // a tentative track is dropped at its first miss, no re-birth, a fixed gate
  p.track.max_tentative_coast_frames = 0;
  p.track.rebirth_frames = 0;
  p.track.coast_gate_px_per_frame = 0;
  const GappyRun off = RunPanningGappyTarget(p);
  EXPECT_GT(off.ids.size(), 5u);
  EXPECT_GT(off.last.first_frame, 30);
  p.track.rebirth_frames = 3;
  const GappyRun on = RunPanningGappyTarget(p);
  ASSERT_EQ(on.ids.size(), 1u);
  EXPECT_EQ(on.last.first_frame, 0);  // the history spans the first detection
  EXPECT_EQ(on.last.detections, on.detections);
  EXPECT_EQ(on.last.state, TrackState::kConfirmed);
}

TEST(Tracker, RebirthOnlyWhenTheContinuationIsUnambiguous) {
  Params p;
  p.track.rebirth_frames = 5;
  Tracker tr(p);
  int first_id = -1;
  for (int k = 0; k < 3; ++k) {
    const TrackFrame f = Feed(&tr, k, {Det(200 + 2.0 * k, 100, 9, 9)});
    first_id = WithDetection(f)->id;
  }
  for (int k = 3; k < 12; ++k) Feed(&tr, k, {});  // confirmed, coasts 5 frames, then deleted
  // Two leftover detections inside the deleted track's gate: neither continues it.
  const TrackFrame f = Feed(&tr, 12, {Det(222, 100, 9, 9), Det(228, 104, 9, 9)});
  for (const TrackReport& r : f.tracks) {
    EXPECT_NE(r.id, first_id);
    EXPECT_EQ(r.first_frame, 12);
  }
  // The same with one detection: the track continues under its id, with its 3 detections.
  Tracker tr2(p);
  for (int k = 0; k < 3; ++k) Feed(&tr2, k, {Det(200 + 2.0 * k, 100, 9, 9)});
  for (int k = 3; k < 12; ++k) Feed(&tr2, k, {});
  const TrackFrame g = Feed(&tr2, 12, {Det(222, 100, 9, 9)});
  const TrackReport* r = WithDetection(g);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->id, first_id);
  EXPECT_EQ(r->first_frame, 0);
  EXPECT_EQ(r->detections, 4);
  // Past rebirth_frames after the deletion the evidence is gone: a new track.
  Tracker tr3(p);
  for (int k = 0; k < 3; ++k) Feed(&tr3, k, {Det(200 + 2.0 * k, 100, 9, 9)});
  for (int k = 3; k < 16; ++k) Feed(&tr3, k, {});
  EXPECT_EQ(WithDetection(Feed(&tr3, 16, {Det(230, 100, 9, 9)}))->first_frame, 16);
}

// A target growing 3 % in area per frame, seen every other frame (tentative coasting keeps it).
double ProbabilityOfAGrowingTargetSeenEveryOtherFrame(bool gap_per_frame) {
  Params p;
  p.track.max_tentative_coast_frames = 2;
  p.hypothesis.gap_per_frame = gap_per_frame;
  p.hypothesis.max_abs_log_likelihood = 30;  // unbounded here: the probability shows all terms
  Tracker tr(p);
  double prob = 0;
  for (int k = 0; k < 30; k += 1) {
    std::vector<Detection> d;
    const double s = 12 * std::pow(1.015, k);
    if (k % 2 == 0) d.push_back(Det(300 + 2.0 * k, 200, s, s));
    const TrackFrame f = Feed(&tr, k, d);
    if (const TrackReport* r = WithDetection(f)) prob = r->probability;
  }
  return prob;
}

TEST(Hypothesis, GapPerFrameScoresADetectionAfterAGapPerFrame) {
  // Paper terms: every detection after a gap is a p_obj violation and l falls.
  EXPECT_LT(ProbabilityOfAGrowingTargetSeenEveryOtherFrame(false), 0.2);
  // Per frame: Δd / 2 = 2 px, area ratio per frame 1.03, p_obj = 1: l rises.
  EXPECT_GT(ProbabilityOfAGrowingTargetSeenEveryOtherFrame(true), 0.8);
}

TEST(Tracker, PaperConfigStartsANewTrackAtEveryDetectionAfterAGap) {
  // The paper (assumption 1): no coasting, no re-birth; a target seen every other frame is a
  // new object at every detection.
  EXPECT_EQ(IdsWithGappyDetections(PaperParams()).size(), 10u);
  // The defaults (lifecycle, tentative coasting, re-birth) keep it on one track.
  EXPECT_EQ(IdsWithGappyDetections(Params{}).size(), 1u);
}

TEST(Kalman, Eq10SizeVelocitySwitch) {
  KalmanParams p;
  p.eq10_size_velocity = true;  // the paper
  KalmanBox a(MeasFromRect({100, 100, 9, 9}), p);
  a.InitVelocity(MeasFromRect({100, 100, 9, 9}), MeasFromRect({100, 100, 20, 10}), p);
  EXPECT_NEAR(a.state()(5), 11.0, 1e-9);  // ẇ = w_k - w_(k-1) (eq. 10)
  p.eq10_size_velocity = false;
  KalmanBox b(MeasFromRect({100, 100, 9, 9}), p);
  b.InitVelocity(MeasFromRect({100, 100, 9, 9}), MeasFromRect({100, 100, 20, 10}), p);
  EXPECT_EQ(b.state()(5), 0.0);
  EXPECT_EQ(b.state()(7), 0.0);
  EXPECT_NEAR(b.state()(1), a.state()(1), 1e-12);  // position rates unchanged
  EXPECT_NEAR(b.state()(4), 20.0, 1e-9);
}

TEST(Tracker, PaperModeResetsTrackWhenAreaStopsGrowing) {
  Tracker tr(PaperParams());
  std::set<int> ids;
  for (int k = 0; k < 10; ++k) {
    const double s = (k % 2 == 0) ? 20 : 18;  // alternately shrinks
    const TrackFrame f = Feed(&tr, k, {Det(100, 100, s, s)});
    if (const TrackReport* r = WithDetection(f)) ids.insert(r->id);
  }
  EXPECT_GE(ids.size(), 5u);
  // Steady growth keeps one id and raises the probability above the threshold.
  Tracker grow(PaperParams());
  ids.clear();
  double prob = 0;
  for (int k = 0; k < 20; ++k) {
    const double s = 10 * std::pow(1.03, k);
    const TrackFrame f = Feed(&grow, k, {Det(100, 100, s, s)});
    const TrackReport* r = WithDetection(f);
    ASSERT_NE(r, nullptr);
    ids.insert(r->id);
    prob = r->probability;
  }
  EXPECT_EQ(ids.size(), 1u);
  EXPECT_GT(prob, 0.75);
}

TEST(Tracker, CopyIsACheckpoint) {
  Tracker a{Params{}};
  std::mt19937 rng(9);
  for (int k = 0; k < 40; ++k) Feed(&a, k, ApproachDet(k, 30, 300, 25, &rng));
  Tracker b = a;  // checkpoint
  std::mt19937 rng_a = rng, rng_b = rng;
  for (int k = 40; k < 80; ++k) {
    const TrackFrame fa = Feed(&a, k, ApproachDet(k, 30, 300, 25, &rng_a));
    const TrackFrame fb = Feed(&b, k, ApproachDet(k, 30, 300, 25, &rng_b));
    ASSERT_EQ(fa.tracks.size(), fb.tracks.size());
    for (size_t i = 0; i < fa.tracks.size(); ++i) {
      EXPECT_EQ(fa.tracks[i].id, fb.tracks[i].id);
      EXPECT_EQ(fa.tracks[i].probability, fb.tracks[i].probability);
      EXPECT_EQ(fa.tracks[i].kalman_box_px, fb.tracks[i].kalman_box_px);
    }
  }
}

TEST(Tracker, NoHomographyAndNoDetectionsAreHarmless) {
  Tracker tr{Params{}};
  for (int k = 0; k < 5; ++k) {
    TrackerInput in;
    in.frame_index = k;
    in.time_s = k / 30.0;
    const TrackFrame f = tr.Step(in);
    EXPECT_TRUE(f.tracks.empty());
  }
  const TrackFrame f = Feed(&tr, 5, {Det(10, 10, 4, 4)}, cv::Matx33d::zeros(), false);
  ASSERT_EQ(f.tracks.size(), 1u);
  EXPECT_TRUE(std::isfinite(f.tracks[0].kalman_box_px.x));
}

// A target 12 x 8 px moving 6 px/frame, seen through a 3-frame baseline: each frame from the
// fourth on also has its ghost, the same blob where the target was 3 frames before (18 px
// behind, farther than the box is wide, so the two never join).
struct GhostRun {
  std::set<int> shown_ids;  // ids with a shown box from frame 10 on
  int ghosts = 0;           // detections dropped as ghosts
  int target_hits = 0;      // shown boxes from frame 10 on whose detection holds the target
};
GhostRun RunTargetWithGhost(double ghost_radius_rel, double speed_px) {
  Params p;
  p.baseline.frames = 3;
  p.track.ghost_radius_rel = ghost_radius_rel;
  Tracker tr(p);
  GhostRun out;
  for (int k = 0; k < 40; ++k) {
    std::vector<Detection> d = {Det(100 + speed_px * k, 120, 12, 8)};
    if (k >= 3) d.push_back(Det(100 + speed_px * (k - 3), 120, 12, 8));
    const TrackFrame f = Feed(&tr, k, d);
    out.ghosts += f.ghosts;
    if (k < 10) continue;
    for (const TrackReport& r : f.tracks) {
      if (r.shown) out.shown_ids.insert(r.id);
      if (r.shown && r.has_detection && r.detection_box_px.contains({100 + speed_px * k, 120}))
        ++out.target_hits;
    }
  }
  return out;
}

TEST(Tracker, GhostRejectionDropsTheBaselineGhostOfAMovingTarget) {
  const GhostRun off = RunTargetWithGhost(0.0, 6.0);
  EXPECT_EQ(off.ghosts, 0);
  EXPECT_GE(off.shown_ids.size(), 2u) << "without the rule the ghost makes a track of its own";
  const GhostRun on = RunTargetWithGhost(0.5, 6.0);
  EXPECT_EQ(on.shown_ids.size(), 1u);
  EXPECT_GE(on.ghosts, 34);  // frames 3..39 (the target's track must exist at frame k - 3)
  EXPECT_EQ(on.target_hits, 30);
  // A target that moves less than its size in 3 frames has no separate ghost: nothing of it
  // may be dropped (the overlapping old blob is grouped with it).
  const GhostRun slow = RunTargetWithGhost(0.5, 1.0);
  EXPECT_EQ(slow.ghosts, 0);
  EXPECT_EQ(slow.target_hits, 30);
}

// A track whose prediction lags its object (the object sped up out of the gate, as an aircraft
// does in its last frames) has moved only part of its box from where it was three frames
// before; a detection there is the ghost all the same, and neither feeds the track nor starts
// one. Here a 30 x 12 px target moves 3 px a frame down for 10 frames, then is not detected for
// two: in frame 12 the prediction is 9 px (3/4 of the box's height) from the box of frame 9, and
// the one detection is that box.
TEST(Tracker, ADetectionOnTheBoxOfThreeFramesBeforeIsTheGhostOnceThePredictionMovedHalfTheBox) {
  Params p;
  p.baseline.frames = 3;
  p.track.ghost_radius_rel = 0.5;
  Tracker tr(p);
  const auto box_at = [](int k) { return Det(200, 100 + 3.0 * k, 30, 12); };
  for (int k = 0; k < 10; ++k) Feed(&tr, k, {box_at(k)});
  Feed(&tr, 10, {});
  Feed(&tr, 11, {});
  const TrackFrame f = Feed(&tr, 12, {box_at(9)});
  EXPECT_EQ(f.ghosts, 1);
  ASSERT_EQ(f.tracks.size(), 1u);
  EXPECT_FALSE(f.tracks[0].has_detection);
  EXPECT_EQ(f.tracks[0].state, TrackState::kCoasting);
}

// Steps tr with detections d and weak candidates weak in frame k (30 fps, no camera motion).
TrackFrame FeedWithWeak(Tracker* tr, int k, const std::vector<Detection>& d,
                        const std::vector<Detection>& weak) {
  TrackerInput in;
  in.frame_index = k;
  in.time_s = k / 30.0;
  in.detections = &d;
  in.weak_detections = &weak;
  in.homography_ok = true;
  return tr->Step(in);
}

TEST(Tracker, WeakCandidatesKeepAConfirmedTrackDetectedButStartNoTrack) {
  // A 12 x 8 target moving 2 px a frame is detected in frames 0-9; in frames 10-14 erosion
  // erased it and only a weak candidate (6 x 4) marks it. A lone weak candidate far away is
  // there in every frame, and one 80 px off the target's path in frame 10.
  for (const bool use_weak : {false, true}) {
    SCOPED_TRACE(use_weak ? "with weak candidates" : "without");
    Params p;
    p.track.weak_max_per_frame = 0;  // no limit: frame 10 has three
    Tracker tr(p);
    TrackReport at9;
    for (int k = 0; k < 15; ++k) {
      std::vector<Detection> d, weak;
      if (k < 10) d.push_back(Det(100 + 2.0 * k, 100, 12, 8));
      weak.push_back(Det(400, 200, 6, 4));
      if (k >= 10 && use_weak) weak.push_back(Det(100 + 2.0 * k, 100, 6, 4));
      if (k == 10) weak.push_back(Det(100 + 2.0 * k, 180, 6, 4));
      const TrackFrame f = FeedWithWeak(&tr, k, d, weak);
      ASSERT_EQ(f.tracks.size(), 1u) << "frame " << k;  // the weak candidates start none
      const TrackReport& r = f.tracks[0];
      if (k == 9) at9 = r;
      if (k < 10) {
        EXPECT_FALSE(r.detection_weak);
        continue;
      }
      if (!use_weak) {
        EXPECT_EQ(r.state, k - 9 <= 5 ? TrackState::kCoasting : TrackState::kDeleted);
        EXPECT_FALSE(r.has_detection);
        continue;
      }
      // Detected through the weak candidate on its path: a hit at its place, no size evidence.
      EXPECT_EQ(r.state, TrackState::kConfirmed);
      EXPECT_TRUE(r.has_detection);
      EXPECT_TRUE(r.detection_weak);
      EXPECT_EQ(r.detection_index, -1);
      EXPECT_EQ(r.detection_box_px, Det(100 + 2.0 * k, 100, 6, 4).bbox_px);
      EXPECT_EQ(r.detections, k + 1);
      EXPECT_NEAR(r.kalman_box_px.x + r.kalman_box_px.width / 2, 100 + 2.0 * k, 1.0);
      EXPECT_NEAR(r.kalman_box_px.y + r.kalman_box_px.height / 2, 100, 1.0);
      EXPECT_EQ(r.log_likelihood, at9.log_likelihood);
      EXPECT_EQ(r.area_growth, at9.area_growth);
      EXPECT_DOUBLE_EQ(r.show_hit_ratio, 1.0);
    }
  }
}

TEST(Tracker, AFrameWithMoreWeakCandidatesThanTheLimitUsesNone) {
  // A confirmed track loses its detection in frame 5; a weak candidate sits on its path, with
  // `others` more elsewhere in the frame.
  for (const int others : {1, 2}) {
    SCOPED_TRACE(std::to_string(others) + " other weak candidates");
    Tracker tr(Params{});  // track.weak_max_per_frame = 2
    for (int k = 0; k < 5; ++k) FeedWithWeak(&tr, k, {Det(100 + 2.0 * k, 100, 12, 8)}, {});
    std::vector<Detection> weak = {Det(110, 100, 6, 4)};
    for (int i = 0; i < others; ++i) weak.push_back(Det(400, 60 + 100.0 * i, 6, 4));
    const TrackFrame f = FeedWithWeak(&tr, 5, {}, weak);
    ASSERT_EQ(f.tracks.size(), 1u);
    EXPECT_EQ(f.tracks[0].has_detection, others == 1);
    EXPECT_EQ(f.tracks[0].detection_weak, others == 1);
    EXPECT_EQ(f.tracks[0].state, others == 1 ? TrackState::kConfirmed : TrackState::kCoasting);
  }
}

// The track-before-detect channel's candidates (TrackerInput::tbd_detections) are weak ones with
// no per-frame cap: a confirmed track that lost its detection takes the one on its path even
// among many elsewhere, the hit is marked as theirs with that candidate's statistic, and they
// start no track of their own.
TEST(Tracker, TbdCandidatesKeepAConfirmedTrackDetectedWithoutACapAndStartNoTrack) {
  Tracker tr(Params{});  // track.weak_max_per_frame = 2 (the weak candidates' cap only)
  for (int k = 0; k < 5; ++k) FeedWithWeak(&tr, k, {Det(100 + 2.0 * k, 100, 12, 8)}, {});
  for (int k = 5; k < 10; ++k) {
    // The candidate on the path comes last, so its statistic is not the list's first.
    std::vector<Detection> none, weak, tbd;
    std::vector<double> statistics;
    for (int i = 0; i < 10; ++i) {
      tbd.push_back(Det(400 + 20.0 * i, 300, 6, 6));
      statistics.push_back(40.0 - i);
    }
    tbd.push_back(Det(100 + 2.0 * k, 100, 8, 6));
    statistics.push_back(12.5 + k);
    TrackerInput in;
    in.tbd_statistics = &statistics;
    in.frame_index = k;
    in.time_s = k / 30.0;
    in.detections = &none;
    in.weak_detections = &weak;
    in.tbd_detections = &tbd;
    in.homography_ok = true;
    const TrackFrame f = tr.Step(in);
    ASSERT_EQ(f.tracks.size(), 1u) << "frame " << k;
    const TrackReport& r = f.tracks[0];
    EXPECT_EQ(r.state, TrackState::kConfirmed);
    EXPECT_TRUE(r.detection_weak);
    EXPECT_TRUE(r.detection_tbd);
    EXPECT_EQ(r.detection_box_px, tbd.back().bbox_px);
    EXPECT_EQ(r.tbd_statistic, 12.5 + k);
  }
  // A weak candidate of the frame difference on the path is taken first, and is not marked.
  std::vector<Detection> none, weak = {Det(120, 100, 6, 4)}, tbd = {Det(121, 100, 8, 6)};
  TrackerInput in;
  in.frame_index = 10;
  in.time_s = 10 / 30.0;
  in.detections = &none;
  in.weak_detections = &weak;
  in.tbd_detections = &tbd;
  in.homography_ok = true;
  const TrackFrame f = tr.Step(in);
  ASSERT_EQ(f.tracks.size(), 1u);
  EXPECT_TRUE(f.tracks[0].detection_weak);
  EXPECT_FALSE(f.tracks[0].detection_tbd);
  EXPECT_TRUE(std::isnan(f.tracks[0].tbd_statistic));
  EXPECT_EQ(f.tracks[0].detection_box_px, weak[0].bbox_px);
}

TEST(Tracker, WeakCandidatesDoNotConfirmATentativeTrack) {
  Tracker tr(Params{});
  FeedWithWeak(&tr, 0, {Det(100, 100, 12, 8)}, {});
  const TrackFrame f = FeedWithWeak(&tr, 1, {}, {Det(102, 100, 6, 4)});
  ASSERT_EQ(f.tracks.size(), 1u);
  EXPECT_EQ(f.tracks[0].state, TrackState::kTentative);
  EXPECT_FALSE(f.tracks[0].has_detection);
  EXPECT_EQ(f.tracks[0].detections, 1);
}

TEST(Tracker, ShowWindowHidesAFlickeringClutterTrack) {
  // Clutter at a fixed place detected 3 frames in every 7 (confirmed, then coasting 4 frames,
  // re-detected before the 5-frame coast limit: never deleted), and a target detected in every
  // frame but each 10th.
  auto run = [](int window) {
    Params p;
    p.track.show_window_frames = window;
    p.track.show_min_hit_ratio = 0.75;
    Tracker tr(p);
    int clutter_shown = 0, target_shown = 0, clutter_warned = 0;
    for (int k = 0; k < 60; ++k) {
      std::vector<Detection> d;
      if (k % 10 != 9) d.push_back(Det(300 + 2.0 * k, 100, 12, 8));
      if (k % 7 < 3) d.push_back(Det(80, 200, 10, 10));
      const TrackFrame f = Feed(&tr, k, d);
      for (const TrackReport& r : f.tracks) {
        const bool clutter = std::abs(r.kalman_box_px.x + r.kalman_box_px.width / 2 - 80) < 10;
        // The reported ratio is the one the rule reads: 8 or 9 of 20 for the clutter, 18 of 20
        // for the target (the window off: none).
        // Younger than the window: the ratio is over the frames the track has lived.
        if (k == 5 && !clutter && r.state != TrackState::kDeleted) {
          EXPECT_EQ(r.show_frames, window == 0 ? 0 : 6);
        }
        if (k >= 20 && r.state != TrackState::kDeleted) {
          EXPECT_EQ(r.show_frames, window);
          if (window == 0) {
            EXPECT_TRUE(std::isnan(r.show_hit_ratio));
          } else if (clutter) {
            EXPECT_TRUE(r.show_hit_ratio >= 0.4 && r.show_hit_ratio <= 0.45) << r.show_hit_ratio;
          } else {
            EXPECT_DOUBLE_EQ(r.show_hit_ratio, 0.9);
          }
        }
        if (!r.shown) continue;
        if (k >= 20) (clutter ? clutter_shown : target_shown) += 1;
        if (clutter && r.warning) ++clutter_warned;
      }
    }
    return std::tuple{clutter_shown, target_shown, clutter_warned};
  };
  const auto [clutter_off, target_off, warned_off] = run(0);
  EXPECT_GE(clutter_off, 30);  // of 40 frames from 20 on
  EXPECT_EQ(target_off, 40);
  const auto [clutter_on, target_on, warned_on] = run(20);
  EXPECT_EQ(clutter_on, 0);
  EXPECT_EQ(target_on, 40);
  EXPECT_EQ(warned_on, 0);
  (void)warned_off;
}

}  // namespace
}  // namespace aw
