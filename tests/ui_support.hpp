// Helpers for the headless ui tests: a deterministic synthetic frame processor and scripted
// input into the real App through ImGui's IO.
#pragma once

#include <imgui.h>

#include <opencv2/imgproc.hpp>

#include "ui/app.hpp"
#include "ui/key_bindings.hpp"

namespace aw::test {

// Frames of a fixed textured scene with one bright square moving right; each result carries a
// mask (the square), a raw mask (square plus speckle), one detection, features and a diff.
class SyntheticProcessor : public ui::FrameProcessor {
 public:
  explicit SyntheticProcessor(int frames = 40, cv::Size size = {640, 360}) : size_(size) {
    info_.frame_count = frames;
    info_.fps = 25;
    info_.width_px = size.width;
    info_.height_px = size.height;
    background_.create(size, CV_8U);
    cv::RNG rng(7);
    cv::Mat noise(size / 8, CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 40, 200);
    cv::resize(noise, background_, size, 0, 0, cv::INTER_CUBIC);
  }
  ui::ClipInfo Info() const override { return info_; }
  FrameResultPtr Compute(int k, const Params& /*params*/) override {
    auto r = std::make_shared<FrameResult>();
    r->frame_index = k;
    r->time_s = k / info_.fps;
    r->gray = background_.clone();
    const cv::Rect box(100 + 4 * k, 150, 40, 30);
    cv::rectangle(r->gray, box, cv::Scalar(250), cv::FILLED);
    r->detection.ran = true;
    r->detection.mask = cv::Mat::zeros(size_, CV_8U);
    cv::rectangle(r->detection.mask, box, cv::Scalar(255), cv::FILLED);
    r->detection.mask_raw = r->detection.mask.clone();
    for (int i = 0; i < 20; ++i)
      r->detection.mask_raw.at<unsigned char>(20 + 7 * i, 30 + 13 * i) = 255;
    r->detection.diff = cv::Mat::zeros(size_, CV_8U);
    cv::rectangle(r->detection.diff, box, cv::Scalar(60), cv::FILLED);
    r->detection.threshold_used = 25;
    Detection d;
    d.bbox_px = cv::Rect2d(box.x, box.y, box.width, box.height);
    d.area_px = box.area();
    d.centroid_px = cv::Point2d(box.x + box.width / 2.0, box.y + box.height / 2.0);
    d.mean_diff = 60;
    r->detection.detections.push_back(d);
    for (int i = 0; i < 12; ++i) {
      const cv::Point2f p(50.0f + 45.0f * static_cast<float>(i),
                          60.0f + 20.0f * static_cast<float>(i % 3));
      r->features.kept_prev_px.push_back(p - cv::Point2f(3, 1));
      r->features.kept_curr_px.push_back(p);
    }
    r->features.new_px = {{500, 300}, {520, 310}};
    r->features.discarded = {{{600, 20}, {630, 20}, DiscardReason::kBorder}};
    r->homography.ok = k > 0;
    r->homography.status = k > 0 ? HomographyStatus::kOk : HomographyStatus::kNotComputed;
    r->homography.inliers = 12;
    r->homography.matches = 12;
    return r;
  }

 private:
  cv::Size size_;
  ui::ClipInfo info_;
  cv::Mat background_;
};

// One UI frame with `key` held (pressed this frame), then one with it released.
inline void PressKey(ui::App* app, ui::Key key, bool shift = false) {
  ImGuiIO& io = ImGui::GetIO();
  io.KeyShift = shift;
  io.KeysDown[static_cast<int>(key)] = true;
  app->RunFrame(1.0 / 60);
  io.KeysDown[static_cast<int>(key)] = false;
  io.KeyShift = false;
  app->RunFrame(1.0 / 60);
}

// A left click at a screen position (press frame, release frame).
inline void Click(ui::App* app, ImVec2 at) {
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = at;
  app->RunFrame(1.0 / 60);
  io.MouseDown[0] = true;
  app->RunFrame(1.0 / 60);
  io.MouseDown[0] = false;
  app->RunFrame(1.0 / 60);
}

// Mean absolute difference per channel between two images of one size and type.
inline double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

}  // namespace aw::test
