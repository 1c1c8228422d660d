// The detection stage's temporal baseline (baseline.frames, issue 3): a target that moves
// 0.3 px per frame against the ground is invisible to the frame-to-frame difference and found
// against frame t-5; baseline 1 is exactly the paper's pair; a chain with an unusable
// homography falls back to the longest usable baseline and says so.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "core/detect/baseline.hpp"
#include "core/detect/detector.hpp"
#include "core/homography/homography.hpp"
#include "core/pipeline/pipeline.hpp"
#include "tests/detect_scene.hpp"

namespace aw {
namespace {

using test::Usable;

bool Hits(const std::vector<Detection>& dets, const cv::Rect2d& box) {
  for (const Detection& d : dets)
    if ((d.bbox_px & box).area() > 0) return true;
  return false;
}

// An approach holding its bearing: the camera pans so that the ground flows by (-1, -0.4) px
// per frame, and the object moves with it but for 0.3 px per frame to the right: against the
// ground it moves 0.3 px per frame.
test::SceneOptions SlowObjectScene() {
  test::SceneOptions o;
  o.frames = 30;
  o.seed = 21;
  o.pan_px = 1.0;
  o.rotate_rad = 0.0;
  o.zoom = 0.0;
  o.object_side_px = 7.0;
  o.object_grey = 60.0;  // about 50 grey levels below the ground
  o.object_start = {150, 110};
  o.object_velocity = {-1.0 + 0.3, -0.4};
  return o;
}

struct Counts {
  int frames = 0, hits = 0, false_detections = 0;
};

// Detector over the scene with its true homographies, through a ring of `baseline` frames,
// counted from frame `from` (all baselines full by then).
Counts RunWithTrueHomographies(const test::Scene& s, int baseline, int from,
                               const DetectParams& dp = DetectParams{}) {
  BaselineRing ring(baseline);
  Detector det;
  Counts c;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    HomographyResult h = k == 0 ? HomographyResult{} : Usable(s.curr_from_prev[k]);
    const BaselineFrame base = ring.Advance(s.frames[k], h);
    if (static_cast<int>(k) < from) continue;
    EXPECT_EQ(base.frames, baseline) << "frame " << k;
    DetectionFrame out;
    det.Run(s.frames[k], base, dp, &out, nullptr);
    EXPECT_TRUE(out.ran);
    ++c.frames;
    const bool hit = Hits(out.detections, s.object_box[k]);
    c.hits += hit ? 1 : 0;
    for (const Detection& d : out.detections)
      if ((d.bbox_px & s.object_box[k]).area() <= 0) ++c.false_detections;
  }
  return c;
}

// Without the 3x3 erosion (which erases a 1.5 px crescent; blobs filtered by their raw pixel
// count instead, closing3's configuration A).
DetectParams NoErosion() {
  DetectParams dp;
  dp.erode_iterations = 0;
  dp.min_raw_px = 4;
  return dp;
}

TEST(Baseline, ASlowTargetIsFoundAgainstFrameTMinus5AndNotAgainstTheLastFrame) {
  const test::Scene s = test::MakeScene(SlowObjectScene());
  const Counts one = RunWithTrueHomographies(s, 1, 8, NoErosion());
  const Counts five = RunWithTrueHomographies(s, 5, 8, NoErosion());
  ASSERT_EQ(one.frames, 22);
  EXPECT_LE(one.hits, 2) << "the frame-to-frame difference should not see 0.3 px/frame";
  EXPECT_GE(five.hits, 20) << "against frame t-5 the object has moved 1.5 px";
  EXPECT_LE(five.false_detections, 11) << "at most 0.5 false detections per frame";
  // With the shipped detection defaults (3x3 erosion) 8 frames (2.4 px) are needed.
  const Counts one_d = RunWithTrueHomographies(s, 1, 8);
  const Counts eight_d = RunWithTrueHomographies(s, 8, 8);
  EXPECT_LE(one_d.hits, 2);
  EXPECT_GE(eight_d.hits, 20);
  EXPECT_LE(eight_d.false_detections, 11);
}

TEST(Baseline, ThePipelineWithEstimatedHomographiesFindsTheSlowTargetWithFiveFrames) {
  const test::Scene s = test::MakeScene(SlowObjectScene());
  for (int n : {1, 5}) {
    Params p;
    p.baseline.frames = n;
    p.detect = NoErosion();
    Pipeline pipe(p);
    int hits = 0, counted = 0;
    for (size_t k = 0; k < s.frames.size(); ++k) {
      const FrameResultPtr r = pipe.Process(static_cast<int>(k), k / 30.0, s.frames[k]);
      if (k < 8) continue;
      ASSERT_TRUE(r->homography.ok) << "frame " << k;
      EXPECT_EQ(r->baseline.frames, n);
      EXPECT_FALSE(r->baseline.fallback());
      ++counted;
      hits += Hits(r->detection.detections, s.object_box[k]) ? 1 : 0;
      // The chained estimate stays close to the true chain (corner error, px).
      cv::Matx33d truth = cv::Matx33d::eye();
      for (int d = 0; d < n; ++d) truth = truth * s.curr_from_prev[k - static_cast<size_t>(d)];
      double worst = 0;
      for (const cv::Point2d c :
           {cv::Point2d(0, 0), cv::Point2d(319, 0), cv::Point2d(0, 239), cv::Point2d(319, 239)}) {
        const cv::Point2d a = ApplyHomography(r->baseline.curr_from_base, c);
        const cv::Point2d b = ApplyHomography(truth, c);
        worst = std::max(worst, std::hypot(a.x - b.x, a.y - b.y));
      }
      EXPECT_LT(worst, 1.0) << "frame " << k << " baseline " << n;
    }
    if (n == 1)
      EXPECT_LE(hits, 2);
    else
      EXPECT_GE(hits, counted - 2);
  }
}

TEST(Baseline, OneFrameIsExactlyThePapersPair) {
  test::SceneOptions o = SlowObjectScene();
  o.object_velocity = {2.0, -0.5};  // a fast mover: detections to compare
  o.frames = 12;
  const test::Scene s = test::MakeScene(o);
  Params one;
  one.baseline.frames = 1;
  Pipeline pipe(one);
  Detector paper;
  int detections = 0;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    const FrameResultPtr r = pipe.Process(static_cast<int>(k), k / 30.0, s.frames[k]);
    if (k == 0) {
      EXPECT_FALSE(r->baseline.usable());
      EXPECT_FALSE(r->detection.ran);
      continue;
    }
    ASSERT_TRUE(r->homography.ok);
    EXPECT_EQ(r->baseline.frames, 1);
    EXPECT_EQ(r->baseline.gray.data, r->prev_gray.data);  // the same buffer, not a copy
    for (int i = 0; i < 9; ++i)                           // bit for bit
      EXPECT_EQ(r->baseline.curr_from_base.val[i], r->homography.curr_from_prev.val[i]);
    DetectionFrame ref;
    paper.Run(r->prev_gray, r->gray, r->homography, pipe.params().detect, &ref, nullptr);
    ASSERT_TRUE(ref.ran);
    EXPECT_EQ(cv::norm(ref.diff, r->detection.diff, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(ref.mask, r->detection.mask, cv::NORM_INF), 0);
    ASSERT_EQ(ref.detections.size(), r->detection.detections.size());
    for (size_t i = 0; i < ref.detections.size(); ++i)
      EXPECT_EQ(ref.detections[i].bbox_px, r->detection.detections[i].bbox_px);
    EXPECT_EQ(ref.threshold_used, r->detection.threshold_used);
    detections += static_cast<int>(ref.detections.size());
  }
  EXPECT_GT(detections, 0);
}

// Frames of distinct constant grey (identifiable by value) with translations by k px.
struct Chain {
  std::vector<cv::Mat> frames;
  std::vector<HomographyResult> homographies;
};
Chain MakeChain(int n, int bad_frame) {
  Chain c;
  for (int k = 0; k < n; ++k) {
    c.frames.emplace_back(8, 8, CV_8UC1, cv::Scalar(10 * k));
    const cv::Matx33d h(1, 0, k, 0, 1, 0.5 * k, 0, 0, 1);
    c.homographies.push_back(k == 0 ? HomographyResult{} : Usable(h));
  }
  if (bad_frame >= 0) {
    c.homographies[static_cast<size_t>(bad_frame)].ok = false;
    c.homographies[static_cast<size_t>(bad_frame)].status = HomographyStatus::kTooFewInliers;
  }
  return c;
}

TEST(Baseline, AnUnusableHomographyInTheChainFallsBackToTheLongestUsableBaseline) {
  const Chain c = MakeChain(12, 7);
  BaselineRing ring(5);
  std::vector<BaselineFrame> got;
  for (size_t k = 0; k < c.frames.size(); ++k)
    got.push_back(ring.Advance(c.frames[k], c.homographies[k]));
  // Start of the clip: only the frames kept so far.
  EXPECT_EQ(got[0].frames, 0);
  EXPECT_FALSE(got[0].usable());
  EXPECT_EQ(got[2].frames, 2);
  EXPECT_TRUE(got[2].fallback());
  EXPECT_EQ(got[6].frames, 5);
  EXPECT_FALSE(got[6].fallback());
  EXPECT_EQ(got[6].gray.data, c.frames[1].data);
  // Frame 7's own homography is unusable: no baseline at all (flagged like today's frame).
  EXPECT_EQ(got[7].frames, 0);
  EXPECT_FALSE(got[7].usable());
  EXPECT_EQ(got[7].requested, 5);
  // Frame 9: H(9), H(8) usable, H(7) not: base frame 7, a fallback to 2 frames.
  EXPECT_EQ(got[9].frames, 2);
  EXPECT_TRUE(got[9].fallback());
  EXPECT_EQ(got[9].gray.data, c.frames[7].data);
  const cv::Matx33d want = c.homographies[9].curr_from_prev * c.homographies[8].curr_from_prev;
  EXPECT_LT(cv::norm(got[9].curr_from_base - want, cv::NORM_INF), 1e-12);
  // Frame 11: the bad link is 4 frames back, so 4 frames (frame 12 would get all 5).
  EXPECT_EQ(got[11].frames, 4);
  EXPECT_EQ(got[11].gray.data, c.frames[7].data);
  // The detector skips an unusable baseline rather than differencing against nothing.
  Detector det;
  DetectionFrame out;
  det.Run(c.frames[7], got[7], DetectParams{}, &out, nullptr);
  EXPECT_FALSE(out.ran);
  EXPECT_TRUE(out.detections.empty());
}

// baseline.require_full_chain: no baseline while the chain is shorter than requested (the
// start of the clip, the frames after a break), instead of one that lengthens frame by frame.
TEST(Baseline, RequireFullChainGivesNoBaselineUntilTheChainIsFull) {
  const Chain c = MakeChain(12, 7);
  BaselineParams bp;
  bp.frames = 5;
  bp.require_full_chain = false;
  BaselineRing lengthening(bp);
  bp.require_full_chain = true;
  BaselineRing full_only(bp);
  std::vector<int> got, without;
  for (size_t k = 0; k < c.frames.size(); ++k) {
    got.push_back(full_only.Advance(c.frames[k], c.homographies[k]).frames);
    without.push_back(lengthening.Advance(c.frames[k], c.homographies[k]).frames);
  }
  // Frame 7's homography is unusable; frames 8-11 chain back to it in 1-4 steps.
  EXPECT_EQ(without, (std::vector<int>{0, 1, 2, 3, 4, 5, 5, 0, 1, 2, 3, 4}));
  EXPECT_EQ(got, (std::vector<int>{0, 0, 0, 0, 0, 5, 5, 0, 0, 0, 0, 0}));
  // Through the pipeline: the detection stage does not run on the warm-up frames.
  const test::Scene s = test::MakeScene(SlowObjectScene());
  Params p;
  p.baseline.frames = 5;
  p.baseline.require_full_chain = true;
  p.detect = NoErosion();
  Pipeline pipe(p);
  int hits = 0;
  for (size_t k = 0; k < 12; ++k) {
    const FrameResultPtr r = pipe.Process(static_cast<int>(k), k / 30.0, s.frames[k]);
    ASSERT_EQ(r->homography.ok, k > 0) << "frame " << k;
    EXPECT_EQ(r->detection.ran, k >= 5) << "frame " << k;
    EXPECT_EQ(r->baseline.frames, k >= 5 ? 5 : 0) << "frame " << k;
    if (k < 5) {
      EXPECT_TRUE(r->detection.detections.empty());
    }
    hits += Hits(r->detection.detections, s.object_box[k]) ? 1 : 0;
  }
  EXPECT_GE(hits, 5);
}

TEST(Baseline, RingKeepsOnlyTheNewestFramesAndSurvivesResizeAndReset) {
  const Chain c = MakeChain(10, -1);
  BaselineRing ring(3);
  for (int k = 0; k < 8; ++k) (void)ring.Advance(c.frames[k], c.homographies[k]);
  // Frames older than 3 back are released (only the ring's and our reference remain).
  EXPECT_EQ(c.frames[4].u->refcount, 1);
  EXPECT_EQ(c.frames[5].u->refcount, 2);
  ring.SetFrames(6);  // grows: keeps frames 5..7, so frame 8 gets 3 frames, not 6
  BaselineFrame b = ring.Advance(c.frames[8], c.homographies[8]);
  EXPECT_EQ(b.frames, 3);
  EXPECT_EQ(b.requested, 6);
  EXPECT_EQ(b.gray.data, c.frames[5].data);
  ring.SetFrames(2);  // shrinks: keeps frames 7, 8
  b = ring.Advance(c.frames[9], c.homographies[9]);
  EXPECT_EQ(b.frames, 2);
  EXPECT_EQ(b.gray.data, c.frames[7].data);
  ring.Reset();
  b = ring.Advance(c.frames[9], c.homographies[9]);
  EXPECT_EQ(b.frames, 0);
  // After a restore the ring holds only the checkpoint's frame.
  ring.Seed(c.frames[3]);
  b = ring.Advance(c.frames[4], c.homographies[4]);
  EXPECT_EQ(b.frames, 1);
  EXPECT_EQ(b.gray.data, c.frames[3].data);
}

}  // namespace
}  // namespace aw
