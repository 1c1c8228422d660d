// Ghost suppression of the temporal baseline (baseline.ghost_suppression, issue 3): an object
// that moves about its own size per baseline shows in |I(t) - W(I(t-N))| at its place in frame t
// and at its place in frame t-N, joined into one blob of both; checked against frame t-M the
// blob keeps only the object's place in frame t. Without an older base the blob is kept as it
// is, and counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/detect/baseline.hpp"
#include "core/detect/detector.hpp"
#include "tests/detect_scene.hpp"

namespace aw {
namespace {

using test::Usable;

double IoU(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  return i / (a.area() + b.area() - i);
}

cv::Rect2d Grown(const cv::Rect2d& r, double px) {
  return {r.x - px, r.y - px, r.width + 2 * px, r.height + 2 * px};
}

// A panning camera over textured (or flat) ground; a dark 8 px object moves 6 px per frame
// against it, so with N = 2 its place in frame t and in frame t-2 are 12 px apart: 4 px of
// ground between them, which the mask's dilation closes.
test::Scene GhostScene(bool flat) {
  test::SceneOptions o;
  o.frame = {200, 150};
  o.frames = 13;
  o.seed = 5;
  o.pan_px = 1.0;
  o.rotate_rad = 0.0;
  o.zoom = 0.0;
  o.object_side_px = 8.0;
  o.object_grey = 15.0;
  o.object_start = {40, 75};
  o.object_velocity = {-1.0 + 6.0, -0.4};
  o.featureless = flat;
  return test::MakeScene(o);
}

struct SceneRun {
  std::vector<DetectionFrame> frames;  // per frame (not run for frame 0)
  std::vector<BaselineFrame> bases;
};

// The detector over the scene with its true homographies through a ring of `frames` with older
// base `ghost_frames` (0 = off); `broken` frames have no usable homography.
SceneRun RunScene(const test::Scene& s, int frames, int ghost_frames,
                  const std::vector<int>& broken = {}, const DetectParams& params = {}) {
  BaselineRing ring(frames, ghost_frames);
  Detector det;
  SceneRun run;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    const bool bad =
        k == 0 || std::find(broken.begin(), broken.end(), static_cast<int>(k)) != broken.end();
    const HomographyResult h = bad ? HomographyResult{} : Usable(s.curr_from_prev[k]);
    run.bases.push_back(ring.Advance(s.frames[k], h));
    DetectionFrame out;
    det.Run(s.frames[k], run.bases.back(), params, &out, nullptr);
    run.frames.push_back(out);
  }
  return run;
}

// The detection overlapping the object's box in frame k (null when none).
const Detection* OnObject(const DetectionFrame& f, const cv::Rect2d& box) {
  for (const Detection& d : f.detections)
    if ((d.bbox_px & box).area() > 0) return &d;
  return nullptr;
}

// The morphology's net growth of a blob's box: with the default opening by reconstruction the
// thresholded component is kept whole (the 3 px erosion takes nothing), the two 5 px dilations
// add 4.
constexpr double kMorphGrowthPx = 4.0;

class GhostSuppression : public ::testing::TestWithParam<bool> {};

TEST_P(GhostSuppression, TheBlobCoversTheObjectsCurrentPlaceOnlyWithItAndBothPlacesWithout) {
  const test::Scene s = GhostScene(GetParam());
  const SceneRun off = RunScene(s, 2, 0);
  const SceneRun on = RunScene(s, 2, 4);
  int checked = 0;
  for (size_t k = 4; k < s.frames.size(); ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    const cv::Rect2d now = s.object_box[k], then = s.object_box[k - 2];
    const cv::Rect2d truth = Grown(now, kMorphGrowthPx);
    ASSERT_EQ(on.bases[k].frames, 2);
    ASSERT_EQ(on.bases[k].ghost_frames, 4);
    ASSERT_TRUE(off.frames[k].ran && on.frames[k].ran);

    // Without suppression: one blob holding both places.
    const Detection* joined = OnObject(off.frames[k], now);
    ASSERT_NE(joined, nullptr);
    EXPECT_GT((joined->bbox_px & then).area(), 0.9 * then.area());
    EXPECT_LT(IoU(joined->bbox_px, truth), 0.6);
    EXPECT_EQ(off.frames[k].ghost.checked_blobs, 0);

    // With it: the blob is the object's place in frame t, nothing is left at frame t-2's.
    const Detection* kept = OnObject(on.frames[k], now);
    ASSERT_NE(kept, nullptr);
    EXPECT_GT(IoU(kept->bbox_px, truth), 0.75) << kept->bbox_px << " vs " << truth;
    EXPECT_LT(kept->area_px, 0.7 * joined->area_px);
    // The ghost's core (its place in frame t-2 less 2 px a side, beyond the reach of the
    // object's own dilated outline): no detection and no mask pixel left there.
    const cv::Rect2d core = Grown(then, -2.0);
    for (const Detection& d : on.frames[k].detections)
      EXPECT_EQ((d.bbox_px & core).area(), 0.0) << d.bbox_px;
    EXPECT_GE(on.frames[k].ghost.checked_blobs, 1);
    EXPECT_EQ(on.frames[k].ghost.unchecked_blobs, 0);
    EXPECT_GT(on.frames[k].ghost.removed_px, 30);
    // The mask shows what was kept: the ghost's pixels are cleared.
    const cv::Rect ghost_px = cv::Rect(core) & cv::Rect(0, 0, s.frames[k].cols, s.frames[k].rows);
    EXPECT_EQ(cv::countNonZero(on.frames[k].mask(ghost_px)), 0);
    EXPECT_GT(cv::countNonZero(off.frames[k].mask(ghost_px)), 0);
    ++checked;
  }
  EXPECT_EQ(checked, 9);
}

INSTANTIATE_TEST_SUITE_P(Ground, GhostSuppression, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? std::string("Flat") : std::string("Textured");
                         });

TEST(GhostSuppression, WithoutAnOlderBaseTheBlobIsKeptAsItIsAndCounted) {
  const test::Scene s = GhostScene(false);
  // Start of the clip: frame 1 has only frame 0 kept (no older base at all). Broken chain:
  // frame 8 has no homography, so frame 9 reaches frame 8 only.
  const SceneRun on = RunScene(s, 2, 4, {8});
  const SceneRun off = RunScene(s, 2, 0, {8});
  for (const size_t k : {size_t{1}, size_t{9}}) {
    SCOPED_TRACE("frame " + std::to_string(k));
    const DetectionFrame& ref = off.frames[k];
    ASSERT_EQ(on.bases[k].frames, 1);
    EXPECT_EQ(on.bases[k].ghost_frames, 0);
    EXPECT_EQ(on.bases[k].ghost_requested, 4);
    ASSERT_FALSE(ref.detections.empty());
    ASSERT_EQ(on.frames[k].detections.size(), ref.detections.size());
    for (size_t i = 0; i < ref.detections.size(); ++i) {
      EXPECT_EQ(on.frames[k].detections[i].bbox_px, ref.detections[i].bbox_px);
      EXPECT_EQ(on.frames[k].detections[i].area_px, ref.detections[i].area_px);
    }
    EXPECT_EQ(on.frames[k].ghost.unchecked_blobs, static_cast<int>(ref.detections.size()));
    EXPECT_EQ(on.frames[k].ghost.checked_blobs, 0);
    EXPECT_EQ(on.frames[k].ghost.removed_px, 0);
    EXPECT_EQ(cv::countNonZero(on.frames[k].mask != ref.mask), 0);
  }
  // While the chain is shorter than M the baseline shrinks in proportion, so an older base
  // remains: u usable frames give baseline max(1, u x 2 / 4) and older base t-u.
  const int expect_n[] = {0, 1, 1, 1, 2};  // by usable chain length 0..4
  for (const size_t k : {size_t{2}, size_t{3}, size_t{10}, size_t{11}}) {
    const int u = k < 8 ? static_cast<int>(k) : static_cast<int>(k) - 8;
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_EQ(on.bases[k].frames, expect_n[u]);
    EXPECT_EQ(on.bases[k].ghost_frames, u);
    EXPECT_GE(on.frames[k].ghost.checked_blobs, 1);
    EXPECT_EQ(on.frames[k].ghost.unchecked_blobs, 0);
  }
  EXPECT_EQ(on.bases[12].frames, 2);
  EXPECT_EQ(on.bases[12].ghost_frames, 4);
  // Without ghost suppression the longest usable baseline is taken, as before.
  EXPECT_EQ(off.bases[3].frames, 2);
  EXPECT_EQ(off.bases[10].frames, 2);
}

TEST(GhostSuppression, TheOlderBaseGetsTheSameReconstructionAsTheMask) {
  // With opening by reconstruction (and strong seeds) on, the blobs checked against the older
  // base (of every size, frame after frame, in one detector) get the same morphology: the
  // object's place in frame t is kept, the ghost's is cleared.
  const test::Scene s = GhostScene(false);
  for (const double strong : {0.0, 3.0}) {
    SCOPED_TRACE("strong_seed_ratio " + std::to_string(strong));
    DetectParams p;
    p.erode_reconstruct = true;
    p.strong_seed_ratio = strong;
    const SceneRun on = RunScene(s, 2, 4, {}, p);
    for (size_t k = 4; k < s.frames.size(); ++k) {
      SCOPED_TRACE("frame " + std::to_string(k));
      ASSERT_TRUE(on.frames[k].ran);
      const Detection* kept = OnObject(on.frames[k], s.object_box[k]);
      ASSERT_NE(kept, nullptr);
      EXPECT_GT(IoU(kept->bbox_px, Grown(s.object_box[k], kMorphGrowthPx)), 0.6) << kept->bbox_px;
      const cv::Rect2d core = Grown(s.object_box[k - 2], -2.0);
      for (const Detection& d : on.frames[k].detections)
        EXPECT_EQ((d.bbox_px & core).area(), 0.0) << d.bbox_px;
      EXPECT_GE(on.frames[k].ghost.checked_blobs, 1);
    }
  }
}

TEST(GhostSuppression, CheckNeedsTheOlderBaseBeyondTheBaseline) {
  BaselineParams p;
  std::vector<std::string> errors;
  p.frames = 3;
  p.ghost_suppression = true;
  EXPECT_TRUE(p.Check(&errors));  // 0 = 2 x frames = 6
  EXPECT_EQ(p.GhostFrames(), 6);
  EXPECT_EQ(p.RingFrames(), 6);
  p.ghost_base_frames = 3;
  EXPECT_FALSE(p.Check(&errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("baseline.ghost_base_frames"), std::string::npos) << errors[0];
  p.ghost_suppression = false;
  errors.clear();
  EXPECT_TRUE(p.Check(&errors));  // off: M is not used
  EXPECT_EQ(p.GhostFrames(), 0);
  EXPECT_EQ(p.RingFrames(), 3);
  p.frames = 16;
  p.ghost_suppression = true;
  p.ghost_base_frames = 0;  // 2 x 16 is beyond what the ring keeps
  EXPECT_FALSE(p.Check(&errors));
}

}  // namespace
}  // namespace aw
