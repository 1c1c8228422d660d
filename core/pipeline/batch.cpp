#include "core/pipeline/batch.hpp"

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "core/support/temporal_support.hpp"

namespace aw {
namespace {

// Items made ahead on a thread of their own, at most `ahead` waiting, handed over in order. The
// producer's end (it returns false) and its exception are delivered after the items before
// them. The destructor stops the producer once its current item is done.
template <typename T>
class Ahead {
 public:
  using Produce = std::function<bool(T*)>;

  Ahead(Produce produce, size_t ahead)
      : produce_(std::move(produce)), ahead_(ahead), thread_([this] { Run(); }) {}
  ~Ahead() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Ahead(const Ahead&) = delete;
  Ahead& operator=(const Ahead&) = delete;

  // The next item; false at the end. Rethrows the producer's exception.
  bool Pop(T* item) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return !queue_.empty() || done_; });
    if (queue_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    *item = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    cv_.notify_all();
    return true;
  }

 private:
  void Run() {
    try {
      for (;;) {
        {
          std::lock_guard<std::mutex> lock(mu_);
          if (stop_) break;
        }
        T item;
        if (!produce_(&item)) break;
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [this] { return queue_.size() < ahead_ || stop_; });
        if (stop_) break;
        queue_.push_back(std::move(item));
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

  Produce produce_;
  size_t ahead_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<T> queue_;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts once everything above is constructed
};

constexpr size_t kDecodeAhead = 2;  // decoded frames waiting for the frame stage
constexpr size_t kStageAhead = 1;   // frames waiting for the detection stage

// A frame after the frame stage, waiting for its detection stage.
struct Staged {
  std::shared_ptr<FrameResult> result;
  double decode_ms = 0;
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
  for (const Detection& d : r.confirmed_detections()) detections.push_back({row.frame_index, d});
  for (const Detection& d : r.detection.weak_detections)
    weak_detections.push_back({row.frame_index, d});
}

void RunBatch(const FrameSource& source, Pipeline* pipeline, BatchOutput* out,
              const std::function<void(const FrameResultPtr&)>& on_frame) {
  const int first = static_cast<int>(out->frames_done);
  // Three threads, each stage in frame order: decoding, the frame stage (which alone carries
  // state from frame to frame), and here the detection stage and the observer. Declared in
  // this order so that they stop in the reverse one.
  int next_decode = first;
  Ahead<DecodedFrame> decoded([&](DecodedFrame* f) { return source(next_decode++, f); },
                              kDecodeAhead);
  int next_stage = first;
  Ahead<Staged> staged(
      [&](Staged* s) {
        DecodedFrame frame;
        if (!decoded.Pop(&frame)) return false;
        const int index = next_stage++;
        s->decode_ms = frame.decode_ms;
        if (frame.decode_error || frame.gray.empty()) {
          FrameResultPtr r = pipeline->ProcessDecodeError(index, frame.time_s);
          s->result = std::const_pointer_cast<FrameResult>(r);
        } else {
          s->result = pipeline->BeginFrame(index, frame.time_s, frame.gray);
        }
        return true;
      },
      kStageAhead);
  // The sequence stage on the detection lists, here with the detection stage (frame order).
  TemporalSupport support(pipeline->params().support);
  Staged s;
  while (staged.Pop(&s)) {
    const std::shared_ptr<FrameResult> mutable_result = s.result;  // not published yet
    const FrameResultPtr r = pipeline->FinishFrame(std::move(s.result));
    mutable_result->support = std::make_shared<const SupportFrame>(support.Step(*r));
    FrameRow row = SummarizeFrame(*r);
    row.timings.decode_ms = s.decode_ms;
    out->Add(row, *r);
    if (on_frame) on_frame(r);
  }
}

}  // namespace aw
