#include "ui/session.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/types/image_pool.hpp"

namespace aw::ui {
namespace {

constexpr size_t kCacheFrames = 6;
std::atomic<std::uint64_t> g_serial{1};

// Heat map colours: inferno over the difference stretched x4 (0..64 grey levels -> full scale),
// alpha rising with the difference so the frame shows through where nothing moved. One RGBA
// word per difference value (byte order R, G, B, A in memory).
const std::array<std::uint32_t, 256>& HeatLut() {
  static const std::array<std::uint32_t, 256> lut = [] {
    std::array<std::uint32_t, 256> t{};
    cv::Mat ramp(1, 256, CV_8U);
    for (int v = 0; v < 256; ++v) ramp.at<unsigned char>(0, v) = cv::saturate_cast<uchar>(4 * v);
    cv::Mat bgr;
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_INFERNO);
    for (int v = 0; v < 256; ++v) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(0, v);
      const int a = v == 0 ? 0 : std::min(255, 2 * ramp.at<unsigned char>(0, v) + 40);
      const unsigned char rgba[4] = {c[2], c[1], c[0], static_cast<unsigned char>(a)};
      std::memcpy(&t[static_cast<size_t>(v)], rgba, 4);
    }
    return t;
  }();
  return lut;
}

// Buffers for heat maps, reused once no ShownFrame or texture cache holds them.
ImagePool& HeatPool() {
  static ImagePool pool;
  return pool;
}
std::mutex g_heat_mu;

// A heat-map buffer of `size` from the pool.
void AcquireHeat(cv::Size size, cv::Mat* out) {
  std::lock_guard<std::mutex> lock(g_heat_mu);
  *out = HeatPool().Acquire(size, CV_8UC4);
}

// The palette entry at fraction v of a scale: 1..63 (0, transparent, is for "nothing").
size_t HeatIndex(double v) {
  return static_cast<size_t>(std::clamp(v * 63.0, 1.0, 63.0));
}

void MakeHeat(const cv::Mat& diff, cv::Mat* out) {
  AcquireHeat(diff.size(), out);
  const auto& lut = HeatLut();
  for (int y = 0; y < diff.rows; ++y) {
    const unsigned char* d = diff.ptr<unsigned char>(y);
    std::uint32_t* o = out->ptr<std::uint32_t>(y);
    for (int x = 0; x < diff.cols; ++x) o[x] = lut[d[x]];
  }
}

// A CV_32F grid as a heat map over 0..scale (at least one palette step where the value is > 0).
void MakeGridHeat(const cv::Mat& grid, double scale, cv::Mat* out) {
  AcquireHeat(grid.size(), out);
  const auto& lut = HeatLut();
  const double k = 1.0 / std::max(1e-9, scale);
  for (int y = 0; y < grid.rows; ++y) {
    const float* g = grid.ptr<float>(y);
    std::uint32_t* o = out->ptr<std::uint32_t>(y);
    for (int x = 0; x < grid.cols; ++x) o[x] = lut[g[x] > 0 ? HeatIndex(g[x] * k) : 0];
  }
}

std::shared_ptr<ShownFrame> NewShownFrame(FrameResultPtr result, std::uint64_t params_version,
                                          bool heat) {
  auto shown = std::make_shared<ShownFrame>();
  shown->params_version = params_version;
  shown->serial = g_serial.fetch_add(1);
  if (heat && result && !result->detection.diff.empty())
    MakeHeat(result->detection.diff, &shown->heat_rgba);
  if (result && !result->tbd.response_gl.empty())
    MakeGridHeat(result->tbd.response_gl, kTbdResponseScaleGl, &shown->tbd_response_rgba);
  if (result && !result->tbd.statistic_map.empty())
    MakeGridHeat(result->tbd.statistic_map, TbdStatisticScale(result->tbd.threshold),
                 &shown->tbd_statistic_rgba);
  shown->result = std::move(result);
  return shown;
}

}  // namespace

std::uint32_t HeatColor(double v) {
  return HeatLut()[HeatIndex(v)];
}

ShownFramePtr MakeShownFrame(FrameResultPtr result, std::uint64_t params_version, bool heat) {
  return NewShownFrame(std::move(result), params_version, heat);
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
    // Only a parameter change holds the whole-clip pass back (a slider being dragged); stepping
    // and playing do not, so tracks appear while a clip plays.
    if (version != last_request_version_) last_request_time_ = std::chrono::steady_clock::now();
    last_request_version_ = version;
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
        (!want_heat_.load() || !f->heat_rgba.empty() || f->result->detection.diff.empty()) &&
        (!want_color_.load() || !f->bgr.empty() || f->result->gray.empty()))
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
      // Idle: after a quiet spell in parameter changes (a slider being dragged sends a request
      // per UI frame), advance the whole-clip pass by one frame, then look for requests again.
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
      // An approximate result on screen is recomputed as soon as the exact one is possible, and
      // one without the sequence stages' output (tracks) as soon as the pass has its frame.
      bool redo = false;
      int redo_frame = -1;
      bool redo_approximate = false;
      const int pass_done = snapshot ? snapshot->frames_done : 0;
      const auto lacks_tracks = [&](const ShownFramePtr& f) {
        return f->params_version == version && f->result && !f->result->tracks &&
               f->result->frame_index < pass_done;
      };
      {
        std::lock_guard<std::mutex> g(mu_);
        if (latest_ && latest_->params_version == version && latest_->result &&
            (latest_->approximate || lacks_tracks(latest_))) {
          redo_frame = latest_->result->frame_index;
          redo_approximate = latest_->approximate;
        }
      }
      if (redo_frame >= 0)
        redo = !redo_approximate || processor_->ExactPossible(redo_frame, params);
      lock.lock();
      if (snapshot) history_ = snapshot;
      background_done_ = !more;
      cache_.erase(std::remove_if(cache_.begin(), cache_.end(), lacks_tracks), cache_.end());
      if (redo && !has_request_ && latest_ && latest_->result->frame_index == redo_frame) {
        cache_.erase(std::remove_if(cache_.begin(), cache_.end(),
                                    [](const ShownFramePtr& f) { return f->approximate; }),
                     cache_.end());
        pending_ = Request_{redo_frame, params, version, 0, false};
        has_request_ = true;
      }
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
    bool cancelled = false;
    const auto c0 = std::chrono::steady_clock::now();
    try {
      FrameResultPtr r = processor_->Compute(req.frame, req.params);
      const bool approximate = processor_->LastComputeApproximate();
      // Cancel: a newer request for this frame arrived while it ran; skip the viewport images
      // and go straight to the newer one.
      {
        std::lock_guard<std::mutex> g(mu_);
        cancelled = has_request_ && !pending_.prefetch_only && pending_.version != req.version &&
                    pending_.frame == req.frame;
      }
      if (!cancelled) {
        auto s = NewShownFrame(std::move(r), req.version, want_heat_.load());
        s->approximate = approximate;
        if (want_color_.load()) s->bgr = processor_->ColorFrame(req.frame);
        shown = std::move(s);
      }
    } catch (const std::exception& e) {
      error = e.what();
    }

    last_compute_ms_.store(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count());
    lock.lock();
    running_ = false;
    if (cancelled) {
      cancelled_.fetch_add(1);
    } else if (shown) {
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
