#include "core/features/feature_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace aw {
namespace {

// RANSAC threshold of the guides' homography, in pixels: LK's own error is far below it, and a
// feature off the fitted plane by this much still starts well inside the window.
constexpr double kGuideRansacPx = 2.0;

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// LK's stopping rule: lk_iterations per level, or an update below lk_epsilon_px.
cv::TermCriteria LkCriteria(const FeatureParams& params) {
  return cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, params.lk_iterations,
                          params.lk_epsilon_px);
}

}  // namespace

double CornerStrength(const cv::Mat& gray, cv::Point2f p, int block_size_px) {
  const int r = block_size_px / 2;
  const int cx = cvRound(p.x), cy = cvRound(p.y);
  if (cx - r - 1 < 0 || cy - r - 1 < 0 || cx + r + 1 >= gray.cols || cy + r + 1 >= gray.rows)
    return 0;
  double a = 0, b = 0, c = 0;
  for (int y = cy - r; y <= cy + r; ++y) {
    const uchar* up = gray.ptr<uchar>(y - 1);
    const uchar* row = gray.ptr<uchar>(y);
    const uchar* dn = gray.ptr<uchar>(y + 1);
    for (int x = cx - r; x <= cx + r; ++x) {
      const double gx = 0.5 * (row[x + 1] - row[x - 1]);
      const double gy = 0.5 * (dn[x] - up[x]);
      a += gx * gx;
      b += gx * gy;
      c += gy * gy;
    }
  }
  const double n = (2.0 * r + 1) * (2.0 * r + 1);
  a /= n;
  b /= n;
  c /= n;
  return 0.5 * ((a + c) - std::sqrt((a - c) * (a - c) + 4 * b * b));
}

void CornerSelector::Select(const cv::Mat& image, const cv::Mat& mask, int max_corners,
                            double quality_level, double min_distance_px, int block_size_px,
                            std::vector<cv::Point2f>* corners) {
  corners->clear();
  CV_Assert(image.type() == CV_8UC1 && (mask.empty() || mask.size() == image.size()));
  // Minimum eigenvalue map, relative-quality cut, and local maxima over 3x3 (as OpenCV does,
  // with the same primitives, into buffers kept across calls).
  cv::cornerMinEigenVal(image, eig_, block_size_px, 3);
  double max_val = 0;
  cv::minMaxLoc(eig_, nullptr, &max_val, nullptr, nullptr, mask);
  cv::threshold(eig_, eig_, max_val * quality_level, 0, cv::THRESH_TOZERO);
  cv::dilate(eig_, dilated_, cv::Mat());
  candidates_.clear();
  for (int y = 1; y < image.rows - 1; ++y) {
    const float* e = eig_.ptr<float>(y);
    const float* d = dilated_.ptr<float>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 1; x < image.cols - 1; ++x)
      if (e[x] != 0 && e[x] == d[x] && (m == nullptr || m[x])) candidates_.push_back(e + x);
  }
  if (candidates_.empty()) return;
  // Strongest first; equal strengths by address, later first (OpenCV's deterministic order).
  std::sort(candidates_.begin(), candidates_.end(),
            [](const float* a, const float* b) { return *a > *b || (*a == *b && a > b); });
  const auto position = [&](const float* c) {
    const size_t ofs = static_cast<size_t>(reinterpret_cast<const uchar*>(c) - eig_.data);
    const int y = static_cast<int>(ofs / eig_.step);
    const int x = static_cast<int>((ofs - static_cast<size_t>(y) * eig_.step) / sizeof(float));
    return cv::Point(x, y);
  };
  if (min_distance_px < 1) {
    for (const float* c : candidates_) {
      if (max_corners > 0 && static_cast<int>(corners->size()) == max_corners) break;
      const cv::Point p = position(c);
      corners->emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
    return;
  }
  // Accepted corners bucketed in cells of min_distance_px (singly linked lists of indices into
  // `corners`): a candidate closer than min_distance_px to an accepted one is skipped.
  const int cell = cvRound(min_distance_px);
  const int gw = (image.cols + cell - 1) / cell, gh = (image.rows + cell - 1) / cell;
  cell_head_.assign(static_cast<size_t>(gw) * static_cast<size_t>(gh), -1);
  next_.clear();
  const double min_d2 = min_distance_px * min_distance_px;
  for (const float* c : candidates_) {
    const cv::Point p = position(c);
    const int cx = p.x / cell, cy = p.y / cell;
    bool good = true;
    for (int yy = std::max(0, cy - 1); good && yy <= std::min(gh - 1, cy + 1); ++yy) {
      for (int xx = std::max(0, cx - 1); good && xx <= std::min(gw - 1, cx + 1); ++xx) {
        for (int i = cell_head_[static_cast<size_t>(yy * gw + xx)]; i >= 0;
             i = next_[static_cast<size_t>(i)]) {
          const cv::Point2f& o = (*corners)[static_cast<size_t>(i)];
          const float dx = static_cast<float>(p.x) - o.x, dy = static_cast<float>(p.y) - o.y;
          if (dx * dx + dy * dy < min_d2) {
            good = false;
            break;
          }
        }
      }
    }
    if (!good) continue;
    const size_t head = static_cast<size_t>(cy * gw + cx);
    next_.push_back(cell_head_[head]);
    cell_head_[head] = static_cast<int>(corners->size());
    corners->emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    if (max_corners > 0 && static_cast<int>(corners->size()) == max_corners) break;
  }
}

QuadrantLayout QuadrantLayout::For(cv::Size image, int border_margin_px) {
  QuadrantLayout q;
  const int m = std::max(0, std::min(border_margin_px, std::min(image.width, image.height) / 4));
  q.bounded = cv::Rect(m, m, std::max(2, image.width - 2 * m), std::max(2, image.height - 2 * m));
  const int hw = q.bounded.width / 2, hh = q.bounded.height / 2;
  const int x0 = q.bounded.x, y0 = q.bounded.y;
  q.quadrants[0] = cv::Rect(x0, y0, hw, hh);
  q.quadrants[1] = cv::Rect(x0 + hw, y0, q.bounded.width - hw, hh);
  q.quadrants[2] = cv::Rect(x0, y0 + hh, hw, q.bounded.height - hh);
  q.quadrants[3] = cv::Rect(x0 + hw, y0 + hh, q.bounded.width - hw, q.bounded.height - hh);
  return q;
}

int QuadrantLayout::QuadrantOf(cv::Point2f p) const {
  if (!(p.x >= bounded.x && p.y >= bounded.y && p.x < bounded.x + bounded.width &&
        p.y < bounded.y + bounded.height))
    return -1;
  const int right = p.x >= quadrants[1].x ? 1 : 0;
  const int bottom = p.y >= quadrants[2].y ? 1 : 0;
  return bottom * 2 + right;
}

cv::Mat FeatureTracker::PyramidLevel(int level, bool previous) const {
  const LkPyramid& pyr = pyramids_[previous ? 1 - cur_ : cur_];
  return level >= 0 && level < pyr.num_levels() ? pyr.image(level) : cv::Mat();
}

void FeatureTracker::Reset() {
  has_prev_ = false;
  points_.clear();
  prev_gray_ = cv::Mat();
  lk_gain_ = 1.0;
}

void FeatureTracker::BuildPyramid(const cv::Mat& gray, double gain, const FeatureParams& params,
                                  LkPyramid* pyr) {
  const cv::Mat* src = &gray;
  if (gain != 1.0) {
    gray.convertTo(scaled_, CV_8U, gain);
    src = &scaled_;
  }
  // Buffers reused while the size is unchanged; derivatives computed as the LK calls need them.
  pyr->Build(*src, params.lk_window_px, params.lk_levels);
}

void FeatureTracker::Process(const cv::Mat& gray, const FeatureParams& params, FeatureFrame* out,
                             StageTimings* timings) {
  CV_Assert(gray.type() == CV_8UC1);
  out->kept_prev_px.clear();
  out->kept_curr_px.clear();
  out->new_px.clear();
  out->discarded.clear();
  out->per_quadrant = {0, 0, 0, 0};
  out->replenished_quadrants = 0;
  if (has_prev_ && prev_gray_.size() != gray.size()) Reset();

  auto t0 = std::chrono::steady_clock::now();
  const int next = 1 - cur_;
  // Brightness normalisation for LK (not gain-invariant): scale this frame so its mean grey
  // level matches the previous frame's as its pyramid saw it.
  double gain = 1.0;
  if (params.lk_gain_normalize && has_prev_) {
    const double m_prev = cv::mean(prev_gray_)[0] * lk_gain_, m = cv::mean(gray)[0];
    if (m > 1.0 && m_prev > 1.0) gain = std::clamp(m_prev / m, 0.5, 2.0);
    // Below 1 % the change of mean is as likely the scene as the exposure: leave it.
    if (std::abs(gain - 1.0) < 0.01) gain = 1.0;
  }
  BuildPyramid(gray, gain, params, &pyramids_[next]);
  if (timings) timings->pyramid_ms = MsSince(t0);

  const QuadrantLayout layout = QuadrantLayout::For(gray.size(), params.border_margin_px);
  t0 = std::chrono::steady_clock::now();
  flow_stats_ = FlowStats{};
  if (has_prev_ && !points_.empty()) {
    const size_t n = points_.size();
    const bool guided = params.lk_guide_features > 0 &&
                        params.lk_guided_levels < params.lk_levels &&
                        n >= 2 * static_cast<size_t>(params.lk_guide_features);
    if (guided) {
      GuidedForward(next, params);
    } else {
      // No error output: OpenCV would spend one more window pass per feature on a number we do
      // not use.
      pyramids_[cur_].EnsureDerivatives(points_, params.lk_levels);
      cv::calcOpticalFlowPyrLK(pyramids_[cur_].lk_levels(), pyramids_[next].lk_levels(), points_,
                               fwd_, status_, cv::noArray(),
                               cv::Size(params.lk_window_px, params.lk_window_px), params.lk_levels,
                               LkCriteria(params));
    }
    const bool fb = params.fb_max_error_px > 0;
    fb_ok_.assign(n, 1);
    if (fb) TrackBack(nullptr, next, params);
    if (flow_stats_.predicted) {
      // A guided feature that got lost or came back elsewhere may have started from a wrong
      // prediction (a moving object, parallax): search it again without one.
      retry_idx_.clear();
      for (int i : rest_idx_)
        if (!Tracked(static_cast<size_t>(i)) || !fb_ok_[static_cast<size_t>(i)])
          retry_idx_.push_back(i);
      flow_stats_.retried = static_cast<int>(retry_idx_.size());
      if (!retry_idx_.empty()) {
        TrackForward(retry_idx_, next, params.lk_levels, false, params);
        if (fb) TrackBack(&retry_idx_, next, params);
      }
    }
    for (size_t i = 0; i < n; ++i) {
      const cv::Point2f p = points_[i], c = fwd_[i];
      if (!Tracked(i)) {
        out->discarded.push_back({p, p, DiscardReason::kLost});
        continue;
      }
      if (!fb_ok_[i]) {
        out->discarded.push_back({p, c, DiscardReason::kForwardBackward});
        continue;
      }
      const int q = layout.QuadrantOf(c);
      if (q < 0) {
        out->discarded.push_back({p, c, DiscardReason::kBorder});
        continue;
      }
      out->kept_prev_px.push_back(p);
      out->kept_curr_px.push_back(c);
      ++out->per_quadrant[static_cast<size_t>(q)];
    }
  }
  out->flow = flow_stats_;
  if (timings) timings->flow_ms = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  Replenish(gray, params, layout, out);
  points_.assign(out->kept_curr_px.begin(), out->kept_curr_px.end());
  points_.insert(points_.end(), out->new_px.begin(), out->new_px.end());
  if (timings) timings->features_ms = MsSince(t0);

  cur_ = next;
  prev_gray_ = gray;
  lk_gain_ = gain;
  has_prev_ = true;
}

void FeatureTracker::TrackForward(const std::vector<int>& idx, int next, int levels,
                                  bool use_prediction, const FeatureParams& params) {
  if (idx.empty()) return;
  sub_from_.clear();
  sub_to_.clear();
  for (int i : idx) {
    sub_from_.push_back(points_[static_cast<size_t>(i)]);
    if (use_prediction) sub_to_.push_back(fwd_[static_cast<size_t>(i)]);
  }
  pyramids_[cur_].EnsureDerivatives(sub_from_, levels);
  const int window = use_prediction ? std::min(params.lk_guided_window_px, params.lk_window_px)
                                    : params.lk_window_px;
  cv::calcOpticalFlowPyrLK(pyramids_[cur_].lk_levels(), pyramids_[next].lk_levels(), sub_from_,
                           sub_to_, sub_status_, cv::noArray(), cv::Size(window, window), levels,
                           LkCriteria(params), use_prediction ? cv::OPTFLOW_USE_INITIAL_FLOW : 0);
  for (size_t k = 0; k < idx.size(); ++k) {
    const size_t i = static_cast<size_t>(idx[k]);
    fwd_[i] = sub_to_[k];
    status_[i] = sub_status_[k];
  }
}

void FeatureTracker::TrackBack(const std::vector<int>* idx, int next, const FeatureParams& params) {
  // Back-track only what the forward pass kept (each feature is tracked on its own, so the
  // others' results do not change), starting where the feature started: a consistent track
  // needs no coarse levels to come back, so fb_levels (<= lk_levels) of them are searched.
  back_from_.clear();
  back_.clear();
  retry_sub_.clear();
  const size_t count = idx ? idx->size() : points_.size();
  for (size_t k = 0; k < count; ++k) {
    const size_t i = idx ? static_cast<size_t>((*idx)[k]) : k;
    fb_ok_[i] = 1;
    if (!Tracked(i)) continue;
    back_from_.push_back(fwd_[i]);
    back_.push_back(points_[i]);
    retry_sub_.push_back(static_cast<int>(i));
  }
  if (back_from_.empty()) return;
  const int levels = std::min(params.fb_levels, params.lk_levels);
  pyramids_[next].EnsureDerivatives(back_from_, levels);
  const int window = std::min(params.fb_window_px, params.lk_window_px);
  cv::calcOpticalFlowPyrLK(pyramids_[next].lk_levels(), pyramids_[cur_].lk_levels(), back_from_,
                           back_, back_status_, cv::noArray(), cv::Size(window, window), levels,
                           LkCriteria(params), cv::OPTFLOW_USE_INITIAL_FLOW);
  const float fb2 = static_cast<float>(params.fb_max_error_px * params.fb_max_error_px);
  for (size_t k = 0; k < retry_sub_.size(); ++k) {
    const size_t i = static_cast<size_t>(retry_sub_[k]);
    const cv::Point2f d = back_[k] - points_[i];
    fb_ok_[i] = back_status_[k] != 0 && d.x * d.x + d.y * d.y <= fb2 ? 1 : 0;
  }
}

void FeatureTracker::GuidedForward(int next, const FeatureParams& params) {
  const size_t n = points_.size();
  const size_t guides = static_cast<size_t>(params.lk_guide_features);
  fwd_.resize(n);
  status_.assign(n, 0);
  // Guides evenly spaced over the list (kept features first, then each quadrant's new ones).
  guide_idx_.clear();
  rest_idx_.clear();
  size_t g = 0;
  for (size_t i = 0; i < n; ++i) {
    if (g < guides && i == g * n / guides) {
      guide_idx_.push_back(static_cast<int>(i));
      ++g;
    } else {
      rest_idx_.push_back(static_cast<int>(i));
    }
  }
  TrackForward(guide_idx_, next, params.lk_levels, false, params);
  flow_stats_.guides = static_cast<int>(guide_idx_.size());

  guide_src_.clear();
  guide_dst_.clear();
  for (int i : guide_idx_) {
    if (!Tracked(static_cast<size_t>(i))) continue;
    guide_src_.push_back(points_[static_cast<size_t>(i)]);
    guide_dst_.push_back(fwd_[static_cast<size_t>(i)]);
  }
  cv::Matx33d h;
  bool predicted = false;
  if (guide_src_.size() >= 8) {
    const cv::Mat m =
        cv::findHomography(guide_src_, guide_dst_, cv::RANSAC, kGuideRansacPx, inliers_);
    if (!m.empty()) {
      int in = 0;
      for (unsigned char v : inliers_) in += v ? 1 : 0;
      // Most tracked guides must agree: otherwise the frame has no one motion to predict with.
      predicted = in >= 8 && 2 * static_cast<size_t>(in) >= guide_src_.size();
      h = cv::Matx33d(m);
    }
  }
  flow_stats_.predicted = predicted;
  if (!predicted) {
    TrackForward(rest_idx_, next, params.lk_levels, false, params);
    return;
  }
  for (int i : rest_idx_) {
    const cv::Point2f p = points_[static_cast<size_t>(i)];
    const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
    cv::Point2f pred = p;
    if (q[2] > 1e-9)
      pred = cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]));
    if (!std::isfinite(pred.x) || !std::isfinite(pred.y)) pred = p;
    fwd_[static_cast<size_t>(i)] = pred;
  }
  flow_stats_.guided = static_cast<int>(rest_idx_.size());
  TrackForward(rest_idx_, next, std::min(params.lk_guided_levels, params.lk_levels), true, params);
}

void FeatureTracker::Replenish(const cv::Mat& gray, const FeatureParams& params,
                               const QuadrantLayout& layout, FeatureFrame* out) {
  // Fig. 1 extended: a quadrant below min_per_quadrant is always topped up to its share of the
  // target; when the frame as a whole falls below replenish_fraction x target, every quadrant
  // under its share is topped up. Other quadrants are left alone (no detector run there).
  const int share = std::max(params.min_per_quadrant, params.target_total / 4);
  int total = 0;
  for (int c : out->per_quadrant) total += c;
  const bool frame_low = total < params.replenish_fraction * params.target_total;
  std::array<int, 4> need{0, 0, 0, 0};
  bool any = false;
  for (size_t q = 0; q < 4; ++q) {
    const int have = out->per_quadrant[q];
    if (!(have < params.min_per_quadrant || (frame_low && have < share))) continue;
    need[q] = share - have;
    any = true;
  }
  if (!any) return;

  // Mask: the quadrants to replenish, minus a disc of min_distance around every kept feature.
  if (mask_.size() != gray.size()) mask_.create(gray.size(), CV_8UC1);
  const int r = std::max(1, static_cast<int>(params.min_distance_px));
  for (size_t q = 0; q < 4; ++q) {
    if (need[q] <= 0) continue;
    const cv::Rect roi = layout.quadrants[q];
    if (roi.width < 3 || roi.height < 3) continue;
    cv::Mat m = mask_(roi);
    m.setTo(255);
    for (const cv::Point2f& p : out->kept_curr_px) {
      if (p.x < roi.x - r || p.y < roi.y - r || p.x > roi.x + roi.width + r ||
          p.y > roi.y + roi.height + r)
        continue;
      cv::circle(m, cv::Point(cvRound(p.x) - roi.x, cvRound(p.y) - roi.y), r, cv::Scalar(0),
                 cv::FILLED);
    }
    // Only this quadrant's pixels are searched (ROI of the frame, restricted by its mask).
    selector_.Select(gray(roi), m, need[q], params.quality_level, params.min_distance_px,
                     params.block_size_px, &corners_);
    int added = 0;
    for (const cv::Point2f& c : corners_) {
      const cv::Point2f p(c.x + roi.x, c.y + roi.y);
      // Relative quality alone takes noise for corners in featureless sky: floor it.
      if (CornerStrength(gray, p, params.block_size_px) < params.min_corner_strength) continue;
      out->new_px.push_back(p);
      ++added;
    }
    out->per_quadrant[q] += added;
    out->replenished_quadrants = static_cast<std::uint8_t>(out->replenished_quadrants | (1u << q));
  }
}

FeatureTracker::Checkpoint FeatureTracker::Save() const {
  Checkpoint c;
  if (has_prev_) {
    c.gray = prev_gray_.clone();
    c.points = points_;
    c.lk_gain = lk_gain_;
  }
  return c;
}

void FeatureTracker::Restore(const Checkpoint& c, const FeatureParams& params) {
  Reset();
  if (c.gray.empty()) return;
  prev_gray_ = c.gray;
  points_ = c.points;
  lk_gain_ = c.lk_gain;
  BuildPyramid(prev_gray_, lk_gain_, params, &pyramids_[cur_]);
  has_prev_ = true;
}

}  // namespace aw
