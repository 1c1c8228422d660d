// Fragment grouping (core/track/fragments.hpp): pieces of one object inside a confirmed track's
// predicted box are one measurement of it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "core/track/fragments.hpp"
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

}  // namespace
}  // namespace aw
