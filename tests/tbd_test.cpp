// The track-before-detect channel (core/tbd): the small-target filter's response, the rotation
// taken from a homography, and the integration over frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/homography/camera_rotation.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/tbd/small_target_filter.hpp"
#include "core/tbd/tbd.hpp"

namespace {

using aw::Polarity;
using aw::TbdCandidate;
using aw::TbdChannel;
using aw::TbdParams;

// Smooth multi-scale noise (textured ground) of the given size, mean 128 and standard deviation
// about std_gl, from a seeded RNG.
cv::Mat Texture(cv::Size size, double std_gl, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat acc(size, CV_32F, cv::Scalar(0));
  for (int s = 2; s <= 32; s *= 2) {
    cv::Mat small(size.height / s + 2, size.width / s + 2, CV_32F);
    rng.fill(small, cv::RNG::NORMAL, 0, 1);
    cv::Mat big;
    cv::resize(small, big, size, 0, 0, cv::INTER_CUBIC);
    acc += big;
  }
  cv::Scalar mean, sd;
  cv::meanStdDev(acc, mean, sd);
  acc = (acc - mean[0]) * (std_gl / sd[0]) + 128.0;
  cv::Mat out;
  acc.convertTo(out, CV_8U);
  return out;
}

// Adds `contrast` grey levels (negative: darker) to a w x h rectangle with its top-left at p.
void AddTarget(cv::Mat* img, cv::Point p, cv::Size s, int contrast) {
  cv::Mat roi = (*img)(cv::Rect(p, s) & cv::Rect(0, 0, img->cols, img->rows));
  roi.forEach<uint8_t>(
      [&](uint8_t& v, const int*) { v = cv::saturate_cast<uint8_t>(v + contrast); });
}

double CellResponse(const aw::SmallTargetFilter& f, Polarity p, cv::Rect target_px) {
  const int c = f.cell_px();
  double best = 0;
  for (int y = target_px.y / c; y <= (target_px.y + target_px.height - 1) / c; ++y)
    for (int x = target_px.x / c; x <= (target_px.x + target_px.width - 1) / c; ++x)
      best = std::max(best, static_cast<double>(f.pooled(p).at<float>(y, x)));
  return best;
}

TEST(SmallTargetFilter, RespondsToDarkAndBrightTargetsOfSeveralSizesWithTheirPolarity) {
  TbdParams params;
  params.pooling = aw::TbdPooling::kMax;  // a cell's peak, not diluted by the target's size
  const std::vector<cv::Size> sizes = {{2, 2}, {3, 5}, {6, 6}, {27, 5}, {12, 12}, {20, 24}};
  for (const int contrast : {-30, 30}) {
    for (const cv::Size s : sizes) {
      cv::Mat img(240, 320, CV_8U, cv::Scalar(128));
      const cv::Rect target({150, 100}, s);
      AddTarget(&img, target.tl(), s, contrast);
      aw::SmallTargetFilter f;
      f.Run(img, params);
      const Polarity own = contrast < 0 ? Polarity::kDark : Polarity::kBright;
      const Polarity other = contrast < 0 ? Polarity::kBright : Polarity::kDark;
      SCOPED_TRACE(::testing::Message() << s << " contrast " << contrast);
      // Pyramid smoothing costs a target spanning only a few pixels of its level some contrast.
      EXPECT_GE(CellResponse(f, own, target), 0.6 * std::abs(contrast));
      double other_max = 0;
      cv::minMaxLoc(f.pooled(other), nullptr, &other_max);
      EXPECT_LE(other_max, 0.35 * std::abs(contrast));
    }
  }
}

TEST(SmallTargetFilter, IsSilentOnFlatAndLinearGradientBackgrounds) {
  const TbdParams params;
  cv::Mat flat(240, 320, CV_8U, cv::Scalar(90));
  cv::Mat ramp(240, 320, CV_8U);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x)
      ramp.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(20 + 0.5 * x + 0.3 * y);
  for (const cv::Mat* img : {&flat, &ramp}) {
    aw::SmallTargetFilter f;
    f.Run(*img, params);
    const int m = aw::UntrustedBorderCells(params);
    const cv::Rect inner(m, m, f.grid().width - 2 * m, f.grid().height - 2 * m);
    for (const Polarity p : {Polarity::kDark, Polarity::kBright}) {
      double mx = 0;
      cv::minMaxLoc(f.pooled(p)(inner), nullptr, &mx);
      EXPECT_LE(mx, 1.0);  // rounding of the ramp to whole grey levels
    }
  }
}

cv::Matx33d Rotation(double yaw_deg, double pitch_deg, double roll_deg) {
  const double a = yaw_deg * CV_PI / 180, b = pitch_deg * CV_PI / 180, c = roll_deg * CV_PI / 180;
  const cv::Matx33d ry(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(b), -std::sin(b), 0, std::sin(b), std::cos(b));
  const cv::Matx33d rz(std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1);
  return rz * rx * ry;
}

TEST(TbdRotation, RecoversThePureRotationOfARotationHomography) {
  const cv::Size size(640, 480);
  const cv::Matx33d k = aw::IntrinsicsFromFov(size, 60);
  const cv::Matx33d r = Rotation(0.8, -0.4, 0.6);
  const cv::Matx33d h = k * r * k.inv();
  EXPECT_LE(cv::norm(aw::RotationFromHomography(h * 3.0, k, size) - r), 1e-6);
  EXPECT_LE(cv::norm(aw::RotationFromRays(h, k, size) - r), 1e-9);
}

TEST(TbdRotation, KeepsTheGroundsTranslationalParallaxOutOfTheRotation) {
  const cv::Size size(640, 480);
  const cv::Matx33d k = aw::IntrinsicsFromFov(size, 60);
  // Ground 60-200 m below a camera pitched down, flying forward and sideways: H = K (R + t n^T
  // / d) K^-1 with n the ground's normal in camera coordinates (y down, z forward).
  for (const double pitch_deg : {25.0, 40.0}) {
    for (const cv::Vec3d& t :
         {cv::Vec3d(0.3, 0, -1.0), cv::Vec3d(1.0, 0, 0), cv::Vec3d(0, 0, -1)}) {
      for (const cv::Matx33d& r : {Rotation(0.5, 0.3, -0.4), Rotation(0.0, 0.0, 0.0)}) {
        const double p = pitch_deg * CV_PI / 180;
        const cv::Vec3d n(0, std::cos(p), std::sin(p));
        const cv::Matx33d h = k * (r + (t * n.t()) * (1.0 / 60.0)) * k.inv();
        SCOPED_TRACE(::testing::Message() << "pitch " << pitch_deg << " t " << t);
        EXPECT_LE(cv::norm(aw::RotationFromHomography(h, k, size) - r), 1e-6);
        // The ray fit alone takes part of the parallax as rotation.
        EXPECT_GT(cv::norm(aw::RotationFromRays(h, k, size) - r), 1e-4);
      }
    }
  }
}

// A clip of textured ground seen by a camera 60 m above it pitched 40 degrees down, sliding
// sideways `side_m` per frame (3-9 px per frame of ground flow, less towards the top) and
// rotating by `rotation` per frame: frame k is the ground
// texture under G_k = H_k G_{k-1}, H_k = K (R + t n^T / d) K^-1 (the ground's curr_from_prev,
// what the pipeline's homography estimates), plus seeded sensor noise. A target of `contrast`
// grey levels (0 = none) is drawn at target_at[k].
struct Scene {
  cv::Size size{320, 240};
  double side_m = 2.0;
  cv::Matx33d rotation = cv::Matx33d::eye();
  int contrast = -16;
  cv::Size target{4, 4};
  double noise_gl = 2.0;
  double texture_gl = 14.0;  // standard deviation of the ground texture
  uint64_t seed = 5;
};

struct RunStats {
  int frames = 0;
  int hit_frames = 0;             // frames (after warm-up) with a candidate on the target
  int false_cands = 0;            // candidates off the target (after warm-up)
  double first_response = 0;      // the target cells' pooled response on frame 1 (grey levels)
  double clutter_response99 = 0;  // 99th percentile of the pooled response on frame 1
};

std::vector<cv::Matx33d> GroundHomographies(const Scene& sc, int frames) {
  const cv::Matx33d k = aw::IntrinsicsFromFov(sc.size, 60);
  const double pitch = 40 * CV_PI / 180;
  const cv::Vec3d n(0, std::cos(pitch), std::sin(pitch));
  const cv::Vec3d t(sc.side_m, 0, 0);
  const cv::Matx33d h = k * (sc.rotation + (t * n.t()) * (1.0 / 60.0)) * k.inv();
  return std::vector<cv::Matx33d>(frames, h * (1.0 / h(2, 2)));
}

RunStats RunScene(const Scene& sc, const TbdParams& params, int frames, int warmup,
                  const std::vector<cv::Point2d>& target_at, bool homography_ok = true,
                  TbdChannel* ch = nullptr, std::vector<std::vector<TbdCandidate>>* all = nullptr,
                  std::vector<cv::Mat>* rendered = nullptr) {
  const cv::Size margin(700, 300);
  const cv::Mat ground =
      Texture({sc.size.width + 2 * margin.width, sc.size.height + 2 * margin.height}, sc.texture_gl,
              sc.seed);
  const std::vector<cv::Matx33d> h = GroundHomographies(sc, frames);
  cv::Matx33d g(1, 0, -margin.width, 0, 1, -margin.height, 0, 0, 1);  // frame from texture
  cv::RNG rng(sc.seed + 1);
  TbdChannel local;
  if (!ch) ch = &local;
  RunStats st;
  std::vector<TbdCandidate> cands;
  cv::Mat frame, f32, noise(sc.size, CV_32F);
  for (int k = 0; k < frames; ++k) {
    if (k > 0) g = h[k] * g;
    cv::warpPerspective(ground, frame, cv::Mat(g), sc.size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    const cv::Point tl(static_cast<int>(std::lround(target_at[k].x)),
                       static_cast<int>(std::lround(target_at[k].y)));
    if (sc.contrast != 0) AddTarget(&frame, tl, sc.target, sc.contrast);
    rng.fill(noise, cv::RNG::NORMAL, 0, sc.noise_gl);
    frame.convertTo(f32, CV_32F);
    f32 += noise;
    f32.convertTo(frame, CV_8U);
    if (rendered) rendered->push_back(frame.clone());
    ch->Process(frame, h[k], homography_ok, params, &cands);
    if (all) all->push_back(cands);
    const cv::Rect2d truth(tl.x - 2.0, tl.y - 2.0, sc.target.width + 4.0, sc.target.height + 4.0);
    if (k == 0 && sc.contrast != 0) {
      const Polarity pol = sc.contrast < 0 ? Polarity::kDark : Polarity::kBright;
      const cv::Mat& r = ch->filter().pooled(pol);
      st.first_response = CellResponse(ch->filter(), pol, cv::Rect(tl, sc.target));
      std::vector<float> v(r.begin<float>(), r.end<float>());
      std::sort(v.begin(), v.end());
      st.clutter_response99 = v[static_cast<size_t>(0.99 * static_cast<double>(v.size() - 1))];
    }
    if (k < warmup) continue;
    ++st.frames;
    bool hit = false;
    for (const TbdCandidate& c : cands) {
      if (sc.contrast != 0 && truth.contains(c.centre_px))
        hit = true;
      else
        ++st.false_cands;
    }
    st.hit_frames += hit;
  }
  return st;
}

TEST(TbdChannel, RaisesAFaintStationaryTargetOnSlidingGroundThatOneFrameCannotSeparate) {
  const TbdParams params;
  const int frames = 70, warmup = 50;
  const std::vector<cv::Point2d> at(frames, cv::Point2d(152, 152));
  int hits = 0, total = 0, false_cands = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    Scene sc;
    sc.seed = seed;
    const RunStats st = RunScene(sc, params, frames, warmup, at);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " first response " << st.first_response
                                      << " clutter 99% " << st.clutter_response99);
    // On its first frame the target's filter response is no stronger than the clutter's top
    // percent: no threshold on one frame separates it.
    EXPECT_LE(st.first_response, st.clutter_response99);
    hits += st.hit_frames;
    total += st.frames;
    false_cands += st.false_cands;
  }
  EXPECT_GE(hits, 0.75 * total);
  EXPECT_LE(false_cands, 0.25 * total);
}

TEST(TbdChannel, GroundClutterSlidingPastDoesNotAccumulate) {
  const TbdParams params;
  const int frames = 70, warmup = 10;
  const std::vector<cv::Point2d> at(frames, cv::Point2d(152, 152));
  int false_cands = 0, total = 0;
  for (uint64_t seed = 11; seed <= 14; ++seed) {
    Scene sc;
    sc.seed = seed;
    sc.contrast = 0;
    const RunStats st = RunScene(sc, params, frames, warmup, at);
    false_cands += st.false_cands;
    total += st.frames;
  }
  EXPECT_LE(false_cands, 0.25 * total);
}

TEST(TbdChannel, RotationCompensationRaisesATargetFixedInTheWorldAtInfinityOnly) {
  const TbdParams params;
  const int frames = 70, warmup = 50;
  Scene sc;
  sc.rotation = Rotation(0.25, 0.0, 0.15);
  sc.contrast = -14;
  sc.texture_gl = 7;
  const cv::Matx33d k = aw::IntrinsicsFromFov(sc.size, 60);
  // A point at infinity moves by K R K^-1: about 1.5 px per frame here.
  const cv::Matx33d step = k * sc.rotation * k.inv();
  std::vector<cv::Point2d> at_infinity(frames), in_image(frames, cv::Point2d(152, 152));
  cv::Point2d p(70, 140);
  for (int i = 0; i < frames; ++i) {
    at_infinity[i] = p;
    const cv::Vec3d q = step * cv::Vec3d(p.x + 2, p.y + 2, 1);  // the target's centre moves
    p = {q[0] / q[2] - 2, q[1] / q[2] - 2};
  }
  ASSERT_LE(
      cv::norm(aw::RotationFromHomography(GroundHomographies(sc, 1)[0], k, sc.size) - sc.rotation),
      1e-6);
  ASSERT_LT(at_infinity.back().x, 260);
  ASSERT_GT(cv::norm(at_infinity.back() - at_infinity.front()), 60);
  const RunStats world = RunScene(sc, params, frames, warmup, at_infinity);
  const RunStats image = RunScene(sc, params, frames, warmup, in_image);
  EXPECT_GE(world.hit_frames, 0.75 * world.frames);
  EXPECT_LE(image.hit_frames, 0.2 * image.frames);
}

TEST(TbdChannel, IsDeterministic) {
  const TbdParams params;
  const int frames = 60;
  const std::vector<cv::Point2d> at(frames, cv::Point2d(152, 152));
  Scene sc;
  sc.contrast = -20;
  TbdChannel a, b;
  std::vector<std::vector<TbdCandidate>> ca, cb;
  RunScene(sc, params, frames, 0, at, true, &a, &ca);
  RunScene(sc, params, frames, 0, at, true, &b, &cb);
  ASSERT_EQ(ca.size(), cb.size());
  size_t n = 0;
  for (size_t i = 0; i < ca.size(); ++i) {
    ASSERT_EQ(ca[i].size(), cb[i].size());
    for (size_t j = 0; j < ca[i].size(); ++j) {
      EXPECT_EQ(ca[i][j].bbox_px, cb[i][j].bbox_px);
      EXPECT_EQ(ca[i][j].statistic, cb[i][j].statistic);
      ++n;
    }
  }
  EXPECT_GT(n, 0u);
  for (const Polarity p : {Polarity::kDark, Polarity::kBright})
    EXPECT_EQ(cv::norm(a.statistic(p), b.statistic(p), cv::NORM_INF), 0.0);
}

// The pipeline runs the channel after the frame-difference detector only when tbd.enabled, with
// the homography it estimated itself: its candidates are those of a channel fed the same frames
// and homographies, in frame pixels; the frame-difference detections are the same either way.
TEST(TbdPipeline, RunsTheChannelOnlyWhenEnabledAndLeavesTheDetectionsAlone) {
  const int frames = 70, warmup = 50;
  const std::vector<cv::Point2d> at(frames, cv::Point2d(152, 152));
  Scene sc;
  std::vector<cv::Mat> rendered;
  RunScene(sc, TbdParams{}, frames, warmup, at, true, nullptr, nullptr, &rendered);
  ASSERT_EQ(rendered.size(), static_cast<size_t>(frames));
  aw::Params off, on;
  on.tbd.enabled = true;
  ASSERT_TRUE(on.Check().empty());
  aw::Pipeline p_off(off), p_on(on);
  TbdChannel alone;
  std::vector<TbdCandidate> cands;
  const cv::Rect2d truth(at[0].x - 2.0, at[0].y - 2.0, sc.target.width + 4.0,
                         sc.target.height + 4.0);
  int hit_frames = 0, homographies = 0;
  size_t compared = 0;
  for (int k = 0; k < frames; ++k) {
    const cv::Mat& frame = rendered[static_cast<size_t>(k)];
    const aw::FrameResultPtr a = p_off.Process(k, k / 30.0, frame);
    const aw::FrameResultPtr b = p_on.Process(k, k / 30.0, frame);
    EXPECT_FALSE(a->tbd.ran);
    EXPECT_TRUE(a->tbd.detections.empty());
    EXPECT_TRUE(b->tbd.ran);
    ASSERT_EQ(a->detection.detections.size(), b->detection.detections.size()) << "frame " << k;
    for (size_t i = 0; i < a->detection.detections.size(); ++i)
      EXPECT_EQ(a->detection.detections[i].bbox_px, b->detection.detections[i].bbox_px);
    homographies += b->homography.ok;
    alone.Process(frame, b->homography.curr_from_prev, b->homography.ok, on.tbd, &cands);
    ASSERT_EQ(b->tbd.detections.size(), cands.size()) << "frame " << k;
    ASSERT_EQ(b->tbd.statistic.size(), cands.size());
    for (size_t i = 0; i < cands.size(); ++i, ++compared) {
      EXPECT_EQ(b->tbd.detections[i].bbox_px, cands[i].bbox_px);
      EXPECT_EQ(b->tbd.detections[i].centroid_px, cands[i].centre_px);
      EXPECT_EQ(b->tbd.statistic[i], cands[i].statistic);
    }
    if (k < warmup) continue;
    bool hit = false;
    for (const aw::Detection& d : b->tbd.detections) hit = hit || truth.contains(d.centroid_px);
    hit_frames += hit;
  }
  EXPECT_GE(homographies, frames - 2);
  EXPECT_GT(compared, 0u);
  // In frame pixels on the target (not in cells): on it in some of the late frames.
  EXPECT_GE(hit_frames, (frames - warmup) / 4);
}

// Asked for them (the views), the pipeline's results carry the channel's grids: the pooled
// response and the statistic S of the larger polarity per cell, the channel's own values, each
// candidate's statistic on a cell of its box; not asked, no grid (writers do not read them).
TEST(TbdPipeline, KeepsTheResponseAndStatisticGridsOnlyWhenAsked) {
  const int frames = 60;
  const std::vector<cv::Point2d> at(frames, cv::Point2d(152, 152));
  Scene sc;
  std::vector<cv::Mat> rendered;
  RunScene(sc, TbdParams{}, frames, 40, at, true, nullptr, nullptr, &rendered);
  aw::Params on;
  on.tbd.enabled = true;
  aw::Pipeline plain(on), viewed(on);
  viewed.SetKeepTbdMaps(true);
  TbdChannel alone;
  std::vector<TbdCandidate> cands;
  size_t candidates_checked = 0;
  for (int k = 0; k < frames; ++k) {
    const cv::Mat& frame = rendered[static_cast<size_t>(k)];
    const aw::FrameResultPtr a = plain.Process(k, k / 30.0, frame);
    const aw::FrameResultPtr b = viewed.Process(k, k / 30.0, frame);
    EXPECT_TRUE(a->tbd.response_gl.empty());
    EXPECT_TRUE(a->tbd.statistic_map.empty());
    ASSERT_FALSE(b->tbd.response_gl.empty()) << "frame " << k;
    const int cell = on.tbd.cell_px;
    EXPECT_EQ(b->tbd.cell_px, cell);
    EXPECT_EQ(b->tbd.threshold, on.tbd.threshold);
    const cv::Size grid((frame.cols + cell - 1) / cell, (frame.rows + cell - 1) / cell);
    EXPECT_EQ(b->tbd.response_gl.size(), grid);
    EXPECT_EQ(b->tbd.statistic_map.size(), grid);
    alone.Process(frame, b->homography.curr_from_prev, b->homography.ok, on.tbd, &cands);
    cv::Mat response, statistic;
    cv::max(alone.filter().pooled(Polarity::kDark), alone.filter().pooled(Polarity::kBright),
            response);
    cv::max(alone.statistic(Polarity::kDark), alone.statistic(Polarity::kBright), statistic);
    EXPECT_EQ(cv::norm(response, b->tbd.response_gl, cv::NORM_INF), 0.0) << "frame " << k;
    EXPECT_EQ(cv::norm(statistic, b->tbd.statistic_map, cv::NORM_INF), 0.0) << "frame " << k;
    for (size_t i = 0; i < b->tbd.detections.size(); ++i, ++candidates_checked) {
      const cv::Rect2d& box = b->tbd.detections[i].bbox_px;
      const cv::Rect cells(
          static_cast<int>(box.x) / cell, static_cast<int>(box.y) / cell,
          static_cast<int>(box.x + box.width - 1) / cell - static_cast<int>(box.x) / cell + 1,
          static_cast<int>(box.y + box.height - 1) / cell - static_cast<int>(box.y) / cell + 1);
      double hi = 0;
      cv::minMaxLoc(b->tbd.statistic_map(cells & cv::Rect(cv::Point(), grid)), nullptr, &hi);
      EXPECT_GE(hi + 1e-4, b->tbd.statistic[i]) << "frame " << k << " candidate " << i;
    }
  }
  EXPECT_GT(candidates_checked, 0u);
}

TEST(TbdParams, DefaultsPassAndInconsistentSizesAreNamed) {
  std::vector<std::string> errors;
  EXPECT_TRUE(TbdParams{}.Check(&errors));
  TbdParams p;
  p.structuring_px = 6;
  p.cell_px = 6;  // not a multiple of 4 with 3 levels
  EXPECT_FALSE(p.Check(&errors));
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[0].find("tbd.structuring_px"), std::string::npos);
  EXPECT_NE(errors[1].find("tbd.cell_px"), std::string::npos);
}

}  // namespace
