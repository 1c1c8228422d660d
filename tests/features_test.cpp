#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/features/feature_tracker.hpp"
#include "tests/detect_scene.hpp"

namespace aw {
namespace {

cv::Mat Shift(const cv::Mat& src, double dx, double dy) {
  cv::Mat out;
  const cv::Matx23d m(1, 0, dx, 0, 1, dy);
  cv::warpAffine(src, out, cv::Mat(m), src.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(FeatureTracker, TracksATranslationAccuratelyAndRecordsTheFlow) {
  const cv::Mat tex = test::MakeGroundTexture({320, 240}, 3);
  FeatureParams p;
  FeatureTracker t;
  FeatureFrame f;
  StageTimings tm;
  t.Process(tex, p, &f, &tm);
  EXPECT_TRUE(f.kept_curr_px.empty());
  EXPECT_GE(static_cast<int>(f.new_px.size()), 4 * p.min_per_quadrant);
  const cv::Mat next = Shift(tex, 3.5, -2.25);
  t.Process(next, p, &f, &tm);
  ASSERT_GT(f.kept_curr_px.size(), 100u);
  ASSERT_EQ(f.kept_curr_px.size(), f.kept_prev_px.size());
  size_t good = 0;
  for (size_t i = 0; i < f.kept_curr_px.size(); ++i) {
    const cv::Point2f d = f.kept_curr_px[i] - f.kept_prev_px[i];
    if (std::abs(d.x - 3.5) < 0.1 && std::abs(d.y + 2.25) < 0.1) ++good;
  }
  // Sub-pixel accuracy for nearly all; a few sit on straight edges (aperture problem).
  EXPECT_GE(good, f.kept_curr_px.size() * 95 / 100);
}

// A 12 % exposure change between two frames biases LK's flow; normalising the brightness
// before LK (lk_gain_normalize) brings it back to the accuracy of an unchanged exposure.
double MeanFlowErrorUnderGain(bool normalize, double gain) {
  const cv::Mat tex = test::MakeGroundTexture({320, 240}, 3);
  FeatureParams p;
  p.lk_gain_normalize = normalize;
  FeatureTracker t;
  FeatureFrame f;
  StageTimings tm;
  t.Process(tex, p, &f, &tm);
  cv::Mat next;
  Shift(tex, 2.5, 1.25).convertTo(next, CV_8U, gain);
  t.Process(next, p, &f, &tm);
  EXPECT_GT(f.kept_curr_px.size(), 100u);
  double sum = 0;
  for (size_t i = 0; i < f.kept_curr_px.size(); ++i) {
    const cv::Point2f d = f.kept_curr_px[i] - f.kept_prev_px[i];
    sum += std::hypot(d.x - 2.5, d.y - 1.25);
  }
  return f.kept_curr_px.empty() ? 1e9 : sum / static_cast<double>(f.kept_curr_px.size());
}

TEST(FeatureTracker, BrightnessNormalisationRemovesTheFlowBiasOfAGainChange) {
  const double same = MeanFlowErrorUnderGain(true, 1.0);
  const double raw = MeanFlowErrorUnderGain(false, 0.88);
  const double normalized = MeanFlowErrorUnderGain(true, 0.88);
  EXPECT_LT(normalized, 1.5 * same + 0.02);
  EXPECT_GT(raw, 2 * normalized);
}

TEST(FeatureTracker, ReplenishesOnlyTheStarvedQuadrant) {
  // Frame 1: the top-left quadrant is uniform (no corners); frame 2 shows texture there.
  const cv::Mat tex = test::MakeGroundTexture({320, 240}, 4);
  cv::Mat first = tex.clone();
  first(cv::Rect(0, 0, 180, 140)).setTo(128);
  FeatureParams p;
  p.target_total = 200;
  p.min_per_quadrant = 20;
  p.replenish_fraction = 0.5;  // the frame as a whole is not low: only the starved rule acts
  FeatureTracker t;
  FeatureFrame f;
  t.Process(first, p, &f, nullptr);
  EXPECT_EQ(f.per_quadrant[0], 0);
  for (int q = 1; q < 4; ++q) EXPECT_GE(f.per_quadrant[static_cast<size_t>(q)], p.min_per_quadrant);
  t.Process(tex, p, &f, nullptr);
  EXPECT_EQ(f.replenished_quadrants, 1u) << "only quadrant 0 is starved";
  const QuadrantLayout layout = QuadrantLayout::For(tex.size(), p.border_margin_px);
  ASSERT_FALSE(f.new_px.empty());
  for (const cv::Point2f& n : f.new_px) EXPECT_EQ(layout.QuadrantOf(n), 0);
  EXPECT_GE(f.per_quadrant[0], p.min_per_quadrant);
}

TEST(FeatureTracker, SearchesAStarvedQuadrantEveryFrame) {
  // The top-left quadrant is uniform sky in every frame; the rest is textured ground.
  cv::Mat tex = test::MakeGroundTexture({320, 240}, 4);
  tex(cv::Rect(0, 0, 175, 135)).setTo(150);
  FeatureParams p;
  FeatureTracker t;
  FeatureFrame f;
  for (int k = 0; k < 4; ++k) {
    t.Process(tex, p, &f, nullptr);
    EXPECT_LT(f.per_quadrant[0], p.min_per_quadrant);
    EXPECT_TRUE(f.replenished_quadrants & 1u) << "frame " << k;
  }
}

TEST(FeatureTracker, DiscardsFeaturesEnteringTheBorderMargin) {
  const cv::Mat tex = test::MakeGroundTexture({480, 360}, 5);
  FeatureParams p;
  FeatureTracker t;
  FeatureFrame f;
  // Pan so the scene moves 6 px left per frame: features near the left edge cross the margin.
  cv::Mat base = tex(cv::Rect(0, 0, 320, 240)).clone();
  t.Process(base, p, &f, nullptr);
  int border = 0;
  for (int k = 1; k <= 5; ++k) {
    cv::Mat frame = tex(cv::Rect(6 * k, 0, 320, 240)).clone();
    t.Process(frame, p, &f, nullptr);
    const QuadrantLayout layout = QuadrantLayout::For(frame.size(), p.border_margin_px);
    for (const auto& d : f.discarded) {
      if (d.reason != DiscardReason::kBorder) continue;
      ++border;
      EXPECT_LT(layout.QuadrantOf(d.curr_px), 0);
      EXPECT_LT(d.curr_px.x, p.border_margin_px + 1.0f);
    }
    for (const auto& c : f.kept_curr_px) EXPECT_GE(layout.QuadrantOf(c), 0);
    int total = 0;
    for (int c : f.per_quadrant) total += c;
    EXPECT_EQ(total, f.total());
  }
  EXPECT_GT(border, 5);
}

void ExpectOccluderFeaturesDropped(const FeatureParams& p);

TEST(FeatureTracker, ForwardBackwardCheckDropsFeaturesOnAnOccluder) {
  // Also with a back-track that searches fewer pyramid levels, or with a smaller window, than
  // the forward one.
  for (int fb_levels : {0, 1, 3})
    for (int fb_window : {21, 11}) {
      SCOPED_TRACE(testing::Message()
                   << "fb_levels " << fb_levels << ", fb_window_px " << fb_window);
      FeatureParams p;
      p.fb_levels = fb_levels;
      p.fb_window_px = fb_window;
      ExpectOccluderFeaturesDropped(p);
    }
}

void ExpectOccluderFeaturesDropped(const FeatureParams& p) {
  const cv::Mat tex = test::MakeGroundTexture({320, 240}, 6);
  FeatureTracker t;
  FeatureFrame f;
  t.Process(tex, p, &f, nullptr);
  // A different texture replaces the centre: features there cannot be tracked consistently.
  cv::Mat next = tex.clone();
  test::MakeGroundTexture({120, 100}, 99).copyTo(next(cv::Rect(100, 70, 120, 100)));
  t.Process(next, p, &f, nullptr);
  // Features well inside the replaced patch (farther than the LK half-window from its edge).
  const cv::Rect inner(112, 82, 96, 76);
  int dropped_inside = 0, kept_inside = 0;
  for (const auto& d : f.discarded)
    if (inner.contains(d.prev_px) &&
        (d.reason == DiscardReason::kForwardBackward || d.reason == DiscardReason::kLost))
      ++dropped_inside;
  for (const auto& k : f.kept_prev_px) kept_inside += inner.contains(k) ? 1 : 0;
  EXPECT_GT(dropped_inside, 3);
  EXPECT_GE(dropped_inside, 4 * kept_inside);
}

// The tracker back-tracks only the features the forward pass kept, over fb_levels pyramid
// levels; with guided flow off (lk_guide_features 0) its verdicts must equal tracking every feature
// forward and back with OpenCV directly. The scene pans 30 px left (features near the left edge
// leave the frame and are lost) and an occluder replaces the centre (forward-backward failures), so
// all three verdicts occur.
TEST(FeatureTracker, BackTrackOfTheKeptFeaturesMatchesTrackingEveryFeatureBack) {
  const cv::Mat tex = test::MakeGroundTexture({400, 240}, 12);
  const cv::Mat first = tex(cv::Rect(0, 0, 320, 240)).clone();
  cv::Mat second = tex(cv::Rect(30, 0, 320, 240)).clone();
  test::MakeGroundTexture({110, 90}, 77).copyTo(second(cv::Rect(110, 75, 110, 90)));
  for (int fb_levels : {0, 1, 3}) {
    SCOPED_TRACE(fb_levels);
    FeatureParams p;
    p.fb_levels = fb_levels;
    p.lk_guide_features = 0;      // off: every feature over all levels, as OpenCV below
    p.lk_gain_normalize = false;  // the reference below builds its pyramids of the raw frames
    p.border_margin_px = 4;       // features close to the edge, to be lost when it scrolls out
    FeatureTracker t;
    FeatureFrame f;
    t.Process(first, p, &f, nullptr);
    const std::vector<cv::Point2f> start = t.points();
    ASSERT_GT(start.size(), 100u);
    t.Process(second, p, &f, nullptr);

    const cv::Size win(p.lk_window_px, p.lk_window_px);
    const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, p.lk_iterations,
                                p.lk_epsilon_px);
    std::vector<cv::Mat> pyr0, pyr1;
    cv::buildOpticalFlowPyramid(first, pyr0, win, p.lk_levels, true, cv::BORDER_REFLECT_101,
                                cv::BORDER_CONSTANT, true);
    cv::buildOpticalFlowPyramid(second, pyr1, win, p.lk_levels, true, cv::BORDER_REFLECT_101,
                                cv::BORDER_CONSTANT, true);
    std::vector<cv::Point2f> fwd, back = start;
    std::vector<unsigned char> st, back_st;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(pyr0, pyr1, start, fwd, st, err, win, p.lk_levels, crit);
    cv::calcOpticalFlowPyrLK(pyr1, pyr0, fwd, back, back_st, err, win, p.fb_levels, crit,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    const QuadrantLayout layout = QuadrantLayout::For(second.size(), p.border_margin_px);
    std::vector<cv::Point2f> kept;
    int lost = 0, fb_dropped = 0;
    for (size_t i = 0; i < start.size(); ++i) {
      const cv::Point2f d = back[i] - start[i];
      if (!st[i] || !std::isfinite(fwd[i].x) || !std::isfinite(fwd[i].y)) {
        ++lost;
      } else if (!back_st[i] || !(std::hypot(d.x, d.y) <= p.fb_max_error_px)) {
        ++fb_dropped;
      } else if (layout.QuadrantOf(fwd[i]) >= 0) {
        kept.push_back(fwd[i]);
      }
    }
    ASSERT_GT(lost, 0) << "the scene must make the forward pass lose features";
    ASSERT_GT(fb_dropped, 0) << "and make the back-track reject some";
    int t_lost = 0, t_fb = 0;
    for (const auto& d : f.discarded) {
      t_lost += d.reason == DiscardReason::kLost ? 1 : 0;
      t_fb += d.reason == DiscardReason::kForwardBackward ? 1 : 0;
    }
    EXPECT_EQ(t_lost, lost);
    EXPECT_EQ(t_fb, fb_dropped);
    ASSERT_EQ(f.kept_curr_px.size(), kept.size());
    for (size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(f.kept_curr_px[i], kept[i]) << i;
  }
}

// Guided flow (lk_guide_features): the guides' homography predicts the other features, which
// are searched over fewer levels; on a frame pair related by a known homography they must land
// where it says, as accurately as the full search does.
TEST(FeatureTracker, GuidedFlowTracksAKnownHomographyAsAccuratelyAsTheFullSearch) {
  const cv::Mat first = test::MakeGroundTexture({480, 360}, 21);
  // 0.8 degrees of roll, 1.5 % zoom and 14 px of pan (the base level alone could not find it).
  const double a = 0.8 * CV_PI / 180, s = 1.015;
  const cv::Matx33d h(s * std::cos(a), -s * std::sin(a), 14, s * std::sin(a), s * std::cos(a), -9,
                      0, 0, 1);
  cv::Mat second;
  cv::warpPerspective(first, second, cv::Mat(h), first.size(), cv::INTER_LINEAR,
                      cv::BORDER_REFLECT);
  auto run = [&](int guides, int levels, FeatureTracker::FlowStats* stats, int window = 21) {
    FeatureParams p;
    p.lk_guide_features = guides;
    p.lk_guided_levels = levels;
    p.lk_guided_window_px = window;
    p.fb_window_px = window;
    FeatureTracker t;
    FeatureFrame f;
    t.Process(first, p, &f, nullptr);
    t.Process(second, p, &f, nullptr);
    *stats = f.flow;
    int good = 0;
    for (size_t i = 0; i < f.kept_curr_px.size(); ++i) {
      const cv::Point2f q = f.kept_prev_px[i];
      const cv::Vec3d e = h * cv::Vec3d(q.x, q.y, 1);
      if (std::hypot(f.kept_curr_px[i].x - e[0] / e[2], f.kept_curr_px[i].y - e[1] / e[2]) < 0.2)
        ++good;
    }
    return good;
  };
  FeatureTracker::FlowStats full_stats, stats;
  const int full = run(0, 1, &full_stats);
  EXPECT_FALSE(full_stats.predicted);
  EXPECT_EQ(full_stats.guided, 0);
  ASSERT_GT(full, 150);
  // Also with an 11 px window for the search from the prediction and for the back-track: the
  // prediction is close enough for it, and the features are as accurate (within 0.2 px).
  for (int levels : {0, 1})
    for (int window : {21, 11}) {
      SCOPED_TRACE(testing::Message() << "levels " << levels << ", window " << window);
      const int guided = run(32, levels, &stats, window);
      EXPECT_TRUE(stats.predicted);
      EXPECT_EQ(stats.guides, 32);
      EXPECT_GT(stats.guided, 150);
      EXPECT_LT(stats.retried, stats.guided / 20);
      EXPECT_GE(guided, full * 97 / 100);
    }
}

// A region moving unlike the rest (a large object, parallax) is predicted wrongly by the
// guides' homography; its features must be searched again over all levels and found.
TEST(FeatureTracker, GuidedFlowSearchesAgainTheFeaturesThePredictionMisses) {
  const cv::Mat ground = test::MakeGroundTexture({560, 400}, 31);
  const cv::Mat object = test::MakeGroundTexture({260, 200}, 32);
  const cv::Rect region(280, 90, 150, 150);  // moves 30 px right; the rest 3 px right, 2 down
  cv::Mat first = ground(cv::Rect(20, 20, 480, 320)).clone();
  cv::Mat second = ground(cv::Rect(17, 18, 480, 320)).clone();
  object(cv::Rect(50, 20, region.width, region.height)).copyTo(first(region));
  object(cv::Rect(20, 20, region.width, region.height)).copyTo(second(region));
  // Starts whose window stays on the object in both frames.
  const cv::Rect inner(region.x + 12, region.y + 16, region.width - 54, region.height - 32);
  auto run = [&](int guides, int fb_levels, FeatureTracker::FlowStats* stats, int window = 21) {
    FeatureParams p;
    p.lk_guide_features = guides;
    p.fb_levels = fb_levels;
    p.lk_guided_levels = 0;  // the prediction misses by 27 px, beyond a 21 px window
    p.lk_guided_window_px = window;
    p.fb_window_px = window;
    FeatureTracker t;
    FeatureFrame f;
    t.Process(first, p, &f, nullptr);
    int starts = 0;
    for (const cv::Point2f& q : t.points()) starts += inner.contains(q) ? 1 : 0;
    EXPECT_GT(starts, 8);
    t.Process(second, p, &f, nullptr);
    *stats = f.flow;
    int found = 0;
    for (size_t i = 0; i < f.kept_curr_px.size(); ++i) {
      const cv::Point2f d = f.kept_curr_px[i] - f.kept_prev_px[i];
      if (inner.contains(f.kept_prev_px[i]) && std::abs(d.x - 30) < 0.1 && std::abs(d.y) < 0.1)
        ++found;
    }
    EXPECT_GE(found, starts * 9 / 10);
    return found;
  };
  for (int fb_levels : {0, 1})
    for (int window : {21, 11}) {
      SCOPED_TRACE(testing::Message() << "fb_levels " << fb_levels << ", window " << window);
      FeatureTracker::FlowStats full_stats, stats;
      const int full = run(0, fb_levels, &full_stats, window);
      const int guided = run(24, fb_levels, &stats, window);
      EXPECT_TRUE(stats.predicted);
      EXPECT_GE(stats.retried, full * 8 / 10);  // the object's features, at least
      // A back-track over the base image only (fb_levels 0) lets through a few object features
      // that the guided search left on the ground near the prediction: they are kept with the
      // ground's motion (an inlier of the ground homography) instead of being searched again.
      EXPECT_GE(guided, fb_levels > 0 ? full - 1 : full * 9 / 10);
    }
}

// A cut to an unrelated view: the guides give no homography, so every feature is searched over
// all levels, and the frame's result is the full search's exactly.
TEST(FeatureTracker, GuidedFlowFallsBackToTheFullSearchWithoutAPrediction) {
  const cv::Mat first = test::MakeGroundTexture({400, 300}, 41);
  const cv::Mat second = test::MakeGroundTexture({400, 300}, 42);
  auto run = [&](int guides, FeatureTracker::FlowStats* stats) {
    FeatureParams p;
    p.lk_guide_features = guides;
    FeatureTracker t;
    FeatureFrame f;
    t.Process(first, p, &f, nullptr);
    t.Process(second, p, &f, nullptr);
    *stats = f.flow;
    return f;
  };
  FeatureTracker::FlowStats full_stats, stats;
  const FeatureFrame full = run(0, &full_stats);
  const FeatureFrame guided = run(16, &stats);
  EXPECT_EQ(stats.guides, 16);
  EXPECT_FALSE(stats.predicted);
  EXPECT_EQ(stats.guided, 0);
  ASSERT_EQ(guided.kept_curr_px.size(), full.kept_curr_px.size());
  for (size_t i = 0; i < full.kept_curr_px.size(); ++i)
    EXPECT_EQ(guided.kept_curr_px[i], full.kept_curr_px[i]) << i;
  ASSERT_EQ(guided.discarded.size(), full.discarded.size());
  for (size_t i = 0; i < full.discarded.size(); ++i)
    EXPECT_EQ(guided.discarded[i].reason, full.discarded[i].reason) << i;
}

TEST(CornerSelector, SameCornersInTheSameOrderAsGoodFeaturesToTrack) {
  CornerSelector sel;  // one selector across calls: reused scratch must not leak between them
  std::vector<cv::Point2f> ours, cv_ref;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const cv::Mat tex = test::MakeGroundTexture({360, 270}, seed);
    // Whole image, and an interior ROI (derivatives then use the pixels around it).
    const cv::Rect rois[2] = {cv::Rect(0, 0, 360, 270), cv::Rect(37, 21, 150, 120)};
    for (const cv::Rect& roi : rois) {
      cv::Mat mask(roi.size(), CV_8UC1, cv::Scalar(255));
      if (seed % 2 == 0) {
        cv::circle(mask, {roi.width / 2, roi.height / 2}, 30, cv::Scalar(0), cv::FILLED);
        mask(cv::Rect(0, 0, 20, roi.height)).setTo(0);
      }
      const int max_corners = seed == 3 ? 0 : 40 * static_cast<int>(seed);
      const double min_dist = seed == 4 ? 0.5 : 7.0 + seed;
      sel.Select(tex(roi), mask, max_corners, 0.01, min_dist, 5, &ours);
      cv::goodFeaturesToTrack(tex(roi), cv_ref, max_corners, 0.01, min_dist, mask, 5, false);
      ASSERT_GT(cv_ref.size(), 10u);
      ASSERT_EQ(ours.size(), cv_ref.size()) << "seed " << seed;
      for (size_t i = 0; i < ours.size(); ++i) EXPECT_EQ(ours[i], cv_ref[i]) << "corner " << i;
    }
  }
  // Featureless: nothing, like OpenCV.
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(90));
  sel.Select(flat, cv::Mat(), 50, 0.01, 10, 5, &ours);
  EXPECT_TRUE(ours.empty());
}

TEST(FeatureTracker, CheckpointRestoreContinuesIdentically) {
  const cv::Mat tex = test::MakeGroundTexture({400, 300}, 8);
  FeatureParams p;
  FeatureTracker a;
  FeatureFrame f;
  a.Process(tex(cv::Rect(0, 0, 320, 240)).clone(), p, &f, nullptr);
  a.Process(tex(cv::Rect(3, 2, 320, 240)).clone(), p, &f, nullptr);
  const FeatureTracker::Checkpoint c = a.Save();
  const cv::Mat third = tex(cv::Rect(6, 4, 320, 240)).clone();
  FeatureFrame fa, fb;
  a.Process(third, p, &fa, nullptr);
  FeatureTracker b;
  b.Restore(c, p);
  b.Process(third, p, &fb, nullptr);
  ASSERT_EQ(fa.kept_curr_px.size(), fb.kept_curr_px.size());
  ASSERT_GT(fa.kept_curr_px.size(), 50u);
  for (size_t i = 0; i < fa.kept_curr_px.size(); ++i)
    EXPECT_EQ(fa.kept_curr_px[i], fb.kept_curr_px[i]);
  EXPECT_EQ(fa.new_px.size(), fb.new_px.size());
}

}  // namespace
}  // namespace aw
