#include "core/track/fragments.hpp"

#include <algorithm>
#include <numeric>

namespace aw {
namespace {

double AreaOf(const Detection& d) {
  return d.area_px > 0 ? d.area_px : d.bbox_px.width * d.bbox_px.height;
}

bool Inside(const cv::Rect2d& inner, const cv::Rect2d& outer) {
  return inner.x >= outer.x && inner.y >= outer.y &&
         inner.x + inner.width <= outer.x + outer.width &&
         inner.y + inner.height <= outer.y + outer.height;
}

}  // namespace

cv::Rect2d GrowBox(const cv::Rect2d& p, double margin_rel) {
  const double m = std::max(1.0, margin_rel * std::max(p.width, p.height));
  return {p.x - m, p.y - m, p.width + 2 * m, p.height + 2 * m};
}

Detection MergeDetections(const std::vector<Detection>& dets, const std::vector<int>& pieces) {
  Detection out = dets[static_cast<size_t>(pieces.front())];
  if (pieces.size() == 1) return out;
  double x0 = out.bbox_px.x, y0 = out.bbox_px.y;
  double x1 = x0 + out.bbox_px.width, y1 = y0 + out.bbox_px.height;
  double area = 0, cx = 0, cy = 0, diff = 0;
  for (int k : pieces) {
    const Detection& d = dets[static_cast<size_t>(k)];
    x0 = std::min(x0, d.bbox_px.x);
    y0 = std::min(y0, d.bbox_px.y);
    x1 = std::max(x1, d.bbox_px.x + d.bbox_px.width);
    y1 = std::max(y1, d.bbox_px.y + d.bbox_px.height);
    const double a = AreaOf(d);
    area += a;
    cx += a * d.centroid_px.x;
    cy += a * d.centroid_px.y;
    diff += a * d.mean_diff;
  }
  out.bbox_px = {x0, y0, x1 - x0, y1 - y0};
  out.area_px = area;
  if (area > 0) {
    out.centroid_px = {cx / area, cy / area};
    out.mean_diff = diff / area;
  }
  return out;
}

std::vector<FragmentGroup> GroupFragments(const std::vector<Detection>& dets,
                                          const std::vector<cv::Rect2d>& predicted_px,
                                          double margin_rel, double max_area_ratio) {
  const int n = static_cast<int>(dets.size());
  std::vector<int> owner(dets.size(), -1);
  std::vector<std::vector<int>> claimed(predicted_px.size());
  if (margin_rel > 0 && n > 0) {
    std::vector<int> order(predicted_px.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return predicted_px[static_cast<size_t>(a)].area() >
             predicted_px[static_cast<size_t>(b)].area();
    });
    for (int t : order) {
      const cv::Rect2d& pred = predicted_px[static_cast<size_t>(t)];
      if (!(pred.width > 0 && pred.height > 0)) continue;
      const cv::Rect2d region = GrowBox(pred, margin_rel);
      std::vector<int> in;
      for (int k = 0; k < n; ++k)
        if (owner[static_cast<size_t>(k)] < 0 &&
            Inside(dets[static_cast<size_t>(k)].bbox_px, region))
          in.push_back(k);
      if (in.empty()) continue;
      const Detection u = MergeDetections(dets, in);
      if (u.bbox_px.area() > max_area_ratio * std::max(pred.area(), 1.0)) continue;
      for (int k : in) owner[static_cast<size_t>(k)] = t;
      claimed[static_cast<size_t>(t)] = std::move(in);
    }
  }
  std::vector<FragmentGroup> groups;
  std::vector<char> done_track(predicted_px.size(), 0);
  for (int k = 0; k < n; ++k) {
    const int t = owner[static_cast<size_t>(k)];
    if (t >= 0) {
      if (done_track[static_cast<size_t>(t)]) continue;
      done_track[static_cast<size_t>(t)] = 1;
      FragmentGroup g;
      g.pieces = claimed[static_cast<size_t>(t)];
      g.owner = t;
      groups.push_back(std::move(g));
      continue;
    }
    FragmentGroup g;
    g.pieces = {k};
    groups.push_back(std::move(g));
  }
  for (FragmentGroup& g : groups) {
    g.merged = MergeDetections(dets, g.pieces);
    g.largest_piece = g.pieces.front();
    for (int k : g.pieces)
      if (AreaOf(dets[static_cast<size_t>(k)]) > AreaOf(dets[static_cast<size_t>(g.largest_piece)]))
        g.largest_piece = k;
  }
  return groups;
}

}  // namespace aw
