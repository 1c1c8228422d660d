#include "core/support/temporal_support.hpp"

#include <algorithm>
#include <cmath>

namespace aw {
namespace {

// The box centre (detections read back from detections.csv carry no pixel centroid).
cv::Point2d BoxCentre(const Detection& d) {
  return {d.bbox_px.x + 0.5 * d.bbox_px.width, d.bbox_px.y + 0.5 * d.bbox_px.height};
}

}  // namespace

void TemporalSupport::Reset() {
  history_.clear();
}

SupportFrame TemporalSupport::Step(const std::vector<Detection>& raw,
                                   const cv::Matx33d& curr_from_prev, bool homography_ok) {
  const size_t keep = static_cast<size_t>(std::max(0, params_.window_frames - 1));
  SupportFrame out;
  out.enabled = params_.enabled;
  if (!homography_ok) {
    history_.clear();
    out.window_restarted = true;
  } else {
    // Carry every remembered detection from the previous frame's pixels into this frame's.
    for (std::vector<Past>& frame : history_) {
      size_t n = 0;
      for (const Past& p : frame) {
        const cv::Vec3d q = curr_from_prev * cv::Vec3d(p.centre_px.x, p.centre_px.y, 1.0);
        if (!(q[2] > 1e-12) || !std::isfinite(q[0]) || !std::isfinite(q[1])) continue;
        frame[n++] = Past{cv::Point2d(q[0] / q[2], q[1] / q[2]), p.side_px};
      }
      frame.resize(n);
    }
  }
  out.hits.assign(raw.size(), 1);
  out.confirmed.assign(raw.size(), 0);
  for (size_t i = 0; i < raw.size(); ++i) {
    const Detection& d = raw[i];
    const double side = std::max(d.bbox_px.width, d.bbox_px.height);
    const cv::Point2d centre = BoxCentre(d);
    for (size_t g = 1; g <= history_.size() && g <= keep; ++g) {
      for (const Past& p : history_[g - 1]) {
        const double gate = params_.radius_px * static_cast<double>(g) +
                            params_.size_slack * std::max(side, p.side_px);
        const cv::Point2d delta = centre - p.centre_px;
        if (delta.x * delta.x + delta.y * delta.y <= gate * gate) {
          ++out.hits[i];
          break;
        }
      }
    }
    const bool ok = !params_.enabled || out.hits[i] >= params_.min_hits;
    out.confirmed[i] = ok ? 1 : 0;
    if (ok) out.confirmed_detections.push_back(d);
  }
  // This frame becomes gap 1 for the next one; the oldest falls out of the window.
  if (keep > 0) {
    std::vector<Past> now;
    if (history_.size() >= keep) {
      now = std::move(history_.back());  // reuse its buffer
      history_.pop_back();
    }
    now.clear();
    for (const Detection& d : raw) {
      now.push_back(Past{BoxCentre(d), std::max(d.bbox_px.width, d.bbox_px.height)});
    }
    history_.insert(history_.begin(), std::move(now));
  } else {
    history_.clear();
  }
  return out;
}

}  // namespace aw
