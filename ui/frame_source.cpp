#include "ui/frame_source.hpp"

#include <chrono>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/error.hpp"

namespace aw::ui {
namespace {

// Decodes the clip forward with OpenCV (never seeking by CAP_PROP_POS_FRAMES: a backward jump
// reopens the file and decodes forward). Produces FrameResults holding only the frames.
// Stand-in until core's frame-exact VideoSource and the detection pipeline are merged.
class DecodeOnlyProcessor : public FrameProcessor {
 public:
  explicit DecodeOnlyProcessor(const std::string& path) : path_(path) {
    Reopen();
    info_.fps = cap_.get(cv::CAP_PROP_FPS);
    if (!(info_.fps > 0 && info_.fps < 1000)) info_.fps = 30.0;
    info_.width_px = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
    info_.height_px = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
    // Count by decoding headers once: container frame counts are estimates.
    int n = 0;
    while (cap_.grab()) ++n;
    if (n == 0) throw Error(ExitCode::kInputError, path + ": no decodable video frames");
    info_.frame_count = n;
    Reopen();
  }

  ClipInfo Info() const override { return info_; }

  FrameResultPtr Compute(int k, const Params& /*params*/) override {
    auto result = std::make_shared<FrameResult>();
    result->frame_index = k;
    result->time_s = k / info_.fps;
    const auto t0 = std::chrono::steady_clock::now();
    if (k > 0) result->prev_gray = Gray(k - 1);
    result->gray = Gray(k);
    result->decode_error = result->gray.empty();
    result->timings.decode_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }

 private:
  void Reopen() {
    cap_.release();
    if (!cap_.open(path_, cv::CAP_FFMPEG) && !cap_.open(path_))
      throw Error(ExitCode::kInputError, path_ + ": cannot open as a video");
    next_ = 0;
  }

  cv::Mat Gray(int k) {
    if (k == last_index_) return last_gray_;
    if (k == last_index_ - 1 && !prev_gray_.empty()) return prev_gray_;
    if (k < next_) Reopen();
    cv::Mat bgr;
    while (next_ <= k) {
      if (!cap_.read(bgr)) return {};
      ++next_;
      if (next_ - 1 >= k - 1) {
        prev_gray_ = last_gray_;
        last_index_ = next_ - 1;
        cv::Mat gray;
        if (bgr.channels() == 1)
          gray = bgr.clone();
        else
          cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
        last_gray_ = gray;
      }
    }
    return last_index_ == k ? last_gray_ : cv::Mat();
  }

  std::string path_;
  cv::VideoCapture cap_;
  ClipInfo info_;
  int next_ = 0;
  int last_index_ = -1;
  cv::Mat last_gray_, prev_gray_;
};

}  // namespace

std::unique_ptr<FrameProcessor> OpenClip(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error(ExitCode::kInputError, path + ": no such file");
  if (std::filesystem::is_directory(path, ec))
    throw Error(ExitCode::kInputError, path + ": is a directory, expected a video file");
  return std::make_unique<DecodeOnlyProcessor>(path);
}

}  // namespace aw::ui
