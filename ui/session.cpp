#include "ui/session.hpp"

#include <atomic>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"

namespace aw::ui {
namespace {

constexpr size_t kCacheFrames = 6;
std::atomic<std::uint64_t> g_serial{1};

}  // namespace

ShownFramePtr MakeShownFrame(FrameResultPtr result, std::uint64_t params_version, bool heat) {
  auto shown = std::make_shared<ShownFrame>();
  shown->params_version = params_version;
  shown->serial = g_serial.fetch_add(1);
  if (heat && result && !result->detection.diff.empty()) {
    // Stretch so the threshold region is clearly visible: 0..64 grey levels -> full scale.
    // Inferno colours, and alpha rising with the difference so the frame shows through where
    // nothing moved.
    cv::Mat stretched, bgr;
    result->detection.diff.convertTo(stretched, CV_8U, 4.0);
    cv::applyColorMap(stretched, bgr, cv::COLORMAP_INFERNO);
    cv::Mat alpha;
    stretched.convertTo(alpha, CV_8U, 2.0, 40.0);
    alpha.setTo(0, result->detection.diff == 0);
    cv::Mat channels[4];
    cv::split(bgr, channels);
    const cv::Mat rgba_planes[4] = {channels[2], channels[1], channels[0], alpha};
    cv::merge(rgba_planes, 4, shown->heat_rgba);
  }
  shown->result = std::move(result);
  return shown;
}

Session::Session(std::unique_ptr<FrameProcessor> processor)
    : processor_(std::move(processor)), info_(processor_->Info()) {
  summaries_.resize(static_cast<size_t>(std::max(0, info_.frame_count)));
  worker_ = std::thread([this] { Run(); });
}

Session::~Session() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void Session::Request(int k, const Params& params, std::uint64_t version, int prefetch) {
  if (info_.frame_count <= 0) return;
  k = std::clamp(k, 0, info_.frame_count - 1);
  {
    std::lock_guard<std::mutex> lock(mu_);
    last_request_time_ = std::chrono::steady_clock::now();
    if (ShownFramePtr hit = Cached(k, version)) {
      latest_ = hit;
      has_request_ = false;  // anything queued is older than this
      const int next = k + prefetch;
      if (prefetch != 0 && next >= 0 && next < info_.frame_count && !Cached(next, version) &&
          !(running_ && running_req_.frame == next && running_req_.version == version)) {
        pending_ = Request_{next, params, version, 0, true};
        has_request_ = true;
      }
    } else if (running_ && running_req_.frame == k && running_req_.version == version) {
      adopt_running_ = true;  // being computed right now (a prefetch): show it when done
      has_request_ = false;
    } else {
      pending_ = Request_{k, params, version, prefetch, false};
      has_request_ = true;
    }
    if (version != last_version_) background_done_ = false;  // new parameters: a new pass
    last_version_ = version;
    if (version != summaries_version_) {
      for (FrameSummary& s : summaries_) s.stale = s.computed;
      summaries_version_ = version;
    }
  }
  cv_.notify_all();
}

ShownFramePtr Session::Latest() const {
  std::lock_guard<std::mutex> lock(mu_);
  return latest_;
}

bool Session::Busy() const {
  std::lock_guard<std::mutex> lock(mu_);
  return has_request_ || running_;
}

bool Session::WaitIdle(double timeout_s) const {
  std::unique_lock<std::mutex> lock(mu_);
  return idle_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                           [this] { return !has_request_ && !running_; });
}

std::vector<FrameSummary> Session::Summaries() const {
  std::lock_guard<std::mutex> lock(mu_);
  return summaries_;
}

std::shared_ptr<const ClipHistory> Session::History() const {
  std::lock_guard<std::mutex> lock(mu_);
  return history_;
}

std::string Session::LastError() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_error_;
}

ShownFramePtr Session::Cached(int k, std::uint64_t version) const {
  for (const ShownFramePtr& f : cache_)
    if (f->result && f->result->frame_index == k && f->params_version == version &&
        (!want_heat_.load() || !f->heat_rgba.empty() || f->result->detection.diff.empty()))
      return f;
  return nullptr;
}

void Session::Store(const ShownFramePtr& f) {
  cache_.push_front(f);
  while (cache_.size() > kCacheFrames) cache_.pop_back();
}

void Session::Run() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [this] { return stop_ || has_request_ || !background_done_; });
    if (stop_) return;
    if (!has_request_) {
      // Idle: after a quiet spell (a slider being dragged sends a request per UI frame), advance
      // the whole-clip pass by one frame, then look for requests again.
      if (std::chrono::steady_clock::now() - last_request_time_ < std::chrono::milliseconds(250)) {
        cv_.wait_for(lock, std::chrono::milliseconds(50));
        continue;
      }
      const Params params = running_req_.params;
      const std::uint64_t version = running_req_.version;
      lock.unlock();
      bool more = false;
      std::shared_ptr<const ClipHistory> snapshot;
      try {
        more = processor_->Background(params, 1);
        snapshot = processor_->History();
      } catch (const std::exception& e) {
        lock.lock();
        last_error_ = e.what();
        lock.unlock();
      }
      if (snapshot) {
        auto tagged = std::make_shared<ClipHistory>(*snapshot);
        tagged->params_version = version;
        snapshot = tagged;
      }
      lock.lock();
      if (snapshot) history_ = snapshot;
      background_done_ = !more;
      if (!has_request_) idle_cv_.notify_all();
      continue;
    }
    running_req_ = pending_;
    has_request_ = false;
    running_ = true;
    adopt_running_ = !running_req_.prefetch_only;
    const Request_ req = running_req_;
    lock.unlock();

    ShownFramePtr shown;
    std::string error;
    try {
      shown = MakeShownFrame(processor_->Compute(req.frame, req.params), req.version,
                             want_heat_.load());
    } catch (const std::exception& e) {
      error = e.what();
    }

    lock.lock();
    running_ = false;
    if (shown) {
      Store(shown);
      // A prefetched frame goes on screen only when the UI asked for it meanwhile.
      if (adopt_running_) latest_ = shown;
      const FrameResult& r = *shown->result;
      if (r.frame_index >= 0 && r.frame_index < static_cast<int>(summaries_.size())) {
        FrameSummary& s = summaries_[static_cast<size_t>(r.frame_index)];
        s.computed = true;
        s.stale = req.version != summaries_version_;
        s.decode_error = r.decode_error;
        s.no_homography = r.frame_index > 0 && !r.decode_error && !r.homography.ok &&
                          r.homography.status != HomographyStatus::kNotComputed;
        s.detections = static_cast<int>(r.detection.detections.size());
      }
    } else {
      last_error_ = error;
    }
    // Prefetch the next frame when nothing newer was asked for.
    if (!has_request_ && req.prefetch != 0) {
      const int next = req.frame + req.prefetch;
      if (next >= 0 && next < info_.frame_count && !Cached(next, req.version)) {
        pending_ = Request_{next, req.params, req.version, 0, true};
        has_request_ = true;
      }
    }
    if (!has_request_) idle_cv_.notify_all();
  }
}

}  // namespace aw::ui
