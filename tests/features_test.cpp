#include <gtest/gtest.h>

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

TEST(FeatureTracker, ForwardBackwardCheckDropsFeaturesOnAnOccluder) {
  const cv::Mat tex = test::MakeGroundTexture({320, 240}, 6);
  FeatureParams p;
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
