// The pipeline worker: one thread that computes frame results off the UI thread. The UI thread
// posts requests (frame, parameters) and picks up finished, immutable results; no lock is held
// while a stage runs.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ui/frame_source.hpp"

namespace aw::ui {

// One frame ready to draw: the pipeline's result plus the images derived from it for the
// viewport, made on the worker so the UI thread only uploads.
struct ShownFrame {
  FrameResultPtr result;
  cv::Mat heat_rgba;  // result->detection.diff as a heat map (CV_8UC4 RGBA, alpha ~ diff)
  // result->tbd's grids (when it has them) as heat maps, one texel per cell (CV_8UC4 RGBA):
  // the filter response over 0..kTbdResponseScaleGl grey levels, the statistic over
  // 0..TbdStatisticScale(threshold); the palette of heat_rgba, its top at the scale's end.
  cv::Mat tbd_response_rgba;
  cv::Mat tbd_statistic_rgba;
  cv::Mat bgr;  // the frame in colour (CV_8UC3 BGR) when the source has it, else empty
  // The frame stage did not start from a sequential run's state (far seek ahead of the
  // background pass): features, homography and detections may differ from the exact result,
  // which replaces this one once the pass has got there.
  bool approximate = false;
  std::uint64_t params_version = 0;  // the parameter version it was computed with
  std::uint64_t serial = 0;          // unique per ShownFrame (texture caches key on it)
};
using ShownFramePtr = std::shared_ptr<const ShownFrame>;

// The ends of the tbd heat maps' scales: grey levels of filter response, and statistic (twice
// the threshold the candidates reach, so the threshold sits mid-scale).
inline constexpr double kTbdResponseScaleGl = 64.0;
inline double TbdStatisticScale(double threshold) {
  return 2.0 * threshold;
}
// The heat palette at fraction v (0..1) of a scale, as RGBA (the colour the heat maps use).
std::uint32_t HeatColor(double v);

// Derives the viewport images from a result (what the worker does after each Compute).
// The heat map is made only when `heat` (the difference layer is on screen).
ShownFramePtr MakeShownFrame(FrameResultPtr result, std::uint64_t params_version, bool heat = true);

class Session {
 public:
  explicit Session(std::unique_ptr<FrameProcessor> processor);
  ~Session();  // stops and joins the worker
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const ClipInfo& info() const { return info_; }

  // Asks for frame k under `params` (identified by `version`, increasing). Replaces any
  // request not yet started. `prefetch` (+1/-1/0): after k, compute k+prefetch ahead.
  void Request(int k, const Params& params, std::uint64_t version, int prefetch = 0);

  // The newest finished frame for the latest request, or the previous one while it is being
  // computed (then it is stale: compare its index and params_version). Null before the first.
  ShownFramePtr Latest() const;

  // Whether results need the difference heat map (the layer is visible). Set by the UI.
  void SetWantHeat(bool on) { want_heat_.store(on); }
  // Whether results carry the colour frame (ShownFrame::bgr). Set by the UI.
  void SetWantColor(bool on) { want_color_.store(on); }

  // FrameProcessor::SetIncrementalReplay of the processor.
  void SetIncrementalReplay(bool on) { processor_->SetIncrementalReplay(on); }

  // Results computed and then dropped because a newer request had arrived meanwhile.
  int cancelled() const { return cancelled_.load(); }
  // Wall time of the last foreground computation (Compute + viewport images), milliseconds.
  double last_compute_ms() const { return last_compute_ms_.load(); }

  // True while a request is queued or running.
  bool Busy() const;
  // Blocks until no request is queued or running, at most `timeout_s`. True when idle.
  bool WaitIdle(double timeout_s) const;

  // Timeline marks, one per frame (copy).
  std::vector<FrameSummary> Summaries() const;
  // The processor's whole-clip pass (null when it has none), tagged with its params version.
  std::shared_ptr<const ClipHistory> History() const;
  // The last error the processor threw, one line ("" = none).
  std::string LastError() const;

 private:
  struct Request_ {
    int frame = 0;
    Params params;
    std::uint64_t version = 0;
    int prefetch = 0;
    bool prefetch_only = false;  // computed ahead: cached, not put on screen
  };
  void Run();
  ShownFramePtr Cached(int k, std::uint64_t version) const;  // lock held
  void Store(const ShownFramePtr& f);                        // lock held

  std::unique_ptr<FrameProcessor> processor_;
  ClipInfo info_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  mutable std::condition_variable idle_cv_;
  bool has_request_ = false;
  bool running_ = false;
  bool stop_ = false;
  Request_ pending_;
  Request_ running_req_;
  bool adopt_running_ = false;
  ShownFramePtr latest_;
  std::deque<ShownFramePtr> cache_;  // a few recent frames (prefetch, stepping back and forth)
  std::vector<FrameSummary> summaries_;
  std::uint64_t summaries_version_ = 0;
  std::string last_error_;
  std::shared_ptr<const ClipHistory> history_;
  bool background_done_ = false;
  std::uint64_t last_version_ = 0;
  std::chrono::steady_clock::time_point last_request_time_{};  // of the last parameter change
  std::uint64_t last_request_version_ = 0;
  std::atomic<bool> want_heat_{false};
  std::atomic<bool> want_color_{false};
  std::atomic<int> cancelled_{0};
  std::atomic<double> last_compute_ms_{0};
  std::thread worker_;
};

}  // namespace aw::ui
