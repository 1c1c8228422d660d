// Track-level and event-level evaluation on tiny hand-made sequences with hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/fs_util.hpp"
#include "core/eval/suite.hpp"
#include "core/eval/track_eval.hpp"
#include "test_support.hpp"

namespace aw {
namespace {

MotRow Row(int frame, int id, double x, double y = 0, double w = 20, double h = 20,
           double conf = 1) {
  MotRow r;
  r.frame = frame;
  r.id = id;
  r.x_px = x;
  r.y_px = y;
  r.w_px = w;
  r.h_px = h;
  r.conf = conf;
  return r;
}

TEST(ExtendedIoU, GrowsSmallBoxesTo100Px2) {
  EXPECT_NEAR(ExtendedIoU({0, 0, 20, 20}, {0, 0, 20, 20}), 1.0, 1e-12);
  EXPECT_NEAR(ExtendedIoU({0, 0, 20, 20}, {10, 0, 20, 20}), 200.0 / 600.0, 1e-12);
  // 4x4 at (10,10), centre (12,12) -> 10x10 over [7,17]^2; against [12,22]^2: 25 / 175.
  EXPECT_NEAR(ExtendedIoU({10, 10, 4, 4}, {12, 12, 10, 10}), 25.0 / 175.0, 1e-12);
  // Two 2x2 boxes 3 px apart do not overlap as drawn, but do once grown.
  EXPECT_GT(ExtendedIoU({0, 0, 2, 2}, {3, 0, 2, 2}), 0.2);
}

TEST(EvaluateMot, HandComputedMotaAndIdf1) {
  // gt 1 at x=0 in frames 1..5, gt 2 at x=100 in frames 1..4.
  std::vector<MotRow> gt;
  for (int f = 1; f <= 5; ++f) gt.push_back(Row(f, 1, 0));
  for (int f = 1; f <= 4; ++f) gt.push_back(Row(f, 2, 100));
  // Tracks: 10 on gt1 in frames 1-2, then 11 on gt1 in frames 3-5 (one ID switch); 20 on gt2
  // in frames 1, 3, 4 (one miss in frame 2); 30 a false box in frames 2 and 5.
  std::vector<MotRow> tr = {Row(1, 10, 1),   Row(2, 10, 2),  Row(3, 11, 0),   Row(4, 11, 1),
                            Row(5, 11, 0),   Row(1, 20, 99), Row(3, 20, 100), Row(4, 20, 101),
                            Row(2, 30, 300), Row(5, 30, 300)};
  const MotMetrics m = EvaluateMot(gt, tr);
  EXPECT_EQ(m.gt_boxes, 9);
  EXPECT_EQ(m.track_boxes, 10);
  EXPECT_EQ(m.matches, 8);
  EXPECT_EQ(m.misses, 1);
  EXPECT_EQ(m.false_positives, 2);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_NEAR(m.mota, 1.0 - 4.0 / 9.0, 1e-12);
  // IDF1: gt1 <-> 11 (3 frames), gt2 <-> 20 (3 frames): IDTP 6; 2*6 / (9 + 10).
  EXPECT_EQ(m.idtp, 6);
  EXPECT_NEAR(m.idf1, 12.0 / 19.0, 1e-12);
}

TEST(EvaluateMot, Idf1PrefersLongPairsOverMorePairs) {
  // gt 1 with track 1 for 10 frames; gt 1 also overlapped by track 2 in one frame, and gt 2 by
  // track 1 in one frame. Optimal: (1,1) = 10 frames, not (1,2)+(2,1) = 2.
  std::vector<MotRow> gt, tr;
  for (int f = 1; f <= 10; ++f) {
    gt.push_back(Row(f, 1, 0));
    tr.push_back(Row(f, 1, 0));
  }
  gt.push_back(Row(11, 1, 0));
  tr.push_back(Row(11, 2, 0));
  gt.push_back(Row(12, 2, 50));
  tr.push_back(Row(12, 1, 50));
  const MotMetrics m = EvaluateMot(gt, tr);
  EXPECT_EQ(m.idtp, 10);
  EXPECT_NEAR(m.idf1, 20.0 / 24.0, 1e-12);
}

TEST(EvaluateMot, IgnoredGroundTruthIsNeitherMissNorFalsePositive) {
  std::vector<MotRow> gt = {Row(1, 1, 0), Row(1, 2, 200, 0, 20, 20, /*conf=*/0)};
  std::vector<MotRow> tr = {Row(1, 5, 0), Row(1, 6, 200)};
  const MotMetrics m = EvaluateMot(gt, tr);
  EXPECT_EQ(m.gt_boxes, 1);
  EXPECT_EQ(m.false_positives, 0);
  EXPECT_NEAR(m.mota, 1.0, 1e-12);
}

TEST(EvaluateEvents, WarningsAssignedToObjects) {
  std::vector<GtObject> objs(2);
  objs[0] = {1, 1, true, 5.0, 12.0};
  objs[1] = {2, 1, false, 1.0, 300.0};
  GtFrames fr;
  std::vector<MotRow> gt, tr;
  for (int f = 1; f <= 60; ++f) {
    fr.frame.push_back(f);
    fr.time_s.push_back((f - 1) / 30.0);
    fr.range_m[1].push_back(200.0 - f);
    fr.range_m[2].push_back(300.0);
    gt.push_back(Row(f, 1, 10));
    gt.push_back(Row(f, 2, 200));
    tr.push_back(Row(f, 7, 11));
    tr.push_back(Row(f, 8, 201));
  }
  EventsFile ev;
  ev.fps = 30;
  ev.frames = 60;
  ev.warnings = {{7, 31, 1.0, 0.8, {11, 0, 20, 20}, 4.0}, {8, 10, 0.3, 0.9, {201, 0, 20, 20}, NAN}};
  const EventMetrics m = EvaluateEvents(objs, fr, gt, tr, ev);
  ASSERT_EQ(m.objects.size(), 2u);
  EXPECT_TRUE(m.objects[0].warned);
  EXPECT_EQ(m.objects[0].first_warning_frame, 31);
  EXPECT_NEAR(m.objects[0].time_to_closest_at_warning_s, 4.0, 1e-12);
  EXPECT_NEAR(m.objects[0].range_at_warning_m, 169.0, 1e-12);
  EXPECT_FALSE(m.objects[1].warned);
  EXPECT_EQ(m.approaching, 1);
  EXPECT_EQ(m.approaching_warned, 1);
  EXPECT_EQ(m.false_warnings, 1);
  EXPECT_NEAR(m.duration_min, 2.0 / 60.0, 1e-9);
  EXPECT_NEAR(m.false_warnings_per_min, 30.0, 1e-6);
}

TEST(EvaluateEvents, AWarningOnAPieceOfAnApproachingObjectIsNotFalse) {
  // A 200 x 50 px approaching aircraft; track 7 on a 20 x 12 px piece of its wing (extended IoU
  // 0.024, far below 0.2, but wholly inside), track 8 on clutter half outside the aircraft's
  // box (50 % inside, below kPieceInsideFraction), track 9 on the crossing object's box.
  std::vector<GtObject> objs(2);
  objs[0] = {1, 1, true, 5.0, 12.0};
  objs[1] = {2, 1, false, 1.0, 300.0};
  GtFrames fr;
  std::vector<MotRow> gt, tr;
  for (int f = 1; f <= 30; ++f) {
    fr.frame.push_back(f);
    fr.time_s.push_back((f - 1) / 30.0);
    gt.push_back(Row(f, 1, 100, 100, 200, 50));
    gt.push_back(Row(f, 2, 600, 100, 20, 20));
    tr.push_back(Row(f, 7, 250, 120, 20, 12));
    tr.push_back(Row(f, 8, 290, 120, 20, 12));
    tr.push_back(Row(f, 9, 601, 100, 20, 20));
  }
  EventsFile ev;
  ev.fps = 30;
  ev.frames = 30;
  ev.warnings = {{7, 20, 19 / 30.0, 0.8, {250, 120, 20, 12}, 0.3},
                 {8, 21, 20 / 30.0, 0.8, {290, 120, 20, 12}, 0.3},
                 {9, 22, 21 / 30.0, 0.8, {601, 100, 20, 20}, 0.3}};
  const EventMetrics m = EvaluateEvents(objs, fr, gt, tr, ev);
  EXPECT_TRUE(m.objects[0].warned);
  EXPECT_EQ(m.objects[0].first_warning_frame, 20);
  EXPECT_EQ(m.false_warnings, 2);  // track 8 (half outside) and track 9 (not approaching)
  EXPECT_LT(ExtendedIoU({100, 100, 200, 50}, {250, 120, 20, 12}), kMatchIoU);
}

TEST(EventsJson, RoundTripWithNullTtc) {
  EventsFile ev;
  ev.video = "clip.mp4";
  ev.fps = 25;
  ev.frames = 100;
  ev.warnings = {{3, 57, 1.9, 0.81, {1, 2, 3, 4}, 4.2}, {4, 60, 2.0, 0.9, {5, 6, 7, 8}, NAN}};
  const std::string text = FormatEventsJson(ev);
  EXPECT_NE(text.find("\"ttc_s\": null"), std::string::npos);
  test::TempDir dir("events");
  WriteFileAtomic(dir / "events.json", text);
  const EventsFile back = ReadEventsJson(dir / "events.json");
  ASSERT_EQ(back.warnings.size(), 2u);
  EXPECT_EQ(back.warnings[0].track_id, 3);
  EXPECT_EQ(back.warnings[0].frame, 57);
  EXPECT_NEAR(back.warnings[0].ttc_s, 4.2, 1e-9);
  EXPECT_TRUE(std::isnan(back.warnings[1].ttc_s));
  EXPECT_EQ(back.frames, 100);
}

TEST(RealClip, RecallFalseBoxesAndIdsPerObject) {
  std::vector<MotRow> gt, tr;
  for (int f = 1; f <= 10; ++f) gt.push_back(Row(f, 1, 0));
  for (int f = 1; f <= 4; ++f) tr.push_back(Row(f, 1, 0));
  for (int f = 6; f <= 8; ++f) tr.push_back(Row(f, 2, 1));
  tr.push_back(Row(3, 9, 400));
  tr.push_back(Row(7, 9, 400));
  const RealClipMetrics m = EvaluateRealClip(gt, tr, 10);
  EXPECT_NEAR(m.recall, 0.7, 1e-12);
  EXPECT_EQ(m.false_boxes, 2);
  EXPECT_NEAR(m.false_boxes_per_frame, 0.2, 1e-12);
  EXPECT_NEAR(m.ids_per_object, 2.0, 1e-12);
}

// A real clip has no approach labels, but a warning on no ground-truth object is false whatever
// the objects do: the same attribution as EvaluateEvents (the object the track is on in most of
// its frames, whole or as a piece; frames on no object do not count), here without
// gt_objects.json. Track 7 is on the object, 8 on a piece of it (inside, extended IoU below
// 0.2), 9 on it in 2 of its 10 frames and on nothing else, 10 on clutter only.
TEST(RealClip, WarningsOnObjectsAndOnClutter) {
  std::vector<MotRow> gt, tr;
  for (int f = 1; f <= 10; ++f) {
    gt.push_back(Row(f, 1, 100, 100, 200, 50));
    tr.push_back(Row(f, 7, 102, 100, 200, 50));
    tr.push_back(Row(f, 8, 250, 120, 20, 12));
    tr.push_back(Row(f, 9, f <= 2 ? 102 : 500, 100, 200, 50));
    tr.push_back(Row(f, 10, 500, 400));
  }
  EventsFile ev;
  ev.frames = 10;
  ev.warnings = {{7, 5, 0.1, 0.8, {102, 100, 200, 50}, 1.0},
                 {8, 6, 0.2, 0.8, {250, 120, 20, 12}, 1.0},
                 {9, 9, 0.3, 0.8, {500, 100, 200, 50}, 1.0},
                 {10, 9, 0.3, 0.8, {500, 400, 20, 20}, 1.0}};
  RealClipMetrics m = EvaluateRealClip(gt, tr, 10);
  CountWarningsOnObjects(gt, tr, ev, &m);
  EXPECT_EQ(m.warnings_on_objects, 3);
  EXPECT_EQ(m.warnings_on_clutter, 1);
  ev.warnings.clear();
  CountWarningsOnObjects(gt, tr, ev, &m);
  EXPECT_EQ(m.warnings_on_objects + m.warnings_on_clutter, 0);
}

// eval-suite --seeds: a scenario over its renders. A render that warned nothing has no lead: it
// counts in `warned`, not in the lead statistics.
TEST(SeedSummary, LeadStatisticsOverTheRendersThatWarnedAndSumsOverAll) {
  std::vector<SuiteScore> renders(4);
  const double leads[] = {2.1, NAN, 1.6, 1.9};
  for (size_t i = 0; i < renders.size(); ++i) {
    renders[i].approaching = 1;
    renders[i].approaching_warned = std::isfinite(leads[i]) ? 1 : 0;
    renders[i].lead_time_s = leads[i];
    renders[i].false_warnings = static_cast<int>(i);
  }
  SeedSummary s = SummarizeRenders(renders);
  EXPECT_EQ(s.renders, 4);
  EXPECT_EQ(s.WarnedText(), "3/4");
  EXPECT_DOUBLE_EQ(s.lead_min_s, 1.6);
  EXPECT_DOUBLE_EQ(s.lead_median_s, 1.9);
  EXPECT_DOUBLE_EQ(s.lead_max_s, 2.1);
  EXPECT_EQ(s.false_warnings, 0 + 1 + 2 + 3);
  renders.pop_back();  // an even count of leads: the median is the mean of the middle two
  s = SummarizeRenders(renders);
  EXPECT_DOUBLE_EQ(s.lead_median_s, 0.5 * (1.6 + 2.1));
  renders = {renders[1]};  // nothing warned
  s = SummarizeRenders(renders);
  EXPECT_EQ(s.WarnedText(), "0/1");
  EXPECT_TRUE(std::isnan(s.lead_min_s) && std::isnan(s.lead_median_s) && std::isnan(s.lead_max_s));
  EXPECT_EQ(SummarizeRenders({}).WarnedText(), "n/a");
}

}  // namespace
}  // namespace aw
