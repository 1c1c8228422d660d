#include "core/tbd/tbd.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/homography/camera_rotation.hpp"

namespace aw {

namespace {

void Ensure(cv::Mat* m, cv::Size size, int type) {
  if (m->size() != size || m->type() != type) m->create(size, type);
}

// The cells [*lo, *hi] around coordinate v: floor and ceil, or one cell when v lies within 1e-3
// of it (the rounding of a near-identity map). False when v is outside (-1, n).
inline bool Bracket(double v, int n, int* lo, int* hi) {
  if (!(v > -1.0 && v < n)) return false;
  const int f = static_cast<int>(v + 1.0) - 1;  // floor for v > -1
  const double frac = v - f;
  *lo = frac > 1.0 - 1e-3 ? f + 1 : f;
  *hi = frac < 1e-3 ? f : f + 1;
  *lo = std::max(0, *lo);
  *hi = std::min(n - 1, *hi);
  return *lo <= *hi;
}

// dst(c) = the largest of the (up to) four cells of src around src_from_dst c (0 when that point
// lies outside src): a target whose position falls between cells reaches all of them.
void WarpMax(const cv::Mat& src, const cv::Matx33d& src_from_dst, cv::Mat* dst) {
  const int w = src.cols, h = src.rows;
  const cv::Matx33d& m = src_from_dst;
  for (int y = 0; y < h; ++y) {
    float* out = dst->ptr<float>(y);
    // Numerators and denominator are linear along the row.
    double nx = m(0, 1) * y + m(0, 2), ny = m(1, 1) * y + m(1, 2), nz = m(2, 1) * y + m(2, 2);
    for (int x = 0; x < w; ++x, nx += m(0, 0), ny += m(1, 0), nz += m(2, 0)) {
      const double inv = 1.0 / nz;
      int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
      if (!Bracket(nx * inv, w, &x0, &x1) || !Bracket(ny * inv, h, &y0, &y1)) {
        out[x] = 0.0f;
        continue;
      }
      const float* r0 = src.ptr<float>(y0);
      const float* r1 = src.ptr<float>(y1);
      out[x] = std::max(std::max(r0[x0], r0[x1]), std::max(r1[x0], r1[x1]));
    }
  }
}

}  // namespace

Detection ToDetection(const TbdCandidate& c) {
  Detection d;
  d.bbox_px = c.bbox_px;
  d.area_px = c.bbox_px.area();
  d.centroid_px = c.centre_px;
  d.mean_diff = c.response_gl;
  return d;
}

void TbdChannel::Process(const cv::Mat& gray, const cv::Matx33d& curr_from_prev, bool homography_ok,
                         const TbdParams& params, std::vector<TbdCandidate>* out) {
  out->clear();
  if (gray.size() != size_ || filter_.cell_px() != params.cell_px) frames_ = 0;
  size_ = gray.size();
  filter_.Run(gray, params);
  const cv::Size grid = filter_.grid();
  rot_h_ = cv::Matx33d::eye();
  if (frames_ > 0 && homography_ok)
    rot_h_ =
        RotationOnlyHomography(curr_from_prev, IntrinsicsFromFov(size_, params.hfov_deg), size_);
  // Grid cell g covers pixels [c g, c (g + 1)); its centre is pixel c g + (c - 1) / 2.
  const double c = params.cell_px, o = 0.5 * (c - 1);
  const cv::Matx33d px_from_grid(c, 0, o, 0, c, o, 0, 0, 1);
  const cv::Matx33d grid_prev_from_curr = px_from_grid.inv() * rot_h_.inv() * px_from_grid;
  MoveCanvas(grid_prev_from_curr, grid);
  for (int p = 0; p < kPolarities; ++p) {
    Ensure(&z_[p], grid, CV_32F);
    Standardise(p, params);
    Integrate(p, params);
  }
  if (reanchor_) canvas_from_curr_ = cv::Matx33d::eye();
  ++frames_;
  Extract(params, out);
}

void TbdChannel::MoveCanvas(const cv::Matx33d& grid_prev_from_curr, cv::Size grid) {
  reanchor_ = false;
  if (frames_ == 0) {
    canvas_from_curr_ = cv::Matx33d::eye();
    return;
  }
  canvas_from_curr_ = canvas_from_curr_ * grid_prev_from_curr;
  canvas_from_curr_ *= 1.0 / canvas_from_curr_(2, 2);
  // Re-anchor once the view has turned by an eighth of the grid (or warped by more than two
  // cells at a corner beyond that shift), so most of the canvas stays in view.
  const cv::Point2d c(0.5 * (grid.width - 1), 0.5 * (grid.height - 1));
  const auto map = [&](cv::Point2d q) {
    const cv::Vec3d v = canvas_from_curr_ * cv::Vec3d(q.x, q.y, 1);
    return cv::Point2d(v[0] / v[2], v[1] / v[2]);
  };
  const cv::Point2d t = map(c) - c;
  double departure = 0;
  for (const cv::Point2d& corner :
       {cv::Point2d(0, 0), cv::Point2d(grid.width - 1.0, 0), cv::Point2d(0, grid.height - 1.0),
        cv::Point2d(grid.width - 1.0, grid.height - 1.0)})
    departure = std::max(departure, cv::norm(map(corner) - corner - t));
  reanchor_ =
      std::abs(t.x) > grid.width / 8.0 || std::abs(t.y) > grid.height / 8.0 || departure > 2.0;
}

void TbdChannel::Standardise(int p, const TbdParams& params) {
  const cv::Mat& r = filter_.pooled(static_cast<Polarity>(p));
  const cv::Size win(params.clutter_window_cells, params.clutter_window_cells);
  Ensure(&mean_, r.size(), CV_32F);
  Ensure(&sq_, r.size(), CV_32F);
  Ensure(&mean_sq_, r.size(), CV_32F);
  cv::blur(r, mean_, win, {-1, -1}, cv::BORDER_REFLECT);
  cv::multiply(r, r, sq_);
  cv::blur(sq_, mean_sq_, win, {-1, -1}, cv::BORDER_REFLECT);
  const float floor2 = static_cast<float>(params.noise_floor_gl * params.noise_floor_gl);
  const float clip = static_cast<float>(params.z_clip_sigma);
  // The border's cells, whose response is not trusted, get z = 0.
  const int margin = UntrustedBorderCells(params);
  for (int y = 0; y < r.rows; ++y) {
    const float* rv = r.ptr<float>(y);
    const float* m = mean_.ptr<float>(y);
    const float* m2 = mean_sq_.ptr<float>(y);
    float* z = z_[p].ptr<float>(y);
    for (int x = 0; x < r.cols; ++x) {
      const float var = std::max(m2[x] - m[x] * m[x], floor2);
      z[x] = std::min(clip, (rv[x] - m[x]) / std::sqrt(var));
    }
    if (y < margin || y >= r.rows - margin) {
      std::fill(z, z + r.cols, 0.0f);
    } else {
      std::fill(z, z + std::min(margin, r.cols), 0.0f);
      std::fill(z + std::max(0, r.cols - margin), z + r.cols, 0.0f);
    }
  }
}

void TbdChannel::Integrate(int p, const TbdParams& params) {
  const cv::Size grid = z_[p].size();
  const float bias = static_cast<float>(params.bias_sigma);
  const float memory = static_cast<float>(params.memory);
  const bool first = frames_ == 0 || canvas_[p].size() != grid;
  Ensure(&stat_[p], grid, CV_32F);
  Ensure(&zc_, grid, CV_32F);
  Ensure(&warped_, grid, CV_32F);
  if (first) {
    Ensure(&canvas_[p], grid, CV_32F);
    canvas_[p].setTo(0);
  } else if (reanchor_) {
    // The canvas becomes the current grid: one resampling of the statistic.
    cv::warpPerspective(canvas_[p], warped_, cv::Mat(canvas_from_curr_), grid,
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, 0);
    std::swap(canvas_[p], warped_);
  }
  const bool identity = first || reanchor_;
  // This frame's z on the canvas (cells the frame does not see get none).
  if (identity)
    z_[p].copyTo(zc_);
  else
    WarpMax(z_[p], canvas_from_curr_.inv(), &zc_);
  const cv::Mat* best = &canvas_[p];
  if (params.search_radius_cells > 0) {
    Ensure(&best_, grid, CV_32F);
    const int side = 2 * params.search_radius_cells + 1;
    cv::dilate(canvas_[p], best_, cv::getStructuringElement(cv::MORPH_RECT, {side, side}));
    best = &best_;
  }
  for (int y = 0; y < grid.height; ++y) {
    const float* z = zc_.ptr<float>(y);
    const float* b = best->ptr<float>(y);
    float* s = canvas_[p].ptr<float>(y);
    for (int x = 0; x < grid.width; ++x) s[x] = std::max(0.0f, memory * b[x] + z[x] - bias);
  }
  // The statistic in the current frame's grid.
  if (identity)
    canvas_[p].copyTo(stat_[p]);
  else
    WarpMax(canvas_[p], canvas_from_curr_, &stat_[p]);
}

void TbdChannel::Extract(const TbdParams& params, std::vector<TbdCandidate>* out) {
  const cv::Size grid = z_[0].size();
  Ensure(&combined_, grid, CV_32F);
  Ensure(&combined_max_, grid, CV_32F);
  cv::max(stat_[0], stat_[1], combined_);
  const int side = 2 * (params.search_radius_cells + 1) + 1;
  cv::dilate(combined_, combined_max_, cv::getStructuringElement(cv::MORPH_RECT, {side, side}));
  const float thr = static_cast<float>(params.threshold);
  peaks_.clear();
  for (int y = 0; y < grid.height; ++y) {
    const float* cv_ = combined_.ptr<float>(y);
    const float* mx = combined_max_.ptr<float>(y);
    const float* sd = stat_[0].ptr<float>(y);
    for (int x = 0; x < grid.width; ++x)
      if (cv_[x] >= thr && cv_[x] >= mx[x])
        peaks_.push_back({cv_[x], x, y, sd[x] >= cv_[x] ? 0 : 1});
  }
  // Highest first; ties in raster order (deterministic).
  std::sort(peaks_.begin(), peaks_.end(), [](const Peak& a, const Peak& b) {
    if (a.s != b.s) return a.s > b.s;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  for (const Peak& pk : peaks_) {
    if (static_cast<int>(out->size()) >= params.max_candidates) break;
    TbdCandidate c;
    const Polarity pol = static_cast<Polarity>(pk.p);
    if (!Box(pol, {pk.x, pk.y}, params, &c)) continue;
    // A plateau or a second peak on the same target: keep the stronger one only.
    const bool duplicate = std::any_of(out->begin(), out->end(), [&](const TbdCandidate& o) {
      return o.bbox_px.contains(c.centre_px) || c.bbox_px.contains(o.centre_px);
    });
    if (duplicate) continue;
    c.statistic = pk.s;
    c.z = z_[pk.p].at<float>(pk.y, pk.x);
    c.polarity = pol;
    c.cell = {pk.x, pk.y};
    out->push_back(c);
  }
}

bool TbdChannel::Box(Polarity pol, cv::Point cell, const TbdParams& params, TbdCandidate* c) {
  const int level = filter_.pooled_level(pol).at<uint8_t>(cell.y, cell.x);
  const cv::Mat& img = filter_.level_image(level);
  const int block = params.cell_px >> level;
  const cv::Rect cell_rect =
      cv::Rect(cell.x * block, cell.y * block, block, block) & cv::Rect(0, 0, img.cols, img.rows);
  if (cell_rect.empty()) return false;
  // The peak response inside the cell.
  int peak = -1;
  cv::Point at;
  for (int y = cell_rect.y; y < cell_rect.y + cell_rect.height; ++y)
    for (int x = cell_rect.x; x < cell_rect.x + cell_rect.width; ++x) {
      const int v = filter_.Response(pol, level, x, y);
      if (v > peak) {
        peak = v;
        at = {x, y};
      }
    }
  if (peak <= 0) return false;
  // Its 4-connected region of at least half the peak, within structuring_px of the cell.
  const int m = params.structuring_px;
  const cv::Rect win = cv::Rect(cell_rect.x - m, cell_rect.y - m, cell_rect.width + 2 * m,
                                cell_rect.height + 2 * m) &
                       cv::Rect(0, 0, img.cols, img.rows);
  if (visited_.rows < win.height || visited_.cols < win.width)
    visited_.create(std::max(visited_.rows, win.height), std::max(visited_.cols, win.width), CV_8U);
  visited_(cv::Rect(0, 0, win.width, win.height)).setTo(0);
  const int floor_v = std::max(1, (peak + 1) / 2);
  int x0 = at.x, x1 = at.x, y0 = at.y, y1 = at.y;
  stack_.clear();
  stack_.push_back(at);
  visited_.at<uint8_t>(at.y - win.y, at.x - win.x) = 1;
  while (!stack_.empty()) {
    const cv::Point q = stack_.back();
    stack_.pop_back();
    x0 = std::min(x0, q.x);
    x1 = std::max(x1, q.x);
    y0 = std::min(y0, q.y);
    y1 = std::max(y1, q.y);
    const cv::Point nb[4] = {{q.x - 1, q.y}, {q.x + 1, q.y}, {q.x, q.y - 1}, {q.x, q.y + 1}};
    for (const cv::Point& n : nb) {
      if (!win.contains(n)) continue;
      uint8_t& seen = visited_.at<uint8_t>(n.y - win.y, n.x - win.x);
      if (seen) continue;
      seen = 1;
      if (filter_.Response(pol, level, n.x, n.y) >= floor_v) stack_.push_back(n);
    }
  }
  const double s = 1 << level;
  const double fw = size_.width, fh = size_.height;
  const double bx0 = std::min(fw, x0 * s), by0 = std::min(fh, y0 * s);
  const double bx1 = std::min(fw, (x1 + 1) * s), by1 = std::min(fh, (y1 + 1) * s);
  c->bbox_px = cv::Rect2d(bx0, by0, bx1 - bx0, by1 - by0);
  c->centre_px = {0.5 * (bx0 + bx1), 0.5 * (by0 + by1)};
  c->response_gl = peak;
  c->level = level;
  c->scale_px = params.structuring_px << level;
  return c->bbox_px.area() > 0;
}

}  // namespace aw
