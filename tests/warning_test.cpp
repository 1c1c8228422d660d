// The collision estimate (τ, miss distance and their uncertainties) and the warning decision on
// synthetic box histories: a pinhole projection of constant-velocity encounters with known τ
// and miss, pixel noise, a rotating camera (fed to the filter only through the frame-to-frame
// homographies) and a box clipped by the frame edge.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/eval/warning_replay.hpp"
#include "core/warning/collision.hpp"
#include "test_support.hpp"

namespace {

constexpr double kFps = 30.0;
const cv::Size kFrame(640, 480);

cv::Matx33d RotY(double a) {
  return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
}
cv::Matx33d RotX(double a) {
  return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
}

// A constant-velocity encounter in target sizes (reference frame = the camera's axes at t = 0:
// x right, y down, z forward) seen by a camera that turns (yaw and pitch as functions of t).
struct Scene {
  double p0[3];         // relative position at t = 0 (target sizes)
  double v[3];          // relative velocity (target sizes / s)
  double aspect = 0.5;  // box h / w
  double yaw_rate = 0;  // rad/s
  double wobble = 0;    // amplitude of a pitch and yaw oscillation (rad)
  double pos_noise_px = 1.0;
  double rel_size_noise = 0.05;
  // Share of frames whose detection box is not the target's: fragment_w x its width and
  // fragment_h x its height, placed at random inside it (factors below 1: a fragment of the
  // target) or around it (above 1: the target merged with clutter).
  double fragment_share = 0;
  double fragment_w = 0.45, fragment_h = 0.8;
  // The detection box stops this far inside the frame's edge (px): the difference image's
  // border, where an object entering the frame is not detected.
  double edge_inset_px = 0;

  cv::Matx33d RefFromCam(double t) const {
    return RotY(yaw_rate * t + wobble * std::sin(5.0 * t)) * RotX(wobble * std::sin(3.0 * t));
  }
  cv::Vec3d P(double t) const { return {p0[0] + v[0] * t, p0[1] + v[1] * t, p0[2] + v[2] * t}; }
  double TrueTtc(double t) const {
    const cv::Vec3d p = P(t), vv(v[0], v[1], v[2]);
    return -p.dot(vv) / vv.dot(vv);
  }
  double TrueMiss(double t) const {
    const cv::Vec3d vv(v[0], v[1], v[2]);
    return cv::norm(P(t) + vv * TrueTtc(t));
  }
};

struct Frame {
  double t = 0;
  bool visible = false;
  bool clipped = false;
  cv::Rect2d box;
  cv::Matx33d curr_from_prev = cv::Matx33d::eye();
};

// The box of each frame: pinhole projection, noise, clipping to the frame (a box partly outside
// keeps its part inside; one wholly outside or behind the camera is not visible).
std::vector<Frame> Render(const Scene& sc, double duration_s, const cv::Matx33d& k, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double f_px = k(0, 0), cx_px = k(0, 2), cy_px = k(1, 2);
  std::vector<Frame> out;
  const int n = static_cast<int>(duration_s * kFps);
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.t = i / kFps;
    if (i > 0) {
      const cv::Matx33d curr_from_prev_rot =
          sc.RefFromCam(f.t).t() * sc.RefFromCam(f.t - 1.0 / kFps);
      f.curr_from_prev = k * curr_from_prev_rot * k.inv();
    }
    const cv::Vec3d pc = sc.RefFromCam(f.t).t() * sc.P(f.t);
    if (pc[2] > 0.5) {
      const double s = f_px / pc[2] * (1.0 + sc.rel_size_noise * n01(rng));
      const double w = s / std::sqrt(sc.aspect), h = s * std::sqrt(sc.aspect);
      const double xc = cx_px + f_px * pc[0] / pc[2] + sc.pos_noise_px * n01(rng);
      const double yc = cy_px + f_px * pc[1] / pc[2] + sc.pos_noise_px * n01(rng);
      cv::Rect2d full(xc - 0.5 * w, yc - 0.5 * h, w, h);
      if (sc.fragment_share > 0 && u01(rng) < sc.fragment_share) {
        const double fw = w * sc.fragment_w, fh = h * sc.fragment_h;
        full = cv::Rect2d(full.x + (w - fw) * u01(rng), full.y + (h - fh) * u01(rng), fw, fh);
      }
      const double e = sc.edge_inset_px;
      const cv::Rect2d in = full & cv::Rect2d(e, e, kFrame.width - 2 * e, kFrame.height - 2 * e);
      if (in.area() > 0) {
        f.visible = true;
        f.box = in;
        f.clipped = in.width < full.width - 1e-9 || in.height < full.height - 1e-9;
      }
    }
    out.push_back(f);
  }
  return out;
}

struct Replay {
  std::vector<aw::CollisionEstimate> est;  // per frame (after its update)
  int clipped_frames_measured = 0;
};

Replay ReplayFrames(const std::vector<Frame>& frames, const aw::CollisionParams& p,
                    const cv::Matx33d& k) {
  aw::CollisionFilter filter(p, k, kFrame);
  aw::CameraOrientation orient;
  Replay r;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    if (i > 0) {
      orient.Advance(f.curr_from_prev, k, kFrame);
      filter.Predict(f.t - frames[i - 1].t);
    }
    if (f.visible && filter.Update(f.box, orient.ref_from_cam()) && f.clipped)
      ++r.clipped_frames_measured;
    r.est.push_back(filter.Estimate());
  }
  return r;
}

aw::CollisionParams Defaults() {
  return aw::CollisionParams{};
}

// Collision course: closing at 20 sizes/s from 120 sizes, 0.3 sizes off, camera turning.
Scene HeadOn() {
  Scene s{{0.3, 0.1, 120.0}, {-0.05, 0.0, -20.0}};
  s.yaw_rate = 0.04;
  s.wobble = 0.01;
  return s;
}
// Passing wide: 15 sizes to the side at closest approach.
Scene PassingWide() {
  Scene s{{15.0, -3.0, 120.0}, {0.0, 0.0, -20.0}};
  s.yaw_rate = -0.03;
  s.wobble = 0.01;
  return s;
}
// Crossing in front, 60 sizes ahead.
Scene Crossing() {
  Scene s{{-40.0, 5.0, 60.0}, {15.0, 0.0, 0.0}};
  s.yaw_rate = 0.05;
  s.wobble = 0.01;
  return s;
}
// Receding along the line of sight.
Scene Receding() {
  Scene s{{1.0, 0.5, 20.0}, {0.2, 0.0, 12.0}};
  s.wobble = 0.01;
  return s;
}
// Collision course at the left edge of the frame: the box grows past the edge and is clipped
// for the last part of the approach.
Scene EdgeApproach() {
  Scene s{{-66.0, 9.6, 120.0}, {11.05, -1.6, -20.0}};
  s.wobble = 0.005;
  return s;
}

struct Coverage {
  int trials = 0, tau_within = 0, miss_within = 0;
  int tau_within_1sigma = 0;  // guards against a stated σ inflated to cover anything
};

// Over seeds: is the truth within 3 σ (and within 1 σ) at time check_t_s?
Coverage CheckCoverage(const Scene& sc, double duration_s, double check_t_s, int seeds) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  const aw::CollisionParams p = Defaults();
  Coverage c;
  const size_t at = static_cast<size_t>(std::lround(check_t_s * kFps));
  for (int s = 0; s < seeds; ++s) {
    const std::vector<Frame> frames = Render(sc, duration_s, k, 1000u + static_cast<unsigned>(s));
    const Replay r = ReplayFrames(frames, p, k);
    const aw::CollisionEstimate& e = r.est.at(at);
    if (!e.ok) continue;
    ++c.trials;
    const double t = frames[at].t;
    if (std::abs(e.ttc_s - sc.TrueTtc(t)) <= 3.0 * e.ttc_sigma_s) ++c.tau_within;
    if (std::abs(e.ttc_s - sc.TrueTtc(t)) <= e.ttc_sigma_s) ++c.tau_within_1sigma;
    if (std::abs(e.miss_sizes - sc.TrueMiss(t)) <= 3.0 * e.miss_sigma_sizes) ++c.miss_within;
  }
  return c;
}

void ExpectCoverage(const Coverage& c, int seeds, const std::string& what) {
  EXPECT_EQ(c.trials, seeds) << what << ": the estimate was not ready in every trial";
  EXPECT_GE(c.tau_within, 0.95 * seeds) << what << ": τ within 3 σ";
  EXPECT_GE(c.miss_within, 0.95 * seeds) << what << ": miss within 3 σ";
  EXPECT_GE(c.tau_within_1sigma, 0.4 * seeds) << what << ": τ within 1 σ (σ not inflated)";
}

}  // namespace

TEST(CollisionProbability, MatchesTheClosedFormOfAKnownMissAndAGaussianTau) {
  // Miss certain at 0: P = P(0 <= τ <= H) of a normal τ.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov(0, 0) = 0.5 * 0.5;
  cov(1, 1) = cov(2, 2) = 1e-6;
  const double p = aw::CollisionProbability(Eigen::Vector3d(2.5, 0, 0), cov, 3.0, 1.0);
  const auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  EXPECT_NEAR(p, phi((3.0 - 2.5) / 0.5) - phi(-2.5 / 0.5), 1e-4);
  // τ certain inside the horizon, miss isotropic N(0, σ² I): P = 1 - exp(-M² / 2σ²).
  cov = Eigen::Matrix3d::Identity() * 4.0;
  cov(0, 0) = 1e-8;
  EXPECT_NEAR(aw::CollisionProbability(Eigen::Vector3d(1.0, 0, 0), cov, 3.0, 3.0),
              1.0 - std::exp(-9.0 / 8.0), 1e-4);
  // τ certain beyond the horizon or in the past: 0.
  EXPECT_LT(aw::CollisionProbability(Eigen::Vector3d(4.0, 0, 0), cov, 3.0, 3.0), 1e-9);
  EXPECT_LT(aw::CollisionProbability(Eigen::Vector3d(-1.0, 0, 0), cov, 3.0, 3.0), 1e-9);
}

TEST(CollisionProbability, FallsAsTheMissMeanMovesOutOfTheDisc) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov(0, 0) = 0.01;
  cov(1, 1) = 1.0;
  cov(2, 2) = 0.25;
  cov(1, 2) = cov(2, 1) = 0.2;
  double prev = 2.0;
  for (double mx : {0.0, 1.0, 2.0, 3.0, 4.0, 6.0}) {
    const double p = aw::CollisionProbability(Eigen::Vector3d(2.0, mx, 0.5), cov, 3.0, 2.0);
    EXPECT_LT(p, prev) << "miss mean " << mx;
    prev = p;
  }
  EXPECT_LT(prev, 0.01);
}

TEST(CollisionFilter, RecoversTauAndMissWithinTheirStatedUncertainty) {
  constexpr int kSeeds = 60;
  // Check times: head-on and passing wide at true τ = 2.5 s; crossing 1.5 s into the track;
  // receding 1.5 s in.
  ExpectCoverage(CheckCoverage(HeadOn(), 6.0, 3.5, kSeeds), kSeeds, "head-on");
  ExpectCoverage(CheckCoverage(PassingWide(), 6.0, 3.5, kSeeds), kSeeds, "passing wide");
  ExpectCoverage(CheckCoverage(Crossing(), 3.0, 1.5, kSeeds), kSeeds, "crossing");
  ExpectCoverage(CheckCoverage(Receding(), 3.0, 1.5, kSeeds), kSeeds, "receding");
}

TEST(CollisionFilter, EstimateSharpensAsTheHeadOnTargetCloses) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  const Replay r = ReplayFrames(Render(HeadOn(), 5.8, k, 7u), Defaults(), k);
  const aw::CollisionEstimate& early = r.est.at(45);  // τ 4.5 s
  const aw::CollisionEstimate& late = r.est.at(150);  // τ 1.0 s
  ASSERT_TRUE(early.ok && late.ok);
  EXPECT_LT(late.ttc_sigma_s, early.ttc_sigma_s);
  EXPECT_NEAR(late.ttc_s, 1.0, 0.25);
  EXPECT_LT(late.miss_sizes, 2.0);
}

namespace {

// Per seed the first frame whose decision holds (-1: none), with the paper probability given.
std::vector<int> FirstWarnings(const Scene& sc, double duration_s, int seeds,
                               double paper_probability, int* clipped = nullptr,
                               const aw::CollisionParams& p = Defaults()) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  std::vector<int> first;
  for (int s = 0; s < seeds; ++s) {
    const Replay r =
        ReplayFrames(Render(sc, duration_s, k, 5000u + static_cast<unsigned>(s)), p, k);
    if (clipped) *clipped += r.clipped_frames_measured;
    int f = -1;
    for (size_t i = 0; i < r.est.size() && f < 0; ++i)
      if (aw::CollisionWarns(r.est[i], paper_probability, p)) f = static_cast<int>(i);
    first.push_back(f);
  }
  return first;
}

}  // namespace

TEST(CollisionDecision, WarnsOnTheCollisionCourseBeforeTheHorizonDespiteALowPaperProbability) {
  // 0.3: the paper probability the issue measured on a head-on approach (0.22-0.50).
  constexpr int kSeeds = 40;
  const Scene sc = HeadOn();
  const std::vector<int> first = FirstWarnings(sc, 5.9, kSeeds, 0.3);
  int warned_early = 0;
  for (int f : first) {
    if (f < 0) continue;
    const double tau = sc.TrueTtc(f / kFps);
    EXPECT_LE(tau, Defaults().alert_horizon_s + 0.5) << "warned far before the horizon";
    if (tau >= 1.5) ++warned_early;
  }
  EXPECT_GE(warned_early, 0.95 * kSeeds) << "warned at least 1.5 s before collision";
}

TEST(CollisionDecision, DoesNotWarnOnPassingWideCrossingOrReceding) {
  constexpr int kSeeds = 40;
  const struct {
    const char* name;
    Scene sc;
    double duration_s;
  } cases[] = {{"passing wide", PassingWide(), 6.0},
               {"crossing", Crossing(), 4.5},
               {"receding", Receding(), 4.0}};
  for (const auto& c : cases) {
    const std::vector<int> first = FirstWarnings(c.sc, c.duration_s, kSeeds, 0.7);
    int warned = 0;
    for (int f : first) warned += f >= 0;
    EXPECT_EQ(warned, 0) << c.name;
  }
}

// An aircraft crossing into the frame from its left edge, its detection box stopping 5 px short of
// the edge while it enters: the box grows as more of it comes in, which must not read as
// looming. Within collision.edge_margin_px (6) of the edge the side counts as clipped; with a
// margin of 4 px, inside which the box never comes, the entry reads as a collision course.
TEST(CollisionDecision, AnAircraftEnteringAtTheEdgeIsNotLoomingWhileItsBoxStopsShortOfTheEdge) {
  constexpr int kSeeds = 40;
  // 15 sizes ahead, half of it beyond the left edge (60° field: 8.66 sizes to the edge), crossing
  // at 2.4 sizes/s: about 40 px wide, fully in after some 10 frames.
  Scene sc{{-9.2, 0.5, 15.0}, {2.4, 0.0, 0.0}};
  sc.wobble = 0.005;
  sc.edge_inset_px = 5;
  int warned = 0;
  for (int f : FirstWarnings(sc, 3.0, kSeeds, 0.78)) warned += f >= 0;
  EXPECT_EQ(warned, 0);
  aw::CollisionParams narrow = Defaults();
  narrow.edge_margin_px = 4;
  int warned_narrow = 0;
  for (int f : FirstWarnings(sc, 3.0, kSeeds, 0.78, nullptr, narrow)) warned_narrow += f >= 0;
  EXPECT_GT(warned_narrow, 0) << "the scene does not exercise the margin";
}

TEST(CollisionDecision, JudgesAnApproachWhoseBoxIsClippedByTheFrameEdge) {
  constexpr int kSeeds = 40;
  const Scene sc = EdgeApproach();
  int clipped = 0;
  const std::vector<int> first = FirstWarnings(sc, 5.9, kSeeds, 0.3, &clipped);
  EXPECT_GT(clipped, 10 * kSeeds) << "the scene must clip the box for a good part of the approach";
  int warned = 0;
  for (int f : first) warned += f >= 0 && sc.TrueTtc(f / kFps) >= 1.0;
  EXPECT_GE(warned, 0.95 * kSeeds);
  // And the estimate stays honest on the clipped frames.
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  int within = 0, checked = 0;
  for (int s = 0; s < kSeeds; ++s) {
    const std::vector<Frame> frames = Render(sc, 5.9, k, 9000u + static_cast<unsigned>(s));
    const Replay r = ReplayFrames(frames, Defaults(), k);
    const size_t at = frames.size() - 15;  // true τ 0.5 s, box clipped
    ASSERT_TRUE(frames[at].clipped);
    ++checked;
    within += std::abs(r.est[at].ttc_s - sc.TrueTtc(frames[at].t)) <= 3.0 * r.est[at].ttc_sigma_s;
  }
  EXPECT_GE(within, 0.95 * checked);
}

TEST(CollisionDecision, TheGateKeepsBoxesMergedWithClutterFromReadingAsLooming) {
  // An aircraft passing 12 sizes wide of the camera, closing from 40 sizes, whose detection
  // blob merges with a neighbour on a tenth of the frames (a box 2.4 x as wide and 1.3 x as
  // tall that holds the aircraft's), judged with a miss bound of 10 sizes: without the gate the
  // jumps read as growth.
  constexpr int kSeeds = 40;
  Scene passing{{12.0, -1.0, 40.0}, {0.0, 0.0, -8.0}};
  passing.wobble = 0.01;
  passing.fragment_share = 0.1;
  passing.fragment_w = 2.4;
  passing.fragment_h = 1.3;
  aw::CollisionParams ungated = Defaults();
  ungated.max_miss_sizes = 10;
  ungated.gate_nis_per_dof = 1e6;
  ungated.max_gated_in_row = 0;
  aw::CollisionParams gated = ungated;
  gated.gate_nis_per_dof = 4;
  gated.max_gated_in_row = 3;
  const auto warned = [&](const Scene& sc, double duration_s, const aw::CollisionParams& p,
                          double min_tau_s) {
    int n = 0;
    for (int f : FirstWarnings(sc, duration_s, kSeeds, 0.5, nullptr, p))
      n += f >= 0 && sc.TrueTtc(f / kFps) >= min_tau_s;
    return n;
  };
  const int false_ungated = warned(passing, 3.0, ungated, 0.0);
  const int false_gated = warned(passing, 3.0, gated, 0.0);
  std::printf("passing with merged boxes: %d of %d seeds warn without the gate, %d with it\n",
              false_ungated, kSeeds, false_gated);
  EXPECT_GE(false_ungated, 0.25 * kSeeds) << "the scene must fool the ungated filter";
  EXPECT_LE(false_gated, 0.05 * kSeeds);
  // The gate does not cost the collision course its warning.
  Scene head_on = HeadOn();
  head_on.fragment_share = passing.fragment_share;
  head_on.fragment_w = passing.fragment_w;
  head_on.fragment_h = passing.fragment_h;
  EXPECT_GE(warned(head_on, 5.9, gated, 1.5), 0.95 * kSeeds);
}

// With min_measurements_imminent, an estimate from fewer boxes than min_measurements is used
// only when the collision is due before the rest of the boxes would be: a head-on target first
// seen 0.6 s out is judged after a handful of boxes, one first seen 6 s out still waits for
// min_measurements, and without the rule (imminent = min_measurements) nothing is used early.
TEST(CollisionFilter, AnEstimateFromFewBoxesIsUsedOnlyWhenTheCollisionIsDueBeforeTheRest) {
  constexpr int kSeeds = 40;
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  aw::CollisionParams rule = Defaults(), off = Defaults();
  rule.min_measurements = 20;
  rule.min_measurements_imminent = 5;
  off.min_measurements = off.min_measurements_imminent = 20;
  Scene close = HeadOn();
  close.p0[2] = 12.0;  // 0.6 s from the collision at 20 sizes/s
  int judged_early = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const unsigned u = 3000u + static_cast<unsigned>(seed);
    const Replay near = ReplayFrames(Render(close, 0.55, k, u), rule, k);
    bool early = false;
    for (const aw::CollisionEstimate& e : near.est) {
      if (!e.ok) continue;
      EXPECT_GE(e.measurements, rule.min_measurements_imminent);
      if (e.measurements < rule.min_measurements) {
        early = true;
        EXPECT_LT(e.ttc_s + 2 * e.ttc_sigma_s, (rule.min_measurements - e.measurements) / kFps);
      }
    }
    judged_early += early;
    for (const aw::CollisionEstimate& e : ReplayFrames(Render(close, 0.55, k, u), off, k).est)
      EXPECT_TRUE(!e.ok || e.measurements >= off.min_measurements);
    for (const aw::CollisionEstimate& e : ReplayFrames(Render(HeadOn(), 3.0, k, u), rule, k).est)
      EXPECT_TRUE(!e.ok || e.measurements >= rule.min_measurements) << "far target used early";
  }
  EXPECT_GE(judged_early, 0.9 * kSeeds);
}

TEST(CollisionFilter, TheGateFusesABoxAfterMaxGatedInRowLeftOut) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  aw::CollisionParams p = Defaults();
  p.gate_nis_per_dof = 4;
  p.max_gated_in_row = 2;
  aw::CollisionFilter f(p, k, kFrame);
  const cv::Rect2d small(300, 230, 20, 10), big(290, 225, 40, 20);
  for (int i = 0; i < 10; ++i) {
    if (i > 0) f.Predict(1.0 / kFps);
    ASSERT_TRUE(f.Update(small, cv::Matx33d::eye())) << i;
  }
  // The box doubles: left out twice, then fused.
  f.Predict(1.0 / kFps);
  EXPECT_FALSE(f.Update(big, cv::Matx33d::eye()));
  f.Predict(1.0 / kFps);
  EXPECT_FALSE(f.Update(big, cv::Matx33d::eye()));
  f.Predict(1.0 / kFps);
  EXPECT_TRUE(f.Update(big, cv::Matx33d::eye()));
  EXPECT_EQ(f.Estimate().measurements, 11);
}

TEST(CollisionFilter, IgnoresAClippedBoxBeforeAnyWholeOne) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  // Without the gate: the boxes below jump by 100 px, which the gate would leave out.
  aw::CollisionParams p = Defaults();
  p.max_gated_in_row = 0;
  aw::CollisionFilter f(p, k, kFrame);
  EXPECT_FALSE(f.Update(cv::Rect2d(0, 200, 20, 10), cv::Matx33d::eye()));
  EXPECT_FALSE(f.started());
  EXPECT_TRUE(f.Update(cv::Rect2d(100, 200, 20, 10), cv::Matx33d::eye()));
  EXPECT_TRUE(f.Update(cv::Rect2d(0, 200, 20, 10), cv::Matx33d::eye()));
  // Clipped on both axes: nothing measured.
  EXPECT_FALSE(f.Update(cv::Rect2d(0, 0, 20, 10), cv::Matx33d::eye()));
}

TEST(CollisionParams, CheckNamesAFieldOutOfRange) {
  aw::CollisionParams p;
  std::vector<std::string> errors;
  EXPECT_TRUE(p.Check(&errors));
  p.p_star = 1.5;
  EXPECT_FALSE(p.Check(&errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("collision.p_star"), std::string::npos);
}

TEST(ClippedSides, ASideAtTheWarpedPreviousFrameEdgeIsClipped) {
  // The camera turned: the previous frame's left edge lies at x = 10 in this frame.
  const cv::Matx33d curr_from_prev(1, 0, 10, 0, 1, 0, 0, 0, 1);
  EXPECT_TRUE(aw::FindClippedSides(cv::Rect2d(12, 100, 20, 10), kFrame, 4.0, curr_from_prev).left);
  EXPECT_FALSE(aw::FindClippedSides(cv::Rect2d(12, 100, 20, 10), kFrame, 4.0).left);
  const aw::ClippedSides inside =
      aw::FindClippedSides(cv::Rect2d(20, 100, 20, 10), kFrame, 4.0, curr_from_prev);
  EXPECT_FALSE(inside.Any());
  EXPECT_TRUE(aw::FindClippedSides(cv::Rect2d(600, 470, 38, 8), kFrame, 4.0).bottom);
}

TEST(CollisionFilter, BoxesJitteringMoreThanStatedWidenTheEstimate) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  Scene clean = HeadOn();
  Scene jittery = HeadOn();
  jittery.rel_size_noise = 0.3;
  jittery.pos_noise_px = 3.0;
  int wider = 0;
  constexpr int kSeeds = 20;
  for (int s = 0; s < kSeeds; ++s) {
    const unsigned seed = 300u + static_cast<unsigned>(s);
    const aw::CollisionEstimate c =
        ReplayFrames(Render(clean, 4.0, k, seed), Defaults(), k).est.back();
    aw::CollisionFilter f(Defaults(), k, kFrame);
    aw::CameraOrientation orient;
    const std::vector<Frame> frames = Render(jittery, 4.0, k, seed);
    for (size_t i = 0; i < frames.size(); ++i) {
      if (i > 0) {
        orient.Advance(frames[i].curr_from_prev, k, kFrame);
        f.Predict(frames[i].t - frames[i - 1].t);
      }
      if (frames[i].visible) f.Update(frames[i].box, orient.ref_from_cam());
    }
    EXPECT_GT(f.noise_scale(), 2.0);
    wider += f.Estimate().ttc_sigma_s > 1.5 * c.ttc_sigma_s;
  }
  EXPECT_GE(wider, kSeeds - 1);
}

namespace {

// track_log.csv rows of one track (id 7) from a rendered encounter, every frame detected.
std::vector<aw::TrackLogRow> LogOf(const std::vector<Frame>& frames, double probability) {
  std::vector<aw::TrackLogRow> log;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].visible) continue;
    aw::TrackLogRow r;
    r.frame = static_cast<int>(i) + 1;
    r.id = 7;
    r.detected = true;
    r.box_px = frames[i].box;
    r.probability = probability;
    log.push_back(r);
  }
  return log;
}

std::vector<aw::ReplayFrame> ReplayFramesOf(const std::vector<Frame>& frames) {
  std::vector<aw::ReplayFrame> out;
  for (size_t i = 0; i < frames.size(); ++i)
    out.push_back({static_cast<int>(i) + 1, frames[i].t, frames[i].curr_from_prev});
  return out;
}

}  // namespace

TEST(WarningReplay, WarnsOnceAndOnlyWhileTheTrackIsShown) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(kFrame, 60.0);
  const std::vector<Frame> frames = Render(HeadOn(), 5.8, k, 11u);
  const std::vector<aw::TrackLogRow> log = LogOf(frames, 0.3);
  // Shown only from frame 120 (true τ 2.0 s) on.
  std::set<std::pair<int, int>> shown;
  for (const aw::TrackLogRow& r : log)
    if (r.frame >= 120) shown.insert({r.frame, r.id});
  const aw::CollisionReplay rep =
      aw::ReplayCollisionDecision(ReplayFramesOf(frames), log, shown, Defaults(), kFrame, kFps);
  ASSERT_EQ(rep.events.warnings.size(), 1u);
  EXPECT_EQ(rep.events.warnings[0].track_id, 7);
  EXPECT_GE(rep.events.warnings[0].frame, 120);
  EXPECT_LE(rep.events.warnings[0].frame, 125);
  ASSERT_EQ(rep.rows.size(), log.size());
  bool held_before_shown = false;
  for (const aw::CollisionLogRow& r : rep.rows) {
    if (r.frame >= 120) continue;
    EXPECT_FALSE(r.warns) << "frame " << r.frame;
    held_before_shown = held_before_shown || (r.estimate.ok && r.p_warn >= Defaults().p_star);
  }
  EXPECT_TRUE(held_before_shown) << "the scene must test the shown rule";
}

TEST(WarningReplay, ReadTrackLogNamesTheFileAndLineOfAMalformedRow) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "warning_test_bad_track_log.csv").string();
  {
    std::ofstream out(path);
    out << "frame,id,state,detected,x,y,w,h,probability,warning,warning_blocked_by\n"
        << "1,3,tentative,1,10,20,5,5,0.5,0,shown\n"
        << "2,3,confirmed,1,ten,20,5,5,0.5,0,\n";
  }
  try {
    aw::ReadTrackLog(path);
    ADD_FAILURE() << "no error";
  } catch (const aw::Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(EvalWarningCli, ScoresBothDecisionsOnTheHeadOnFixture) {
  const aw::test::TempDir tmp("eval_warning");
  const std::string fixture =
      aw::test::TestDataDir() + "/data/track_scenarios/paper_head_on_circle";
  const aw::test::CommandResult tr =
      aw::test::RunAerowatch("track x --from-detect " + aw::test::ShellQuote(fixture) + " --out " +
                             aw::test::ShellQuote(tmp / "run") + " --log");
  ASSERT_EQ(tr.exit_code, 0) << tr.output;
  const aw::test::CommandResult ev = aw::test::RunAerowatch(
      "eval-warning --run " + aw::test::ShellQuote(tmp / "run") + " --gt " +
      aw::test::ShellQuote(fixture) + " --json " + aw::test::ShellQuote(tmp / "ew.json"));
  ASSERT_EQ(ev.exit_code, 0) << ev.output;
  std::ifstream in(tmp / "ew.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* d : {"today", "collision"}) {
    EXPECT_EQ(j[d]["approaching"], 1) << d;
    EXPECT_EQ(j[d]["approaching_warned"], 1) << d;
    EXPECT_EQ(j[d]["false_warnings"], 0) << d;
    EXPECT_GT(j[d]["objects"][0]["lead_s"].get<double>(), 1.5) << d;
  }
}

TEST(EvalWarningCli, RejectsARunFolderWithoutATrackLog) {
  const aw::test::TempDir tmp("eval_warning_bad");
  const std::string fixture = aw::test::TestDataDir() + "/data/track_scenarios/bird_only";
  const aw::test::CommandResult ev =
      aw::test::RunAerowatch("eval-warning --run " + aw::test::ShellQuote(tmp.path()) + " --gt " +
                             aw::test::ShellQuote(fixture));
  EXPECT_EQ(ev.exit_code, 4) << ev.output;
  EXPECT_NE(ev.output.find("no track_log.csv"), std::string::npos) << ev.output;
}
