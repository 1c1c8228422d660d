// Fragment grouping (core/track/fragments.hpp) and the looming growth estimators beyond the
// Theil-Sen fit (core/track/looming.hpp): weighted robust fit with the measurement noise
// model, and growth from the Kalman size state.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "core/track/fragments.hpp"
#include "core/track/looming.hpp"
#include "core/track/tracker.hpp"

namespace aw {
namespace {

Detection Box(double x, double y, double w, double h, double area = -1) {
  Detection d;
  d.bbox_px = cv::Rect2d(x, y, w, h);
  d.area_px = area > 0 ? area : w * h;
  d.centroid_px = {x + w / 2, y + h / 2};
  d.mean_diff = 30;
  return d;
}

// Frame k (30 fps) of a static camera with these detections.
TrackFrame StepAt(Tracker* tr, int k, const std::vector<Detection>& d) {
  TrackerInput in;
  in.frame_index = k;
  in.time_s = k / 30.0;
  in.detections = &d;
  in.homography_ok = true;
  return tr->Step(in);
}

TEST(Fragments, PiecesInsideATracksPredictedBoxBecomeOneMeasurement) {
  // A 40 x 6 px wing predicted at (100, 50); detected as three pieces and one far clutter blob.
  const std::vector<Detection> dets = {Box(300, 300, 5, 5), Box(101, 51, 12, 3, 30),
                                       Box(118, 50, 9, 4, 20), Box(130, 52, 11, 3, 25)};
  const std::vector<cv::Rect2d> pred = {cv::Rect2d(100, 50, 40, 6)};
  const std::vector<FragmentGroup> g = GroupFragments(dets, pred, 0.25, 4.0);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].pieces, std::vector<int>({0}));
  EXPECT_EQ(g[0].owner, -1);
  EXPECT_EQ(g[1].pieces, std::vector<int>({1, 2, 3}));
  EXPECT_EQ(g[1].owner, 0);
  EXPECT_EQ(g[1].largest_piece, 1);
  const Detection& m = g[1].merged;
  EXPECT_DOUBLE_EQ(m.bbox_px.x, 101);
  EXPECT_DOUBLE_EQ(m.bbox_px.y, 50);
  EXPECT_DOUBLE_EQ(m.bbox_px.width, 40);  // 101 .. 141
  EXPECT_DOUBLE_EQ(m.bbox_px.height, 5);  // 50 .. 55
  EXPECT_DOUBLE_EQ(m.area_px, 75);        // summed pixel counts, not the union box
  const double cx = (30 * 107.0 + 20 * 122.5 + 25 * 135.5) / 75;
  EXPECT_NEAR(m.centroid_px.x, cx, 1e-9);
  // Rule off: every detection is its own group, unchanged.
  const std::vector<FragmentGroup> off = GroupFragments(dets, pred, 0.0, 4.0);
  ASSERT_EQ(off.size(), 4u);
  for (size_t k = 0; k < off.size(); ++k) {
    EXPECT_EQ(off[k].pieces, std::vector<int>({static_cast<int>(k)}));
    EXPECT_EQ(off[k].merged.bbox_px, dets[k].bbox_px);
  }
}

TEST(Fragments, TwoSeparateTargetsStaySeparate) {
  // Two 10 px targets 30 px apart, each with its own predicted box: each claims only its own.
  const std::vector<Detection> dets = {Box(100, 100, 10, 10), Box(140, 100, 10, 10)};
  const std::vector<cv::Rect2d> pred = {cv::Rect2d(99, 99, 11, 11), cv::Rect2d(141, 101, 10, 9)};
  const std::vector<FragmentGroup> g = GroupFragments(dets, pred, 0.25, 4.0);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].owner, 0);
  EXPECT_EQ(g[1].owner, 1);
}

TEST(Fragments, AUnionFarLargerThanThePredictionIsNotClaimed) {
  // A 10 x 10 prediction grown by 2 (each side 5 px) holds two pieces whose union is 20 x 20:
  // 4x the predicted area is allowed with max_area_ratio 4, not with 3.
  const std::vector<Detection> dets = {Box(95, 95, 4, 4), Box(111, 111, 4, 4)};
  const std::vector<cv::Rect2d> pred = {cv::Rect2d(100, 100, 10, 10)};
  EXPECT_EQ(GroupFragments(dets, pred, 0.5, 4.0).size(), 1u);
  EXPECT_EQ(GroupFragments(dets, pred, 0.5, 3.0).size(), 2u);
}

// A 36 x 4 px wing moving 2 px/frame, detected whole in its first `whole_frames` frames, then
// whole in even frames and as two or three pieces (10-20 px wide, gaps of 2-4 px) in odd
// frames, plus a separate 8 px target 60 px below.
struct FragRun {
  std::set<int> wing_ids, other_ids;
  int max_tracks = 0;
};
FragRun RunFragmentingWing(double margin_rel, int whole_frames) {
  Params p;
  p.track.group_margin_rel = margin_rel;
  Tracker tr(p);
  FragRun out;
  for (int k = 0; k < 40; ++k) {
    const double x = 100 + 2.0 * k, y = 80;
    std::vector<Detection> d;
    if (k % 2 == 0 || k < whole_frames) {
      d.push_back(Box(x, y, 36, 4));
    } else if (k % 4 == 1) {
      d.push_back(Box(x, y, 14, 4));
      d.push_back(Box(x + 18, y + 1, 18, 3));
    } else {
      d.push_back(Box(x + 1, y, 10, 3));
      d.push_back(Box(x + 13, y, 9, 4));
      d.push_back(Box(x + 25, y + 1, 11, 3));
    }
    d.push_back(Box(x + 10, y + 60, 8, 8));
    const TrackFrame f = StepAt(&tr, k, d);
    int live = 0;
    for (const TrackReport& r : f.tracks) {
      if (r.state == TrackState::kDeleted) continue;
      ++live;
      if (!r.has_detection || k < 5) continue;
      if (r.detection_box_px.y > 120)
        out.other_ids.insert(r.id);
      else
        out.wing_ids.insert(r.id);
    }
    if (k >= 5) out.max_tracks = std::max(out.max_tracks, live);
  }
  return out;
}

TEST(Fragments, TrackerKeepsAFragmentingWingOnOneMeasurementAndOneId) {
  // Track rule: once the wing's track is confirmed on the whole wing, its pieces are one
  // measurement of it.
  const FragRun on = RunFragmentingWing(0.25, 4);
  EXPECT_EQ(on.wing_ids.size(), 1u);
  EXPECT_EQ(on.other_ids.size(), 1u);  // the separate target keeps its own track
  EXPECT_EQ(on.max_tracks, 2);         // no track lives on a piece of the wing
  const FragRun off = RunFragmentingWing(0.0, 4);
  EXPECT_GT(off.max_tracks, 2);  // pieces become tracks of their own
}

TEST(Looming, WeightedHuberFitRecoversSlopeWithTheModelsError) {
  // y = 1 + 0.4 t with per-sample stds 0.05 (first half) and 0.2 (second half), seeded
  // Gaussian noise, plus two gross outliers. The fit's slope lies within 3 standard errors
  // of the truth, the error is close to the model's (residuals follow the model), and the
  // outliers do not drag the slope.
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> t, y, s;
  for (int i = 0; i < 60; ++i) {
    t.push_back(i / 30.0);
    s.push_back(i < 30 ? 0.05 : 0.2);
    y.push_back(1 + 0.4 * t.back() + s.back() * n01(rng));
  }
  y[10] += 2.0;
  y[45] -= 3.0;
  const RobustLine l = FitWeightedHuber(t, y, s);
  ASSERT_TRUE(l.ok);
  double sw = 0, st = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    sw += 1 / (s[i] * s[i]);
    st += t[i] / (s[i] * s[i]);
  }
  double stt = 0;
  for (size_t i = 0; i < t.size(); ++i) stt += (t[i] - st / sw) * (t[i] - st / sw) / (s[i] * s[i]);
  const double model = 1 / std::sqrt(stt);
  EXPECT_NEAR(l.slope, 0.4, 3 * model);
  EXPECT_GE(l.slope_sigma, model * (1 - 1e-9));  // never below the model's error
  EXPECT_LT(l.slope_sigma, 1.5 * model);
  // Equal stds and exact data: the slope is exact and the error the model's.
  std::vector<double> ye, se(t.size(), 0.1);
  for (double ti : t) ye.push_back(2 - 0.3 * ti);
  const RobustLine e = FitWeightedHuber(t, ye, se);
  EXPECT_NEAR(e.slope, -0.3, 1e-9);
  EXPECT_NEAR(e.intercept, 2.0, 1e-9);
}

TEST(Looming, LogSizeSigmaFollowsTheKalmanNoiseModel) {
  // 10 x 10 px box, meas_size_px 3, rel 0.15: 0.3 per side, 0.5 * hypot(0.3, 0.3).
  EXPECT_NEAR(LogSizeSigma(10, 10, 3.0, 0.15, 0.0), 0.5 * std::hypot(0.3, 0.3), 1e-12);
  // 100 x 40: the relative term 0.15 dominates both sides.
  EXPECT_NEAR(LogSizeSigma(100, 40, 3.0, 0.15, 0.0), 0.5 * std::hypot(0.15, 0.15), 1e-12);
  EXPECT_NEAR(LogSizeSigma(100, 40, 3.0, 0.15, 0.2), 0.2, 1e-12);  // floor
}

TEST(Looming, WeightedFitTrustsLargeBoxesMoreThanSmallPieces) {
  // True growth 0.5 /s (30 fps, 30 samples) of a box growing from 40 px; every third sample is
  // a small piece (a quarter of the size, its sigma from the noise model is large). Theil-Sen
  // on all samples is pulled by the pieces; the weighted fit stays near 0.5 /s.
  std::vector<double> t, s, sig, x, y;
  for (int i = 0; i < 30; ++i) {
    t.push_back(i / 30.0);
    const double size = 40 * std::exp(0.5 * t.back()) * (i % 3 == 2 ? 0.25 : 1.0);
    s.push_back(size);
    sig.push_back(LogSizeSigma(size, size, 3.0, 0.15, 0.12));
    x.push_back(200);
    y.push_back(100);
  }
  // The pieces sit more often late in the window: make the last two samples pieces.
  s[29] *= 0.25;
  sig[29] = LogSizeSigma(s[29], s[29], 3.0, 0.15, 0.12);
  const LoomingEstimate w = EstimateLoomingWeighted(t, s, sig, x, y, 6);
  ASSERT_TRUE(w.ok);
  EXPECT_NEAR(w.growth_per_s, 0.5, 0.1);
  EXPECT_NEAR(w.ttc_s, 1 / w.growth_per_s, 1e-12);
  EXPECT_FALSE(EstimateLoomingWeighted(t, s, sig, x, y, 31).ok);
}

TEST(Looming, KalmanSizeStateGrowthAndItsError) {
  // w = 40, h = 10 px, ẇ = 0.8, ḣ = 0.1 px/frame at 30 fps: g = 0.5 (0.02 + 0.01) 30 = 0.45 /s.
  const std::vector<double> t = {0, 1 / 30.0, 2 / 30.0, 3 / 30.0, 4 / 30.0, 5 / 30.0};
  const std::vector<double> x(6, 10.0), y(6, 20.0);
  const LoomingEstimate e =
      EstimateLoomingKalman(40, 10, 0.8, 0.1, 0.04, 0.01, 0.0, 1 / 30.0, t, x, y, 6);
  ASSERT_TRUE(e.ok);
  EXPECT_NEAR(e.growth_per_s, 0.45, 1e-12);
  // var = (15)^2 (0.04/1600 + 0.01/100) = 225 * 1.25e-4
  EXPECT_NEAR(e.growth_sigma_per_s, std::sqrt(225 * 1.25e-4), 1e-12);
  EXPECT_NEAR(e.ttc_s, 1 / 0.45, 1e-12);
  EXPECT_NEAR(e.bearing_rate_px_s, 0, 1e-9);
  EXPECT_FALSE(EstimateLoomingKalman(40, 10, 0.8, 0.1, 0.04, 0.01, 0, 1 / 30.0, t, x, y, 7).ok);
  // Shrinking: no τ.
  EXPECT_TRUE(std::isnan(
      EstimateLoomingKalman(40, 10, -0.8, -0.1, 0.04, 0.01, 0, 1 / 30.0, t, x, y, 6).ttc_s));
}

TEST(Tracker, EveryLoomingFitWarnsOnAClearApproach) {
  // A 12 x 5 px object growing as 1/R (closing at 30 m/s from 240 m, 30 fps, no noise): each
  // fit (theil_sen, weighted, kalman) and size source reports τ within 25 % of the truth once
  // the window has filled.
  for (int fit = 0; fit < 3; ++fit) {
    for (int src = 0; src < 2; ++src) {
      Params p;
      p.looming.fit = static_cast<LoomingFit>(fit);
      p.looming.size_source = static_cast<SizeSource>(src);
      Tracker tr(p);
      double last_ttc = NAN, true_ttc = NAN;
      for (int k = 0; k < 150; ++k) {
        const double range = 240 - 30.0 * k / 30.0;
        const double s = 800.0 * 2.0 / range;
        std::vector<Detection> d = {Box(300 - s / 2, 200 - s / 5, s, s * 0.4)};
        TrackerInput in;
        in.frame_index = k;
        in.time_s = k / 30.0;
        in.detections = &d;
        in.homography_ok = true;
        const TrackFrame f = tr.Step(in);
        ASSERT_EQ(f.tracks.size(), 1u) << "fit " << fit << " frame " << k;
        last_ttc = f.tracks[0].ttc_s;
        true_ttc = range / 30.0;
      }
      ASSERT_TRUE(std::isfinite(last_ttc)) << "fit " << fit << " source " << src;
      EXPECT_NEAR(last_ttc, true_ttc, 0.25 * true_ttc) << "fit " << fit << " source " << src;
    }
  }
}

}  // namespace
}  // namespace aw
