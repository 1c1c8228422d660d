// The GUI's pipeline with a temporal baseline (baseline.frames > 1): a far seek, a detect.*
// change on the shown frame and the background pass's detection rerun all give the
// sequential (batch) result, although the base frame lies several frames back and the
// features-stage checkpoints are closer than that.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/params/params.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/video/video_source.hpp"
#include "core/video/video_writer.hpp"
#include "tests/detect_scene.hpp"
#include "tests/test_support.hpp"
#include "ui/frame_source.hpp"

namespace aw {
namespace {

constexpr int kFrames = 30;

std::string MakeClip(const test::TempDir& dir) {
  test::SceneOptions o;
  o.frames = kFrames;
  o.seed = 21;
  o.pan_px = 1.0;  // the ground flows by (-1, -0.4) px per frame
  o.rotate_rad = 0.0;
  o.zoom = 0.0;
  o.object_side_px = 7.0;
  o.object_grey = 60.0;
  o.object_start = {150, 110};
  o.object_velocity = {-0.7, -0.4};  // 0.3 px/frame against the ground: only a longer baseline
                                     // sees it
  const test::Scene s = test::MakeScene(o);
  const std::string path = dir / "slow.mkv";
  VideoWriterOptions w_opts;
  w_opts.codec = "ffv1";  // lossless
  w_opts.gray = true;
  VideoWriter w(path, o.frame.width, o.frame.height, w_opts);
  for (const cv::Mat& f : s.frames) w.Write(f);
  w.Close();
  return path;
}

std::vector<FrameResultPtr> Sequential(const std::string& clip, const Params& p) {
  VideoSource src(clip);
  Pipeline pipe(p);
  Frame f;
  std::vector<FrameResultPtr> out;
  for (int i = 0; i < kFrames && src.Next(&f); ++i)
    out.push_back(pipe.Process(i, f.time_s, f.gray.clone()));
  return out;
}

void ExpectSame(const FrameResult& a, const FrameResult& b) {
  ASSERT_EQ(a.frame_index, b.frame_index);
  EXPECT_EQ(a.baseline.frames, b.baseline.frames);
  EXPECT_EQ(a.homography.inliers, b.homography.inliers);
  ASSERT_EQ(a.detection.ran, b.detection.ran);
  if (!a.detection.ran) return;
  EXPECT_EQ(cv::norm(a.detection.diff, b.detection.diff, cv::NORM_INF), 0);
  EXPECT_EQ(a.detection.threshold_used, b.detection.threshold_used);
  ASSERT_EQ(a.detection.detections.size(), b.detection.detections.size());
  for (size_t i = 0; i < a.detection.detections.size(); ++i)
    EXPECT_EQ(a.detection.detections[i].bbox_px, b.detection.detections[i].bbox_px);
}

TEST(UiBaseline, SeeksDetectChangesAndThePassGiveTheBatchResultWithAFiveFrameBaseline) {
  test::TempDir dir("ui-baseline");
  const std::string clip = MakeClip(dir);
  Params p;
  p.baseline.frames = 5;
  p.detect.erode_iterations = 0;  // a 1.5 px crescent survives (see baseline_test)
  p.detect.min_raw_px = 4;
  p.video.checkpoint_every_frames = 4;  // checkpoints closer than the baseline
  const std::vector<FrameResultPtr> batch = Sequential(clip, p);
  ASSERT_EQ(static_cast<int>(batch.size()), kFrames);
  ASSERT_EQ(batch[22]->baseline.frames, 5);
  ASSERT_FALSE(batch[22]->detection.detections.empty()) << "the slow object is found";

  auto proc = ui::OpenClip(clip, p);
  while (proc->Background(p, 1000)) {
  }
  // Far seeks behind the pass: the checkpoint at 20 is only 2 frames back; the result must
  // still hold the full 5-frame baseline the batch has.
  for (int k : {22, 9, 3, 27}) {
    SCOPED_TRACE("seek to " + std::to_string(k));
    const FrameResultPtr r = proc->Compute(k, p);
    EXPECT_FALSE(proc->LastComputeApproximate());
    ExpectSame(*r, *batch[static_cast<size_t>(k)]);
  }
  // A detect.* change on the shown frame reruns the detection stage from the cached result.
  Params p2 = p;
  p2.detect.adaptive_k = 9.0;
  const std::vector<FrameResultPtr> batch2 = Sequential(clip, p2);
  {
    const FrameResultPtr r = proc->Compute(27, p2);
    ExpectSame(*r, *batch2[27]);
  }
  // The background pass reruns decoding + detection with its kept homographies.
  while (proc->Background(p2, 1000)) {
  }
  const auto h = proc->History();
  ASSERT_TRUE(h);
  ASSERT_EQ(h->frames_done, kFrames);
  int total = 0;
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_EQ(h->frames[static_cast<size_t>(k)].detections,
              static_cast<int>(batch2[static_cast<size_t>(k)]->detection.detections.size()))
        << "frame " << k;
    total += h->frames[static_cast<size_t>(k)].detections;
  }
  EXPECT_GT(total, 0);
  // A baseline change is a frame-stage change: the shown frame is recomputed, never redetected
  // from a result with another base frame. Until the new pass is there it says it is
  // approximate (the features seeded three frames back, so it has its full baseline); then it
  // is exact.
  Params p3 = p;
  p3.baseline.frames = 3;
  const FrameResultPtr before = proc->Compute(22, p3);
  EXPECT_TRUE(proc->LastComputeApproximate());
  EXPECT_EQ(before->baseline.frames, 3);
  while (proc->Background(p3, 1000)) {
  }
  const FrameResultPtr r3 = proc->Compute(22, p3);
  EXPECT_FALSE(proc->LastComputeApproximate());
  EXPECT_EQ(r3->baseline.frames, 3);
  ExpectSame(*r3, *Sequential(clip, p3)[22]);
}

}  // namespace
}  // namespace aw
