#include <gtest/gtest.h>

#include <thread>

#include "core/common/error.hpp"
#include "core/pipeline/batch.hpp"
#include "tests/detect_scene.hpp"

namespace aw {
namespace {

// A panning view of a textured ground: frame i is the texture shifted by 2 px per frame.
cv::Mat FrameAt(const cv::Mat& tex, int i) {
  return tex(cv::Rect(2 * i, i, 320, 240)).clone();
}

TEST(RunBatch, DecodesAheadYetGivesTheSequentialResultsInOrder) {
  const cv::Mat tex = test::MakeGroundTexture({400, 300}, 11);
  constexpr int kFrames = 12;
  const std::thread::id caller = std::this_thread::get_id();
  bool source_on_caller = false;
  int next_expected = 0;
  bool in_order = true;
  const FrameSource source = [&](int index, DecodedFrame* f) {
    if (std::this_thread::get_id() == caller) source_on_caller = true;
    if (index != next_expected++) in_order = false;
    if (index >= kFrames) return false;
    f->gray = FrameAt(tex, index);
    f->time_s = index / 30.0;
    f->decode_error = index == 7;  // flagged frame: processing restarts after it
    f->decode_ms = 0.25;
    return true;
  };
  Pipeline pipeline;
  BatchOutput out;
  std::vector<int> seen;
  RunBatch(source, &pipeline, &out,
           [&](const FrameResultPtr& r) { seen.push_back(r->frame_index); });
  EXPECT_TRUE(in_order);
  EXPECT_FALSE(source_on_caller) << "the source runs on the decode thread";
  ASSERT_EQ(out.frames.size(), static_cast<size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) EXPECT_EQ(seen[static_cast<size_t>(i)], i);

  // The same frames through the pipeline by hand.
  Pipeline ref;
  for (int i = 0; i < kFrames; ++i) {
    const FrameResultPtr r =
        i == 7 ? ref.ProcessDecodeError(i, i / 30.0) : ref.Process(i, i / 30.0, FrameAt(tex, i));
    const FrameRow a = SummarizeFrame(*r), &b = out.frames[static_cast<size_t>(i)];
    EXPECT_EQ(a.frame_index, b.frame_index);
    EXPECT_EQ(a.features, b.features) << "frame " << i;
    EXPECT_EQ(a.inliers, b.inliers) << "frame " << i;
    EXPECT_EQ(a.homography_ok, b.homography_ok) << "frame " << i;
    EXPECT_EQ(a.detections, b.detections) << "frame " << i;
    EXPECT_EQ(a.decode_error, b.decode_error) << "frame " << i;
    EXPECT_DOUBLE_EQ(b.timings.decode_ms, 0.25);
  }
  EXPECT_TRUE(out.frames[7].decode_error);
  EXPECT_TRUE(out.frames[5].homography_ok);
}

bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return a.empty() == b.empty();
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// The three-thread RunBatch against Pipeline::Process frame by frame: every image, the
// homography and every detection must be identical (not just close), frames in order, the
// observer on the calling thread.
TEST(RunBatch, OverlappedStagesGiveByteIdenticalResults) {
  test::SceneOptions o;
  o.frames = 24;
  const test::Scene scene = test::MakeScene(o);
  const FrameSource source = [&](int index, DecodedFrame* f) {
    if (index >= o.frames) return false;
    f->gray = scene.frames[static_cast<size_t>(index)];
    f->time_s = index / 30.0;
    f->decode_error = index == 15;
    return true;
  };
  const std::thread::id caller = std::this_thread::get_id();
  bool observer_elsewhere = false;
  Pipeline pipeline;
  BatchOutput out;
  std::vector<FrameResultPtr> got;
  RunBatch(source, &pipeline, &out, [&](const FrameResultPtr& r) {
    if (std::this_thread::get_id() != caller) observer_elsewhere = true;
    got.push_back(r);
  });
  EXPECT_FALSE(observer_elsewhere);
  ASSERT_EQ(got.size(), static_cast<size_t>(o.frames));
  Pipeline ref;
  int detections = 0, detected_frames = 0;
  for (int i = 0; i < o.frames; ++i) {
    const FrameResultPtr e = i == 15
                                 ? ref.ProcessDecodeError(i, i / 30.0)
                                 : ref.Process(i, i / 30.0, scene.frames[static_cast<size_t>(i)]);
    const FrameResult& a = *got[static_cast<size_t>(i)];
    EXPECT_EQ(a.frame_index, i);
    EXPECT_EQ(a.decode_error, e->decode_error) << "frame " << i;
    EXPECT_EQ(a.homography.ok, e->homography.ok) << "frame " << i;
    EXPECT_EQ(cv::norm(cv::Mat(a.homography.curr_from_prev), cv::Mat(e->homography.curr_from_prev),
                       cv::NORM_INF),
              0.0)
        << "frame " << i;
    EXPECT_EQ(a.features.kept_curr_px, e->features.kept_curr_px) << "frame " << i;
    EXPECT_EQ(a.detection.ran, e->detection.ran) << "frame " << i;
    EXPECT_EQ(a.detection.threshold_used, e->detection.threshold_used) << "frame " << i;
    EXPECT_EQ(a.detection.gain, e->detection.gain) << "frame " << i;
    EXPECT_EQ(a.detection.offset, e->detection.offset) << "frame " << i;
    EXPECT_TRUE(SameImage(a.detection.diff, e->detection.diff)) << "frame " << i;
    EXPECT_TRUE(SameImage(a.detection.valid, e->detection.valid)) << "frame " << i;
    EXPECT_TRUE(SameImage(a.detection.mask, e->detection.mask)) << "frame " << i;
    ASSERT_EQ(a.detection.detections.size(), e->detection.detections.size()) << "frame " << i;
    for (size_t k = 0; k < a.detection.detections.size(); ++k) {
      const Detection &x = a.detection.detections[k], &y = e->detection.detections[k];
      EXPECT_EQ(x.bbox_px, y.bbox_px);
      EXPECT_EQ(x.centroid_px, y.centroid_px);
      EXPECT_EQ(x.area_px, y.area_px);
      EXPECT_EQ(x.mean_diff, y.mean_diff);
    }
    detections += static_cast<int>(a.detection.detections.size());
    detected_frames += a.detection.detections.empty() ? 0 : 1;
  }
  // The scene's moving object is found, so the comparison covers real detections.
  EXPECT_GE(detected_frames, o.frames / 2);
  EXPECT_EQ(out.detections.size(), static_cast<size_t>(detections));
}

TEST(RunBatch, AnInputErrorArrivesAfterTheFramesDecodedBeforeIt) {
  const cv::Mat tex = test::MakeGroundTexture({400, 300}, 12);
  const FrameSource source = [&](int index, DecodedFrame* f) {
    if (index == 5) throw Error(ExitCode::kInputError, "clip.mp4: truncated at frame 6");
    f->gray = FrameAt(tex, index);
    f->time_s = index / 30.0;
    return true;
  };
  Pipeline pipeline;
  BatchOutput out;
  int observed = 0;
  try {
    RunBatch(source, &pipeline, &out, [&](const FrameResultPtr&) { ++observed; });
    FAIL() << "the source's error must reach the caller";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kInputError);
    EXPECT_NE(std::string(e.what()).find("truncated at frame 6"), std::string::npos);
  }
  EXPECT_EQ(out.frames.size(), 5u);
  EXPECT_EQ(observed, 5);
}

TEST(RunBatch, AnObserverErrorStopsTheDecoderCleanly) {
  const cv::Mat tex = test::MakeGroundTexture({400, 300}, 13);
  int decoded = 0;
  const FrameSource source = [&](int index, DecodedFrame* f) {
    ++decoded;
    f->gray = FrameAt(tex, index % 20);
    return true;  // endless
  };
  Pipeline pipeline;
  BatchOutput out;
  EXPECT_THROW(RunBatch(source, &pipeline, &out,
                        [&](const FrameResultPtr& r) {
                          if (r->frame_index == 3) throw std::runtime_error("observer failed");
                        }),
               std::runtime_error);
  EXPECT_EQ(out.frames.size(), 4u);
  // Ahead of the observer: the frame stage's queue (1) and frame in hand (1), the decode queue
  // (2) and the decoder's frame in hand (1).
  EXPECT_LE(decoded, 4 + 5) << "only the queues and the frames in hand run ahead";
}

TEST(RunBatch, WithASinkEveryRowIsStreamedInOrderAndNoneIsKept) {
  const cv::Mat tex = test::MakeGroundTexture({400, 300}, 14);
  constexpr int kFrames = 9;
  const FrameSource source = [&](int index, DecodedFrame* f) {
    if (index >= kFrames) return false;
    f->gray = FrameAt(tex, index);
    f->time_s = index / 30.0;
    f->decode_ms = 0.5;
    return true;
  };
  Pipeline pipeline;
  BatchOutput out;
  std::vector<FrameRow> streamed;
  int detections = 0;
  int observed_before_row = 0;
  out.sink = [&](const FrameRow& row, const FrameResult& r) {
    EXPECT_EQ(row.frame_index, r.frame_index);
    EXPECT_EQ(row.detections, static_cast<int>(r.detection.detections.size()));
    detections += row.detections;
    streamed.push_back(row);
  };
  RunBatch(source, &pipeline, &out, [&](const FrameResultPtr& r) {
    // The sink has seen this frame's row before the observer sees its result.
    if (streamed.empty() || streamed.back().frame_index != r->frame_index) ++observed_before_row;
  });
  EXPECT_TRUE(out.frames.empty());
  EXPECT_TRUE(out.detections.empty());
  EXPECT_EQ(out.frames_done, kFrames);
  EXPECT_EQ(observed_before_row, 0);
  ASSERT_EQ(streamed.size(), static_cast<size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(streamed[static_cast<size_t>(i)].frame_index, i);
    EXPECT_DOUBLE_EQ(streamed[static_cast<size_t>(i)].timings.decode_ms, 0.5);
  }
  EXPECT_TRUE(streamed[4].homography_ok);

  // Without a sink the same rows are kept.
  Pipeline again;
  BatchOutput kept;
  RunBatch(source, &again, &kept);
  ASSERT_EQ(kept.frames.size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(kept.frames_done, kFrames);
  EXPECT_EQ(static_cast<int>(kept.detections.size()), detections);
  for (int i = 0; i < kFrames; ++i)
    EXPECT_EQ(kept.frames[static_cast<size_t>(i)].inliers,
              streamed[static_cast<size_t>(i)].inliers);
}

}  // namespace
}  // namespace aw
