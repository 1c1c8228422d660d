// Google Benchmark micro-benchmarks of aerowatch's stages at 640x480, 1280x720 and 1920x1080 on
// a textured synthetic frame pair (the second frame is the first under a small known
// homography, plus a moving bright blob). Run by hand: build/release/tests/bench/aw_microbench.
// Stage timers inside one call (Detector::Run covers warp, difference, threshold, morphology and
// labelling) are reported as counters with the stage name, milliseconds per call.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/detect/detector.hpp"
#include "core/detect/perspective_warp.hpp"
#include "core/features/feature_tracker.hpp"
#include "core/homography/homography.hpp"
#include "core/homography/photometric_refine.hpp"
#include "core/params/params.hpp"
#include "core/tbd/tbd.hpp"
#include "core/track/tracker.hpp"

namespace {

struct Pair {
  cv::Mat prev, curr;
  cv::Matx33d curr_from_prev;
};

// Multi-scale smoothed noise (cluttered ground) and the same under a small rotation + shift.
const Pair& FramePair(int w, int h) {
  static std::map<int, Pair> cache;
  auto it = cache.find(w);
  if (it != cache.end()) return it->second;
  cv::RNG rng(7);
  cv::Mat acc(h, w, CV_32F, cv::Scalar(0));
  for (int s = 4; s <= 64; s *= 2) {
    cv::Mat small(h / s + 2, w / s + 2, CV_32F);
    rng.fill(small, cv::RNG::UNIFORM, 0, 255.0 / 4);
    cv::Mat big;
    cv::resize(small, big, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
    acc += big;
  }
  Pair p;
  acc.convertTo(p.prev, CV_8U);
  const double a = 0.004;
  p.curr_from_prev =
      cv::Matx33d(std::cos(a), -std::sin(a), 3.0, std::sin(a), std::cos(a), -2.0, 0, 0, 1);
  cv::warpPerspective(p.prev, p.curr, cv::Mat(p.curr_from_prev), p.prev.size(), cv::INTER_LINEAR,
                      cv::BORDER_REFLECT);
  cv::circle(p.curr, cv::Point(w / 3, h / 3), std::max(4, w / 160), cv::Scalar(250), cv::FILLED);
  return cache.emplace(w, std::move(p)).first->second;
}

void SizeArgs(benchmark::internal::Benchmark* b) {
  b->Args({640, 480})->Args({1280, 720})->Args({1920, 1080})->Unit(benchmark::kMillisecond);
}

// Feature stage: pyramid, LK forward+backward, management and replenishment, alternating the
// two frames so there is always flow to track.
void BM_Features(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const aw::Params params;
  aw::FeatureTracker tracker;
  aw::FeatureFrame ff;
  aw::StageTimings t, sum;
  tracker.Process(p.prev, params.features, &ff, &t);
  bool odd = true;
  for (auto _ : state) {
    t = {};
    tracker.Process(odd ? p.curr : p.prev, params.features, &ff, &t);
    odd = !odd;
    sum.pyramid_ms += t.pyramid_ms;
    sum.flow_ms += t.flow_ms;
    sum.features_ms += t.features_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["pyramid_ms"] = sum.pyramid_ms / n;
  state.counters["flow_ms"] = sum.flow_ms / n;
  state.counters["manage_ms"] = sum.features_ms / n;
}
BENCHMARK(BM_Features)->Apply(SizeArgs);

// Pyramidal LK alone on 300 corners (forward only).
void BM_Flow(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::vector<cv::Point2f> pts, out;
  cv::goodFeaturesToTrack(p.prev, pts, 300, 0.01, 10);
  std::vector<unsigned char> status;
  std::vector<float> err;
  std::vector<cv::Mat> pyr_a, pyr_b;
  cv::buildOpticalFlowPyramid(p.prev, pyr_a, cv::Size(21, 21), 3);
  cv::buildOpticalFlowPyramid(p.curr, pyr_b, cv::Size(21, 21), 3);
  for (auto _ : state) {
    cv::calcOpticalFlowPyrLK(pyr_a, pyr_b, pts, out, status, err);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Flow)->Apply(SizeArgs);

// Robust normalised DLT on the true correspondences of 300 corners, 10% outliers.
void BM_Homography(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::vector<cv::Point2f> a, b;
  cv::RNG rng(3);
  for (int i = 0; i < 300; ++i) {
    const cv::Point2f q(rng.uniform(0.f, static_cast<float>(p.prev.cols)),
                        rng.uniform(0.f, static_cast<float>(p.prev.rows)));
    const cv::Point2d r = aw::ApplyHomography(p.curr_from_prev, cv::Point2d(q));
    a.push_back(q);
    b.emplace_back(static_cast<float>(r.x + rng.gaussian(0.3) + (i % 10 == 0 ? 25 : 0)),
                   static_cast<float>(r.y + rng.gaussian(0.3)));
  }
  const aw::Params params;
  aw::HomographyEstimator est;
  aw::HomographyResult hr;
  for (auto _ : state) {
    est.Estimate(a, b, p.prev.size(), params.homography, &hr);
    benchmark::DoNotOptimize(hr.inliers);
  }
}
BENCHMARK(BM_Homography)->Apply(SizeArgs);

// Direct-alignment refinement (homography.photometric_*: 3 steps, 3000 samples, pyramid level
// 1) from the true homography with a 0.7 px translation error.
void BM_PhotometricRefine(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat prev1, curr1;
  cv::pyrDown(p.prev, prev1);
  cv::pyrDown(p.curr, curr1);
  aw::HomographyParams hp;
  hp.photometric_iterations = 3;
  aw::PhotometricRefiner refiner;
  const cv::Matx33d start = cv::Matx33d(1, 0, 0.5, 0, 1, -0.5, 0, 0, 1) * p.curr_from_prev;
  for (auto _ : state) {
    cv::Matx33d h = start;
    const aw::PhotometricRefineResult r = refiner.Refine(prev1, curr1, 1, p.prev.size(), hp, &h);
    benchmark::DoNotOptimize(r.applied);
  }
}
BENCHMARK(BM_PhotometricRefine)->Apply(SizeArgs);

// One warpPerspective of the previous frame (bilinear), buffer reused.
void BM_Warp(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat warped;
  for (auto _ : state) {
    cv::warpPerspective(p.prev, warped, cv::Mat(p.curr_from_prev), p.prev.size());
    benchmark::DoNotOptimize(warped.data);
  }
}
BENCHMARK(BM_Warp)->Apply(SizeArgs);

// Our bit-exact re-implementation of the same warp (core/detect/perspective_warp.hpp), one thread.
void BM_WarpExact(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat warped;
  for (auto _ : state) {
    aw::WarpPerspectiveExact(p.prev, p.curr_from_prev, p.prev.size(), &warped);
    benchmark::DoNotOptimize(warped.data);
  }
}
BENCHMARK(BM_WarpExact)->Apply(SizeArgs);

// The fused pass (FrameDifferencer: valid region, brightness fit, warp + compensation +
// |difference| + mask + noise histogram), default params.
void BM_FusedDifference(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const aw::Params params;
  aw::FrameDifferencer differencer;
  aw::ImagePool pool;
  aw::DifferenceImages images;
  for (auto _ : state) {
    differencer.Run(p.prev, p.curr, p.curr_from_prev, params.detect, &pool, &images, nullptr);
    benchmark::DoNotOptimize(images.diff.data);
  }
}
BENCHMARK(BM_FusedDifference)->Apply(SizeArgs);

// What the fused pass replaces: warpPerspective, the fit on the warped image, convertTo,
// absdiff, the mask and the masked noise histogram as separate full-image passes.
void BM_UnfusedDifference(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat warped, plain, diff;
  cv::Mat valid(p.prev.size(), CV_8UC1, cv::Scalar(0));
  valid(cv::Rect(8, 8, valid.cols - 16, valid.rows - 16)).setTo(255);
  aw::GainFitScratch fit;
  for (auto _ : state) {
    cv::warpPerspective(p.prev, warped, cv::Mat(p.curr_from_prev), p.prev.size());
    const aw::GainOffset g = aw::FitGainOffset(warped, p.curr, valid, &fit);
    warped.convertTo(warped, CV_8U, g.gain, g.offset);
    cv::absdiff(p.curr, warped, plain);
    cv::bitwise_and(plain, valid, diff);
    benchmark::DoNotOptimize(aw::MaskedQuantileInterpolated(plain, valid, 0.5, nullptr));
  }
}
BENCHMARK(BM_UnfusedDifference)->Apply(SizeArgs);

// The brightness fit alone: the joint-histogram fit the differencer runs against the
// reference fit on the sample list (same result, bit for bit; tests/difference_kernels_test).
void GainFitInputs(const Pair& p, cv::Mat* warped, cv::Mat* valid) {
  aw::WarpPerspectiveExact(p.prev, p.curr_from_prev, p.prev.size(), warped);
  *valid = cv::Mat(p.prev.size(), CV_8UC1, cv::Scalar(0));
  (*valid)(cv::Rect(8, 8, valid->cols - 16, valid->rows - 16)).setTo(255);
}
void BM_GainFitJoint(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat warped, valid;
  GainFitInputs(p, &warped, &valid);
  aw::GainFitScratch fit;
  for (auto _ : state) benchmark::DoNotOptimize(aw::FitGainOffset(warped, p.curr, valid, &fit));
}
BENCHMARK(BM_GainFitJoint)->Apply(SizeArgs);
void BM_GainFitSamples(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat warped, valid;
  GainFitInputs(p, &warped, &valid);
  aw::GainFitScratch fit;
  for (auto _ : state) {
    aw::CollectGainSamples(warped, p.curr, valid, &fit);
    benchmark::DoNotOptimize(aw::FitGainOffsetSamples(&fit));
  }
}
BENCHMARK(BM_GainFitSamples)->Apply(SizeArgs);

// The whole detection stage (warp, difference, threshold, morphology, labelling), default
// params; the sub-stage times are counters.
void BM_Detection(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const aw::Params params;
  aw::HomographyResult hr;
  hr.ok = true;
  hr.status = aw::HomographyStatus::kOk;
  hr.curr_from_prev = p.curr_from_prev;
  aw::Detector det;
  aw::DetectionFrame df;
  aw::StageTimings t, sum;
  for (auto _ : state) {
    t = {};
    df = {};
    det.Run(p.prev, p.curr, hr, params.detect, &df, &t);
    sum.warp_ms += t.warp_ms;
    sum.difference_ms += t.difference_ms;
    sum.threshold_ms += t.threshold_ms;
    sum.morphology_ms += t.morphology_ms;
    sum.blobs_ms += t.blobs_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["warp_ms"] = sum.warp_ms / n;
  state.counters["diff_ms"] = sum.difference_ms / n;
  state.counters["threshold_ms"] = sum.threshold_ms / n;
  state.counters["morph_ms"] = sum.morphology_ms / n;
  state.counters["label_ms"] = sum.blobs_ms / n;
}
BENCHMARK(BM_Detection)->Apply(SizeArgs);

// Difference + morphology alone with OpenCV primitives (buffers reused), for comparison.
void BM_DifferenceMorphology(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat diff, mask, tmp;
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  for (auto _ : state) {
    cv::absdiff(p.prev, p.curr, diff);
    cv::threshold(diff, mask, 25, 255, cv::THRESH_BINARY);
    cv::erode(mask, tmp, k);
    cv::dilate(tmp, mask, k, cv::Point(-1, -1), 2);
    benchmark::DoNotOptimize(mask.data);
  }
}
BENCHMARK(BM_DifferenceMorphology)->Apply(SizeArgs);

// connectedComponentsWithStats on a mask with a few hundred blobs.
void BM_Labelling(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  cv::RNG rng(5);
  for (int i = 0; i < 300; ++i)
    cv::circle(mask, cv::Point(rng.uniform(0, w), rng.uniform(0, h)), rng.uniform(1, 6),
               cv::Scalar(255), cv::FILLED);
  cv::Mat labels, stats, centroids;
  for (auto _ : state) {
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    benchmark::DoNotOptimize(n);
  }
}
BENCHMARK(BM_Labelling)->Apply(SizeArgs);

// One tracker step with 8 detections (two moving consistently, six clutter), size-scaled.
void BM_Tracking(benchmark::State& state) {
  const double sx = static_cast<double>(state.range(0)) / 640.0;
  const aw::Params params;
  aw::Tracker tracker(params);
  std::vector<aw::Detection> dets(8);
  cv::RNG rng(9);
  int frame = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < dets.size(); ++i) {
      const double x = i < 2 ? (100 + 2.0 * frame + 200.0 * static_cast<double>(i)) * sx
                             : rng.uniform(0.0, 600.0) * sx;
      const double y = i < 2 ? 200 * sx : rng.uniform(0.0, 440.0) * sx;
      const double s = i < 2 ? 8 + 0.05 * frame : 5;
      dets[i].bbox_px = cv::Rect2d(x, y, s * sx, s * sx);
      dets[i].area_px = s * s * sx * sx;
      dets[i].centroid_px = cv::Point2d(x + s * sx / 2, y + s * sx / 2);
    }
    aw::TrackerInput in;
    in.frame_index = frame;
    in.time_s = frame / 30.0;
    in.detections = &dets;
    in.homography_ok = true;
    benchmark::DoNotOptimize(tracker.Step(in).warnings);
    if (++frame == 300) {
      state.PauseTiming();
      tracker = aw::Tracker(params);
      frame = 0;
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_Tracking)->Apply(SizeArgs);

// TBD channel (core/tbd), default parameters: the small-target filter alone (three pyramid
// levels of close-minus-open, both polarities, pooled into cells), and the whole channel per
// frame (filter, standardisation, rotation from the homography, integration, candidates),
// alternating the two frames.
void BM_TbdFilter(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const aw::TbdParams params;
  aw::SmallTargetFilter filter;
  filter.Run(p.prev, params);
  bool odd = true;
  for (auto _ : state) {
    filter.Run(odd ? p.curr : p.prev, params);
    odd = !odd;
    benchmark::DoNotOptimize(filter.pooled(aw::Polarity::kDark).data);
  }
}
BENCHMARK(BM_TbdFilter)->Apply(SizeArgs);

void BM_TbdChannel(benchmark::State& state) {
  const Pair& p = FramePair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const aw::TbdParams params;
  aw::TbdChannel channel;
  std::vector<aw::TbdCandidate> cands;
  channel.Process(p.prev, p.curr_from_prev, true, params, &cands);
  bool odd = true;
  for (auto _ : state) {
    channel.Process(odd ? p.curr : p.prev, odd ? p.curr_from_prev : p.curr_from_prev.inv(), true,
                    params, &cands);
    odd = !odd;
    benchmark::DoNotOptimize(cands.data());
  }
}
BENCHMARK(BM_TbdChannel)->Apply(SizeArgs);

}  // namespace

BENCHMARK_MAIN();
