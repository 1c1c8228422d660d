// The temporal-support stage (core/support/temporal_support.hpp) on synthetic detection lists:
// a detection fixed on the ground under a moving camera survives, one-frame noise does not, the
// M-of-N window boundary, and a frame without a usable homography restarts the window.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/params/params.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/support/temporal_support.hpp"

namespace aw {
namespace {

Detection Box(cv::Point2d centre, double side = 4.0) {
  Detection d;
  d.bbox_px = cv::Rect2d(centre.x - side / 2, centre.y - side / 2, side, side);
  d.area_px = side * side;
  d.centroid_px = centre;
  return d;
}

cv::Point2d Apply(const cv::Matx33d& h, cv::Point2d p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

// Camera motion of frame k: a turn (rotation about the image centre), a pan of 6 px right and
// 4 px up per frame and a slight zoom and perspective term, so every ground point moves 5-9 px a
// frame: far beyond the match gate without compensation.
cv::Matx33d CameraMotion(int k) {
  const double a = 0.01 + 0.002 * (k % 3);
  const double s = 1.0 + 0.004 * ((k % 2) ? 1 : -1);
  const cv::Matx33d to_centre(1, 0, -320, 0, 1, -240, 0, 0, 1);
  const cv::Matx33d rot(s * std::cos(a), -s * std::sin(a), 0, s * std::sin(a), s * std::cos(a), 0,
                        1e-6, -2e-6, 1);
  const cv::Matx33d back(1, 0, 320 + 6, 0, 1, 240 - 4, 0, 0, 1);
  return back * rot * to_centre;
}

SupportParams On(int window_frames, int min_hits, double radius_px = 2.0) {
  SupportParams p;
  p.enabled = true;
  p.window_frames = window_frames;
  p.min_hits = min_hits;
  p.radius_px = radius_px;
  return p;
}

TEST(TemporalSupport, GroundFixedDetectionUnderAMovingCameraIsConfirmed) {
  TemporalSupport support(On(3, 2));
  TemporalSupport identity(On(3, 2));  // fed the same boxes without the camera motion
  cv::Point2d p(200, 300);             // a point on the ground, current-frame pixels
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0.0, 0.4);  // detector's centre noise, px
  for (int k = 0; k < 40; ++k) {
    const cv::Matx33d h = k == 0 ? cv::Matx33d::eye() : CameraMotion(k);
    if (k > 0) p = Apply(h, p);
    const std::vector<Detection> raw = {Box(p + cv::Point2d(jitter(rng), jitter(rng)))};
    const SupportFrame f = support.Step(raw, h, k > 0);
    const SupportFrame g = identity.Step(raw, cv::Matx33d::eye(), k > 0);
    ASSERT_EQ(f.hits.size(), 1u);
    EXPECT_EQ(f.hits[0], std::min(k + 1, 3)) << "frame " << k;
    EXPECT_EQ(f.confirmed[0] != 0, k >= 1) << "frame " << k;
    EXPECT_EQ(f.confirmed_detections.size(), k >= 1 ? 1u : 0u);
    if (k >= 1) {
      EXPECT_EQ(f.confirmed_detections[0].bbox_px, raw[0].bbox_px);
      EXPECT_EQ(g.hits[0], 1) << "frame " << k << ": uncompensated, the place moved away";
    }
  }
}

TEST(TemporalSupport, OneFrameNoiseIsNotConfirmedAndAMovingTargetIs) {
  TemporalSupport support(On(3, 2));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(10, 630), y(10, 470);
  cv::Point2d target(100, 100);  // moves 1.5 px a frame against the ground
  int noise = 0, noise_confirmed = 0, target_confirmed = 0;
  const int frames = 100;
  for (int k = 0; k < frames; ++k) {
    const cv::Matx33d h = k == 0 ? cv::Matx33d::eye() : CameraMotion(k);
    if (k > 0) target = Apply(h, target) + cv::Point2d(1.5, 0.5);
    std::vector<Detection> raw;
    for (int i = 0; i < 5; ++i) raw.push_back(Box({x(rng), y(rng)}, 3.0));
    raw.push_back(Box(target, 5.0));
    const SupportFrame f = support.Step(raw, h, k > 0);
    ASSERT_EQ(f.confirmed.size(), raw.size());
    for (size_t i = 0; i + 1 < raw.size(); ++i) {
      ++noise;
      noise_confirmed += f.confirmed[i];
    }
    target_confirmed += f.confirmed.back();
  }
  // Chance of a noise box within the ~4-5 px gate of one of the 12 boxes of the two frames
  // before: about 12 x pi x 4.5^2 / (620 x 460) = 0.27 %; 500 noise boxes expect ~1.4.
  EXPECT_LE(noise_confirmed, 5) << "of " << noise;
  EXPECT_EQ(target_confirmed, frames - 1);  // every frame but its first
}

TEST(TemporalSupport, MofNWindowBoundary) {
  const cv::Matx33d id = cv::Matx33d::eye();
  const std::vector<Detection> one = {Box({50, 50})}, none;
  {
    // M = 2, N = 3: a gap of one frame is bridged (frame 0 is still in frame 2's window) ...
    TemporalSupport s(On(3, 2));
    EXPECT_EQ(s.Step(one, id, true).hits[0], 1);
    s.Step(none, id, true);
    const SupportFrame f = s.Step(one, id, true);
    EXPECT_EQ(f.hits[0], 2);
    EXPECT_EQ(f.confirmed[0], 1);
  }
  {
    // ... a gap of two is not (frame 0 has left frame 3's window).
    TemporalSupport s(On(3, 2));
    s.Step(one, id, true);
    s.Step(none, id, true);
    s.Step(none, id, true);
    const SupportFrame f = s.Step(one, id, true);
    EXPECT_EQ(f.hits[0], 1);
    EXPECT_EQ(f.confirmed[0], 0);
  }
  {
    // M = N = 3: confirmed from the third consecutive frame on, not before; a frame's several
    // matches in one earlier frame count once.
    TemporalSupport s(On(3, 3));
    const std::vector<Detection> pair = {Box({50, 50}), Box({51, 50})};
    EXPECT_EQ(s.Step(pair, id, true).confirmed, (std::vector<std::uint8_t>{0, 0}));
    const SupportFrame f1 = s.Step(one, id, true);
    EXPECT_EQ(f1.hits[0], 2);
    EXPECT_EQ(f1.confirmed[0], 0);
    const SupportFrame f2 = s.Step(one, id, true);
    EXPECT_EQ(f2.hits[0], 3);
    EXPECT_EQ(f2.confirmed[0], 1);
  }
  {
    // The gate: radius_px per frame of gap plus size_slack x the larger side.
    SupportParams p = On(3, 2, 2.0);
    p.size_slack = 0.5;  // 4 px boxes: gate 2 + 2 = 4 px at a gap of one frame, 6 at two
    TemporalSupport s(p);
    s.Step(one, id, true);
    EXPECT_EQ(s.Step({Box({53.9, 50})}, id, true).hits[0], 2);  // 3.9 px from frame 0's
    TemporalSupport t(p);
    t.Step(one, id, true);
    EXPECT_EQ(t.Step({Box({54.2, 50})}, id, true).hits[0], 1);  // 4.2 px: outside
    TemporalSupport u(p);
    u.Step(one, id, true);
    u.Step(none, id, true);
    EXPECT_EQ(u.Step({Box({55.8, 50})}, id, true).hits[0], 2);  // gap 2: gate 6 px
  }
}

TEST(TemporalSupport, FrameWithoutHomographyRestartsTheWindow) {
  const cv::Matx33d id = cv::Matx33d::eye();
  const std::vector<Detection> one = {Box({80, 60})}, none;
  TemporalSupport s(On(3, 2));
  s.Step(one, id, true);
  EXPECT_EQ(s.Step(one, id, true).confirmed[0], 1);
  // Frame 2 is flagged (its detection stage did not run): earlier frames cannot be carried.
  const SupportFrame flagged = s.Step(none, id, false);
  EXPECT_TRUE(flagged.window_restarted);
  EXPECT_TRUE(flagged.confirmed_detections.empty());
  const SupportFrame after = s.Step(one, id, true);
  EXPECT_FALSE(after.window_restarted);
  EXPECT_EQ(after.hits[0], 1);  // frames 0 and 1 are forgotten
  EXPECT_EQ(after.confirmed[0], 0);
  EXPECT_EQ(s.Step(one, id, true).confirmed[0], 1);
  // A flagged frame's own detections (a reader fed them anyway) are remembered for the next.
  TemporalSupport t(On(3, 2));
  t.Step(one, id, true);
  EXPECT_EQ(t.Step(one, id, false).hits[0], 1);
  EXPECT_EQ(t.Step(one, id, true).hits[0], 2);
  // A homography that sends the remembered place behind the camera drops it, no crash.
  TemporalSupport u(On(3, 2));
  u.Step(one, id, true);
  const cv::Matx33d behind(1, 0, 0, 0, 1, 0, -0.1, 0, 1);  // w = 1 - 0.1 x 80 < 0
  EXPECT_EQ(u.Step(one, behind, true).hits[0], 1);
}

TEST(TemporalSupport, DisabledConfirmsEveryDetectionAndStillCountsHits) {
  SupportParams off;
  off.enabled = false;  // the paper
  TemporalSupport s(off);
  const std::vector<Detection> one = {Box({10, 10})};
  const SupportFrame f0 = s.Step(one, cv::Matx33d::eye(), false);
  EXPECT_EQ(f0.confirmed[0], 1);
  EXPECT_FALSE(f0.enabled);
  const SupportFrame f1 = s.Step(one, cv::Matx33d::eye(), true);
  EXPECT_EQ(f1.hits[0], 2);
  EXPECT_EQ(f1.confirmed_detections.size(), 1u);
}

TEST(TemporalSupport, ParamsSitBetweenDetectAndTrackAndAreChecked) {
  const std::vector<std::string>& stages = ParamStages();
  const auto at = [&](const char* name) {
    return std::find(stages.begin(), stages.end(), name) - stages.begin();
  };
  EXPECT_EQ(at("support"), at("detect") + 1);
  EXPECT_EQ(at("track"), at("support") + 1);
  ASSERT_NE(FindParam("support.window_frames"), nullptr);
  Params p;
  p.support.window_frames = 2;
  p.support.min_hits = 3;
  const std::vector<std::string> errors = p.Check();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("support.min_hits"), std::string::npos);
}

TEST(TemporalSupport, FramesCsvKeepsTheRawCount) {
  FrameRow row;
  row.frame_index = 4;
  row.detections = 2;
  row.raw_detections = 7;
  const std::string text = std::string(kFramesCsvHeader) + "\n" + FormatFrameRow(row) + "\n";
  const CsvTable t = ParseCsvTable(text, "frames.csv");
  ASSERT_GE(t.Column("raw_detections"), 0);
  EXPECT_EQ(t.rows[0][static_cast<size_t>(t.Column("raw_detections"))], 7);
  EXPECT_EQ(t.rows[0][static_cast<size_t>(t.Column("detections"))], 2);
  // SummarizeFrame: confirmed from the support slot, raw from the detection stage.
  FrameResult r;
  r.detection.detections = {Box({1, 1}), Box({9, 9}), Box({20, 20})};
  EXPECT_EQ(SummarizeFrame(r).detections, 3);
  auto sf = std::make_shared<SupportFrame>();
  sf->confirmed_detections = {Box({9, 9})};
  r.support = sf;
  EXPECT_EQ(SummarizeFrame(r).detections, 1);
  EXPECT_EQ(SummarizeFrame(r).raw_detections, 3);
}

}  // namespace
}  // namespace aw
