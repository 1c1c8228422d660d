#include "core/pipeline/batch.hpp"

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace aw {
namespace {

// Frames decoded ahead on a second thread, at most kAhead waiting, handed over in order. The
// decoder's end of stream and its exceptions are delivered after the frames before them.
class DecodeAhead {
 public:
  static constexpr size_t kAhead = 2;

  DecodeAhead(const FrameSource& source, int first_index)
      : source_(source), thread_([this, first_index] { Produce(first_index); }) {}
  ~DecodeAhead() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  DecodeAhead(const DecodeAhead&) = delete;
  DecodeAhead& operator=(const DecodeAhead&) = delete;

  // The next frame; false at the end of the stream. Rethrows the source's exception.
  bool Pop(DecodedFrame* frame) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return !queue_.empty() || done_; });
    if (queue_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    *frame = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    cv_.notify_all();
    return true;
  }

 private:
  void Produce(int index) {
    try {
      for (;; ++index) {
        DecodedFrame f;
        if (!source_(index, &f)) break;
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [this] { return queue_.size() < kAhead || stop_; });
        if (stop_) return;
        queue_.push_back(std::move(f));
        lock.unlock();
        cv_.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      error_ = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
  }

  const FrameSource& source_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<DecodedFrame> queue_;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts once everything above is constructed
};

}  // namespace

std::string TruncatedMessage(const std::string& video, long long frames_done,
                             long long declared_frames) {
  std::string msg =
      video + ": the file is truncated: stopped after frame " + std::to_string(frames_done);
  if (declared_frames > frames_done)
    msg += " of the " + std::to_string(declared_frames) + " it declares";
  msg += "; results for frames 1-" + std::to_string(frames_done) + " written";
  return msg;
}

std::string AssumedFpsNote(const std::string& video, double fps) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", fps);
  return video + ": no frame rate in the file; assuming " + buf + " fps for time_s";
}

void BatchOutput::Add(const FrameRow& row, const FrameResult& r) {
  ++frames_done;
  if (sink) {
    sink(row, r);
    return;
  }
  frames.push_back(row);
  for (const Detection& d : r.detection.detections) detections.push_back({row.frame_index, d});
}

void RunBatch(const FrameSource& source, Pipeline* pipeline, BatchOutput* out,
              const std::function<void(const FrameResultPtr&)>& on_frame) {
  const int first = static_cast<int>(out->frames_done);
  DecodeAhead ahead(source, first);
  DecodedFrame frame;
  for (int index = first; ahead.Pop(&frame); ++index) {
    FrameResultPtr r = frame.decode_error || frame.gray.empty()
                           ? pipeline->ProcessDecodeError(index, frame.time_s)
                           : pipeline->Process(index, frame.time_s, frame.gray);
    FrameRow row = SummarizeFrame(*r);
    row.timings.decode_ms = frame.decode_ms;
    out->Add(row, *r);
    if (on_frame) on_frame(r);
  }
}

}  // namespace aw
