#include "core/pipeline/pipeline.hpp"

#include <chrono>

#include <opencv2/imgproc.hpp>

namespace aw {

void FrameStage::Run(const cv::Mat& gray, const FeatureParams& fp, const HomographyParams& hp,
                     FeatureFrame* features, HomographyResult* homography, StageTimings* timings) {
  const bool had_prev = tracker_.has_previous();
  tracker_.Process(gray, fp, features, timings);
  const auto t0 = std::chrono::steady_clock::now();
  if (had_prev) {
    estimator_.Estimate(features->kept_prev_px, features->kept_curr_px, gray.size(), hp,
                        homography);
    if (homography->ok && hp.photometric_iterations > 0) Refine(gray.size(), hp, homography);
  } else {
    *homography = HomographyResult{};
    homography->reason = "first frame: nothing to compare with";
  }
  if (timings)
    timings->homography_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void FrameStage::Refine(cv::Size image, const HomographyParams& hp, HomographyResult* h) {
  const cv::Mat prev = tracker_.PyramidLevel(hp.photometric_level, true);
  const cv::Mat curr = tracker_.PyramidLevel(hp.photometric_level, false);
  if (prev.empty() || curr.empty()) {
    h->photometric_note = "pyramid level " + std::to_string(hp.photometric_level) + " not built";
    return;
  }
  cv::Matx33d refined = h->curr_from_prev;
  const PhotometricRefineResult r =
      refiner_.Refine(prev, curr, hp.photometric_level, image, hp, &refined);
  h->photometric_shift_px = r.shift_px;
  if (!r.applied) {
    h->photometric_note = r.reason;
    return;
  }
  std::string why;
  if (CheckPlausible(refined, image, hp, &why) != HomographyStatus::kOk) {
    h->photometric_note = "refined model implausible: " + why;
    return;
  }
  h->curr_from_prev = refined;
  h->photometric_refined = true;
}

FrameResultPtr Pipeline::Process(int frame_index, double time_s, const cv::Mat& gray) {
  return FinishFrame(BeginFrame(frame_index, time_s, gray));
}

std::shared_ptr<FrameResult> Pipeline::BeginFrame(int frame_index, double time_s,
                                                  const cv::Mat& gray_in) {
  auto r = std::make_shared<FrameResult>();
  r->frame_index = frame_index;
  r->time_s = time_s;
  cv::Mat gray = gray_in;
  if (gray.type() != CV_8UC1) {
    if (gray.channels() == 3)
      cv::cvtColor(gray_in, gray, cv::COLOR_BGR2GRAY);
    else if (gray.channels() == 4)
      cv::cvtColor(gray_in, gray, cv::COLOR_BGRA2GRAY);
    if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
  }
  if (last_index_ >= 0 && frame_index != last_index_ + 1) Reset();
  if (!prev_gray_.empty() && prev_gray_.size() != gray.size()) Reset();
  r->gray = gray;
  r->prev_gray = prev_gray_;
  frame_stage_.Run(gray, params_.features, params_.homography, &r->features, &r->homography,
                   &r->timings);
  r->baseline = baseline_.Advance(gray, r->homography);
  if (!r->baseline.usable() && r->homography.fallback && !prev_gray_.empty()) {
    // No usable homography, but a lower-DOF model: difference against the previous frame with
    // it, on the low-texture part of the frame only (core/detect/texture_mask.hpp).
    r->baseline.gray = prev_gray_;
    r->baseline.curr_from_base = r->homography.fallback_curr_from_prev;
    r->baseline.frames = 1;
    r->baseline.low_texture = texture_.LowTextureMask(gray, params_.homography);
  }
  prev_gray_ = gray;
  last_index_ = frame_index;
  return r;
}

FrameResultPtr Pipeline::FinishFrame(std::shared_ptr<FrameResult> r) {
  if (!r->decode_error)
    detector_.Run(r->gray, r->baseline, params_.detect, &r->detection, &r->timings);
  if (params_.tbd.enabled) RunTbd(r.get());
  return r;
}

void Pipeline::RunTbd(FrameResult* r) {
  if (r->decode_error || r->gray.empty()) {
    tbd_last_index_ = -1;  // the next good frame starts the integration afresh
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (tbd_last_index_ < 0 || r->frame_index != tbd_last_index_ + 1) tbd_.Reset();
  tbd_last_index_ = r->frame_index;
  tbd_.Process(r->gray, r->homography.curr_from_prev, r->homography.ok, params_.tbd,
               &tbd_candidates_);
  r->tbd.ran = true;
  r->tbd.threshold = params_.tbd.threshold;
  r->tbd.detections.clear();
  r->tbd.statistic.clear();
  for (const TbdCandidate& c : tbd_candidates_) {
    r->tbd.detections.push_back(ToDetection(c));
    r->tbd.statistic.push_back(c.statistic);
  }
  if (keep_tbd_maps_) {
    // Fresh matrices: the result is shared read-only once published.
    const SmallTargetFilter& f = tbd_.filter();
    r->tbd.cell_px = f.cell_px();
    r->tbd.response_gl = cv::Mat();
    r->tbd.statistic_map = cv::Mat();
    cv::max(f.pooled(Polarity::kDark), f.pooled(Polarity::kBright), r->tbd.response_gl);
    cv::max(tbd_.statistic(Polarity::kDark), tbd_.statistic(Polarity::kBright),
            r->tbd.statistic_map);
  }
  r->timings.tbd_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

FrameResultPtr Pipeline::ProcessDecodeError(int frame_index, double time_s) {
  return BeginDecodeError(frame_index, time_s);
}

std::shared_ptr<FrameResult> Pipeline::BeginDecodeError(int frame_index, double time_s) {
  auto r = std::make_shared<FrameResult>();
  r->frame_index = frame_index;
  r->time_s = time_s;
  r->decode_error = true;
  r->homography.reason = "frame could not be decoded";
  Reset();
  last_index_ = frame_index;
  return r;
}

FrameResultPtr Pipeline::Redetect(const FrameResult& r, const DetectParams& detect) {
  auto out = std::make_shared<FrameResult>(r);
  detector_.Run(r.gray, r.baseline, detect, &out->detection, &out->timings);
  return out;
}

void Pipeline::Reset() {
  frame_stage_.Reset();
  baseline_.Reset();
  prev_gray_ = cv::Mat();
  last_index_ = -1;
}

Pipeline::Checkpoint Pipeline::Save() const {
  Checkpoint c;
  c.frame_index = last_index_;
  c.features = frame_stage_.Save();
  return c;
}

void Pipeline::Restore(const Checkpoint& c) {
  Reset();
  frame_stage_.Restore(c.features, params_.features);
  prev_gray_ = c.features.gray;
  baseline_.Seed(prev_gray_);
  last_index_ = c.frame_index;
}

}  // namespace aw
