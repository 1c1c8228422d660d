#include "core/detect/baseline.hpp"

#include <algorithm>
#include <array>

#include "core/detect/baseline_params.hpp"

namespace aw {

const std::vector<FieldDesc<BaselineParams>>& BaselineParams::Fields() {
  using S = BaselineParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, frames, K::kInt, 1, BaselineParams::kMaxFrames, 1,
               "difference frame t against frame t-N through the chained homographies "
               "(1 = the paper: the previous frame)"),
      AW_PARAM(S, require_full_chain, K::kBool, 0, 1, 1,
               "no detection on a frame whose chain of homographies is shorter than frames "
               "(clip start, after a break); off = the longest usable baseline below it"),
  };
  return fields;
}

bool BaselineParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

void BaselineRing::SetFrames(int frames) {
  requested_ = std::clamp(frames, 1, BaselineParams::kMaxFrames);
  const int n = requested_;
  if (n == static_cast<int>(entries_.size())) return;
  std::vector<Entry> kept(static_cast<size_t>(n));
  const int keep = std::min(size_, n);
  for (int back = 0; back < keep; ++back) kept[static_cast<size_t>(keep - 1 - back)] = Back(back);
  entries_ = std::move(kept);
  size_ = keep;
  newest_ = keep - 1;
}

void BaselineRing::Reset() {
  for (Entry& e : entries_) e = Entry{};
  size_ = 0;
  newest_ = -1;
}

const BaselineRing::Entry& BaselineRing::Back(int back) const {
  const int n = static_cast<int>(entries_.size());
  return entries_[static_cast<size_t>(((newest_ - back) % n + n) % n)];
}

void BaselineRing::Push(const cv::Mat& gray, const cv::Matx33d& curr_from_prev, bool ok) {
  const int n = static_cast<int>(entries_.size());
  newest_ = (newest_ + 1) % n;
  Entry& e = entries_[static_cast<size_t>(newest_)];
  e.gray = gray;  // header only: the frame more than N back is released here
  e.curr_from_prev = curr_from_prev;
  e.homography_ok = ok;
  size_ = std::min(size_ + 1, n);
}

void BaselineRing::Seed(const cv::Mat& gray) {
  Reset();
  if (!gray.empty()) Push(gray, cv::Matx33d::eye(), false);
}

BaselineFrame BaselineRing::Advance(const cv::Mat& gray, const HomographyResult& homography) {
  BaselineFrame b;
  b.requested = requested_;
  const int depth = requested_;
  // Chain back from the previous frame: step d uses frame (t-d+1)'s homography and frame t-d;
  // chain[d] = curr_from_base of frame t-d, for d = 1..usable.
  std::array<cv::Matx33d, BaselineParams::kMaxFrames + 1> chain;
  int usable = 0;
  cv::Matx33d curr_from_base = homography.curr_from_prev;
  for (int d = 1; d <= depth && d <= size_; ++d) {
    const bool step_ok = d == 1 ? homography.ok : Back(d - 2).homography_ok;
    const Entry& base = Back(d - 1);
    if (!step_ok || base.gray.empty() || base.gray.size() != gray.size()) break;
    if (d > 1) {
      curr_from_base = curr_from_base * Back(d - 2).curr_from_prev;
      curr_from_base *= 1.0 / curr_from_base(2, 2);
    }
    chain[static_cast<size_t>(d)] = curr_from_base;
    usable = d;
  }
  // The baseline: the requested one when the chain reaches it, else the longest usable one.
  int n = std::min(usable, requested_);
  // baseline.require_full_chain: no baseline at all rather than a shorter one.
  if (full_chain_only_ && n < requested_) n = 0;
  if (n > 0) {
    b.gray = Back(n - 1).gray;
    b.curr_from_base = chain[static_cast<size_t>(n)];
    b.frames = n;
  }
  Push(gray, homography.curr_from_prev, homography.ok);
  return b;
}

}  // namespace aw
