#include "core/pipeline/sequence_runner.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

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

// A frame after the frame stage, waiting for the rest.
struct Staged {
  std::shared_ptr<FrameResult> result;
  double decode_ms = 0;
  std::unique_ptr<Pipeline::Checkpoint> checkpoint;
};

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

SequenceRunner::SequenceRunner(const Params& params, Options options)
    : options_(std::move(options)),
      pipeline_(params),
      tracker_(params),
      next_(options_.first_frame) {
  pipeline_.SetKeepTbdMaps(options_.tbd_maps);
}

std::shared_ptr<FrameResult> SequenceRunner::Begin(
    int index, const DecodedFrame& frame, std::unique_ptr<Pipeline::Checkpoint>* checkpoint) {
  if (frame.decode_error || frame.gray.empty())
    return pipeline_.BeginDecodeError(index, frame.time_s);
  std::shared_ptr<FrameResult> r = pipeline_.BeginFrame(index, frame.time_s, frame.gray);
  const int every = options_.checkpoint_every_frames;
  if (every > 0 && index % every == 0) {
    *checkpoint = std::make_unique<Pipeline::Checkpoint>(pipeline_.Save());
    (*checkpoint)->features.gray.release();  // decoded again on restore
  }
  return r;
}

void SequenceRunner::Sequence(FrameResult* r, cv::Size frame_size_px) {
  if (!options_.track) return;
  TrackerInput in;
  in.frame_index = r->frame_index;
  in.time_s = r->time_s;
  in.detections = &r->detection.detections;
  in.weak_detections = &r->detection.weak_detections;
  in.tbd_detections = &r->tbd.detections;
  in.tbd_statistics = &r->tbd.statistic;
  in.curr_from_prev = r->homography.curr_from_prev;
  in.homography_ok = r->homography.ok;
  in.frame_size_px = frame_size_px;
  const auto t0 = std::chrono::steady_clock::now();
  auto tf = std::make_shared<TrackFrame>(tracker_.Step(in));
  tf->step_ms = MsSince(t0);
  r->tracks = std::move(tf);
}

void SequenceRunner::RestartSequence(const Params& params) {
  pipeline_.SetParams(params);
  tracker_ = Tracker(params);
  for (auto& [k, c] : checkpoints_) c.tracker = nullptr;  // refilled by Resequence
}

FrameResultPtr SequenceRunner::Resequence(const FrameResult& frame_local, cv::Size frame_size_px) {
  auto r = std::make_shared<FrameResult>(frame_local);
  r->tracks = nullptr;
  Sequence(r.get(), frame_size_px);
  const auto c = checkpoints_.find(r->frame_index);
  if (c != checkpoints_.end() && options_.track)
    c->second.tracker = std::make_shared<const Tracker>(tracker_);
  return r;
}

FrameResultPtr SequenceRunner::Finish(std::shared_ptr<FrameResult> r, double decode_ms,
                                      std::unique_ptr<Pipeline::Checkpoint> checkpoint,
                                      FrameRow* row) {
  (void)pipeline_.FinishFrame(r);        // in place: `r` is not published yet
  const cv::Size size = r->gray.size();  // empty on a decode error: the tracker keeps the last
  if (row) {
    *row = SummarizeFrame(*r);
    row->timings.decode_ms = decode_ms;
  }
  Sequence(r.get(), size);
  if (checkpoint) {
    SequenceCheckpoint& c = checkpoints_[r->frame_index];
    c.frame_index = r->frame_index;
    c.pipeline = std::move(*checkpoint);
    if (options_.track) c.tracker = std::make_shared<const Tracker>(tracker_);
  }
  return r;
}

FrameResultPtr SequenceRunner::Step(const DecodedFrame& frame, FrameRow* row) {
  std::unique_ptr<Pipeline::Checkpoint> checkpoint;
  std::shared_ptr<FrameResult> r = Begin(next_++, frame, &checkpoint);
  return Finish(std::move(r), frame.decode_ms, std::move(checkpoint), row);
}

bool SequenceRunner::Run(const FrameSource& source, const Observer& on_frame) {
  // Three threads, each stage in frame order: decoding, the frame stage (which alone carries
  // frame-local state from frame to frame), and here the rest and the observer. Declared in
  // this order so that they stop in the reverse one.
  int next_decode = next_;
  Ahead<DecodedFrame> decoded([&](DecodedFrame* f) { return source(next_decode++, f); },
                              kDecodeAhead);
  int next_stage = next_;
  Ahead<Staged> staged(
      [&](Staged* s) {
        DecodedFrame frame;
        if (!decoded.Pop(&frame)) return false;
        s->decode_ms = frame.decode_ms;
        s->result = Begin(next_stage++, frame, &s->checkpoint);
        return true;
      },
      kStageAhead);
  Staged s;
  FrameRow row;
  for (;;) {
    if (options_.stop && options_.stop->load()) {
      stopped_ = true;
      return false;
    }
    if (!staged.Pop(&s)) return true;
    ++next_;
    const FrameResultPtr r =
        Finish(std::move(s.result), s.decode_ms, std::move(s.checkpoint), &row);
    if (on_frame) on_frame(r, row);
  }
}

}  // namespace aw
