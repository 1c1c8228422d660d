#include "core/homography/photometric_refine.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "core/homography/homography.hpp"

namespace aw {
namespace {

// Smallest |dT/dx| + |dT/dy| (central differences x 2, grey) for a template pixel to be used.
constexpr int kMinGradient = 6;
// Fewer usable samples than this and the refinement is not attempted.
constexpr int kMinSamples = 100;
// Steps end when the update moves the full-resolution corners by less than this (px).
constexpr double kConvergedPx = 0.002;

struct Photometric {
  double gain = 1, offset = 0;
};

double Bilinear(const cv::Mat& img, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0) + x0;
  const uchar* r1 = img.ptr<uchar>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

double HuberCost(double r, double k) {
  const double a = std::abs(r);
  return a <= k ? 0.5 * r * r : k * (a - 0.5 * k);
}

}  // namespace

void PhotometricRefiner::SelectSamples(const cv::Mat& prev, int wanted, double sc, double cx,
                                       double cy) {
  samples_.clear();
  const int w = prev.cols, h = prev.rows;
  const int per_cell = std::max(1, wanted / (kCellsX * kCellsY));
  // |dT/dx| + |dT/dy| at (x, y) (central differences x 2, grey).
  auto gradient = [&](int x, int y) {
    const uchar* r = prev.ptr<uchar>(y);
    return std::abs(r[x + 1] - r[x - 1]) +
           std::abs(prev.ptr<uchar>(y + 1)[x] - prev.ptr<uchar>(y - 1)[x]);
  };
  // Candidates are the pixels of the stride-2 grid; each cell keeps its per_cell strongest.
  // A pre-pass over a quarter of them (stride 4) gives each cell a gradient threshold that, on
  // textured ground, about 2 x per_cell grid pixels pass. The full grid is then only compared
  // with it (one vectorised gradient pass per grid row) and the few survivors ranked. The choice
  // equals the strongest per_cell of the whole grid whenever at least per_cell pixels pass;
  // otherwise that cell is scanned again at kMinGradient.
  const int need_coarse = std::max(1, per_cell / 2);
  row_grad_.resize(static_cast<size_t>(w));
  int x_lo[kCellsX], x_hi[kCellsX], threshold[kCellsX];
  for (int cxi = 0; cxi < kCellsX; ++cxi) {
    x_lo[cxi] = std::max(2, cxi * w / kCellsX);
    x_hi[cxi] = std::min(w - 3, (cxi + 1) * w / kCellsX);
  }
  auto collect = [&](int cxi, int y_lo, int y_hi, int t) {
    std::vector<std::pair<int, int>>& cand = cand_[cxi];
    for (int y = y_lo; y < y_hi; y += 2)
      for (int x = x_lo[cxi]; x < x_hi[cxi]; x += 2) {
        const int g = gradient(x, y);
        if (g >= t) cand.emplace_back(g, y * w + x);
      }
  };
  for (int cyi = 0; cyi < kCellsY; ++cyi) {
    const int y_lo = std::max(2, cyi * h / kCellsY),
              y_hi = std::min(h - 3, (cyi + 1) * h / kCellsY);
    for (int cxi = 0; cxi < kCellsX; ++cxi) {
      hist_.fill(0);
      for (int y = y_lo; y < y_hi; y += 4)
        for (int x = x_lo[cxi]; x < x_hi[cxi]; x += 4)
          ++hist_[static_cast<size_t>(std::min(gradient(x, y), kHistBins - 1))];
      threshold[cxi] = kMinGradient;
      for (int g = kHistBins - 1, above = 0; g > kMinGradient; --g) {
        above += hist_[static_cast<size_t>(g)];
        if (above >= need_coarse) {
          threshold[cxi] = g;
          break;
        }
      }
      cand_[cxi].clear();
    }
    uint16_t* grad = row_grad_.data();
    const int gx_lo = x_lo[0], gx_hi = x_hi[kCellsX - 1];
    for (int y = y_lo; y < y_hi; y += 2) {
      const uchar* r = prev.ptr<uchar>(y);
      const uchar* up = prev.ptr<uchar>(y - 1);
      const uchar* dn = prev.ptr<uchar>(y + 1);
      // |a - b| as max - min keeps the arithmetic in 8 bits until the sum (vectorises well).
      for (int x = gx_lo; x < gx_hi; ++x) {
        const uchar a = r[x + 1], b = r[x - 1], c = dn[x], d = up[x];
        grad[x] = static_cast<uint16_t>(static_cast<uchar>(std::max(a, b) - std::min(a, b)) +
                                        static_cast<uchar>(std::max(c, d) - std::min(c, d)));
      }
      for (int cxi = 0; cxi < kCellsX; ++cxi) {
        const int t = threshold[cxi];
        std::vector<std::pair<int, int>>& cand = cand_[cxi];
        for (int x = x_lo[cxi]; x < x_hi[cxi]; x += 2)
          if (grad[x] >= t) cand.emplace_back(grad[x], y * w + x);
      }
    }
    for (int cxi = 0; cxi < kCellsX; ++cxi) {
      std::vector<std::pair<int, int>>& cand = cand_[cxi];
      if (static_cast<int>(cand.size()) < per_cell && threshold[cxi] > kMinGradient) {
        cand.clear();
        collect(cxi, y_lo, y_hi, kMinGradient);
      }
      if (static_cast<int>(cand.size()) > per_cell) {
        // Strongest first; ties broken by position so the choice is deterministic.
        std::nth_element(cand.begin(), cand.begin() + per_cell, cand.end(),
                         [](const auto& a, const auto& b) {
                           return a.first != b.first ? a.first > b.first : a.second < b.second;
                         });
        cand.resize(static_cast<size_t>(per_cell));
      }
      for (const auto& [g, idx] : cand) {
        const int x = idx % w, y = idx / w;
        const uchar* r = prev.ptr<uchar>(y);
        Sample smp;
        smp.u = static_cast<float>((x - cx) / sc);
        smp.v = static_cast<float>((y - cy) / sc);
        smp.t = r[x];
        // Gradient in normalised coordinates (x = sc u + cx).
        const double gu = 0.5 * (r[x + 1] - r[x - 1]) * sc;
        const double gv = 0.5 * (prev.ptr<uchar>(y + 1)[x] - prev.ptr<uchar>(y - 1)[x]) * sc;
        const double u = smp.u, v = smp.v;
        const double jx[8] = {u, v, 1, 0, 0, 0, -u * u, -u * v};
        const double jy[8] = {0, 0, 0, u, v, 1, -u * v, -v * v};
        for (int k = 0; k < 8; ++k) smp.sd[k] = static_cast<float>(gu * jx[k] + gv * jy[k]);
        samples_.push_back(smp);
      }
    }
  }
}

namespace {

// The steps of PhotometricRefiner::Refine over its samples (S: its Sample type, with the
// normalised template coordinates u, v, the template intensity t and the steepest-descent row
// sd[8]). m maps normalised template coordinates to normalised current-level coordinates;
// sc, cx, cy are the level's normalisation (pixel = sc x normalised + centre).

// warped[i] = the current level at sample i's image under m (bilinear), NaN outside it;
// returns how many samples fall inside.
template <class S>
int WarpSamples(const std::vector<S>& samples, const cv::Mat& curr_level, const cv::Matx33d& m,
                double sc, double cx, double cy, std::vector<float>* warped_out) {
  std::vector<float>& warped = *warped_out;
  const double x_max = curr_level.cols - 1.001, y_max = curr_level.rows - 1.001;
  int valid = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const S& q = samples[i];
    const double z = m(2, 0) * q.u + m(2, 1) * q.v + m(2, 2);
    const double x = sc * (m(0, 0) * q.u + m(0, 1) * q.v + m(0, 2)) / z + cx;
    const double y = sc * (m(1, 0) * q.u + m(1, 1) * q.v + m(1, 2)) / z + cy;
    if (z > 0 && x >= 0 && y >= 0 && x < x_max && y < y_max) {
      warped[i] = static_cast<float>(Bilinear(curr_level, x, y));
      ++valid;
    } else {
      warped[i] = NAN;
    }
  }
  return valid;
}

// Fits current = gain x template + offset over the valid samples (weights `weight`, gain in
// 0.5 .. 2) and sets resid[i] = (warped[i] - offset) / gain - template (grey; NaN where warped
// is).
template <class S>
void PhotometricResiduals(const std::vector<S>& samples, const std::vector<float>& warped,
                          const std::vector<float>& weight, std::vector<float>* resid) {
  const size_t n = samples.size();
  double sw = 0, st = 0, si = 0, stt = 0, sti = 0;
  for (size_t i = 0; i < n; ++i) {
    if (std::isnan(warped[i])) continue;
    const double w = weight[i], t = samples[i].t, v = warped[i];
    sw += w, st += w * t, si += w * v, stt += w * t * t, sti += w * t * v;
  }
  Photometric p;
  if (sw > 0) {
    const double mt = st / sw, mi = si / sw, var = stt / sw - mt * mt;
    if (var > 1e-6) p.gain = std::clamp((sti / sw - mt * mi) / var, 0.5, 2.0);
    p.offset = mi - p.gain * mt;
  }
  for (size_t i = 0; i < n; ++i)
    (*resid)[i] = std::isnan(warped[i])
                      ? NAN
                      : static_cast<float>((warped[i] - p.offset) / p.gain - samples[i].t);
}

// 1.4826 x the median |resid| of the valid samples, at least 1 (grey); scratch: reused buffer.
double RobustSigma(const std::vector<float>& resid, std::vector<float>* scratch) {
  scratch->clear();
  for (const float r : resid)
    if (!std::isnan(r)) scratch->push_back(std::abs(r));
  if (scratch->empty()) return 1.0;
  auto mid = scratch->begin() + static_cast<std::ptrdiff_t>(scratch->size() / 2);
  std::nth_element(scratch->begin(), mid, scratch->end());
  return std::max(1.0, 1.4826 * *mid);
}

// Mean Huber cost (threshold k, grey) of the valid residuals; *valid = their count.
double HuberMeanCost(const std::vector<float>& resid, double k, int* valid) {
  double c = 0;
  *valid = 0;
  for (const float r : resid) {
    if (std::isnan(r)) continue;
    c += HuberCost(r, k);
    ++*valid;
  }
  return *valid > 0 ? c / *valid : 0.0;
}

// One robust Gauss-Newton step: sets weight (Huber, threshold k) and solves the weighted normal
// equations for the inverse-compositional update *delta (normalised coordinates); wsd: scratch,
// 8 per sample. False when the system is singular or the update not finite.
template <class S>
bool GaussNewtonStep(const std::vector<S>& samples, const std::vector<float>& resid, double k,
                     std::vector<float>* weight, std::vector<float>* wsd_buf, cv::Matx33d* delta) {
  const size_t n = samples.size();
  // Normal equations A = sum w sd sd^T as one float matrix product over the samples (8 x n by
  // n x 8; invalid samples get weight 0), and b = sum w r sd in double: its terms cancel near
  // the optimum, and b = 0 is where the steps stop.
  Eigen::Matrix<double, 8, 1> b = Eigen::Matrix<double, 8, 1>::Zero();
  for (size_t i = 0; i < n; ++i) {
    const float r = resid[i];
    float w = 0.f;
    if (!std::isnan(r)) {
      const float ar = std::abs(r);
      w = ar <= k ? 1.f : static_cast<float>(k / ar);
    }
    (*weight)[i] = w;
    const double wr = std::isnan(r) ? 0.0 : static_cast<double>(w) * r;
    for (int j = 0; j < 8; ++j) {
      (*wsd_buf)[8 * i + static_cast<size_t>(j)] = w * samples[i].sd[j];
      b(j) += wr * samples[i].sd[j];
    }
  }
  const Eigen::Map<const Eigen::Matrix<float, 8, Eigen::Dynamic>, 0, Eigen::OuterStride<>> sd(
      samples[0].sd, 8, static_cast<Eigen::Index>(n),
      Eigen::OuterStride<>(sizeof(S) / sizeof(float)));
  const Eigen::Map<const Eigen::Matrix<float, 8, Eigen::Dynamic>> wsd(wsd_buf->data(), 8,
                                                                      static_cast<Eigen::Index>(n));
  const Eigen::Matrix<float, 8, 8> af = wsd * sd.transpose();
  const Eigen::Matrix<double, 8, 8> a = af.cast<double>();
  const Eigen::LDLT<Eigen::Matrix<double, 8, 8>> ldlt(a);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 8, 1> p = ldlt.solve(b);
  if (!p.allFinite()) return false;
  *delta = cv::Matx33d(1 + p(0), p(1), p(2), p(3), 1 + p(4), p(5), p(6), p(7), 1);
  return true;
}

}  // namespace

PhotometricRefineResult PhotometricRefiner::Refine(const cv::Mat& prev_level,
                                                   const cv::Mat& curr_level, int level,
                                                   cv::Size full, const HomographyParams& params,
                                                   cv::Matx33d* curr_from_prev) {
  PhotometricRefineResult res;
  CV_Assert(prev_level.type() == CV_8UC1 && curr_level.type() == CV_8UC1);
  if (prev_level.size() != curr_level.size() || prev_level.cols < 16 || prev_level.rows < 16) {
    res.reason = "pyramid level too small or mismatched";
    return res;
  }
  const double s = 1.0 / (1 << level);
  const double cx = 0.5 * (prev_level.cols - 1), cy = 0.5 * (prev_level.rows - 1);
  const double sc = 0.5 * std::max(prev_level.cols, prev_level.rows);
  const cv::Matx33d S(s, 0, 0, 0, s, 0, 0, 0, 1), S_inv(1 / s, 0, 0, 0, 1 / s, 0, 0, 0, 1);
  const cv::Matx33d N(1 / sc, 0, -cx / sc, 0, 1 / sc, -cy / sc, 0, 0, 1);
  const cv::Matx33d N_inv(sc, 0, cx, 0, sc, cy, 0, 0, 1);
  auto to_full = [&](const cv::Matx33d& hn) {
    cv::Matx33d h = S_inv * N_inv * hn * N * S;
    return h * (1.0 / h(2, 2));
  };
  const cv::Matx33d input = *curr_from_prev;
  cv::Matx33d hn = N * S * input * S_inv * N_inv;

  SelectSamples(prev_level, params.photometric_samples, sc, cx, cy);
  res.samples = static_cast<int>(samples_.size());
  if (res.samples < kMinSamples) {
    res.reason = "too few textured pixels (" + std::to_string(res.samples) + ")";
    return res;
  }
  const size_t n = samples_.size();
  warped_.resize(n);
  resid_.resize(n);
  weight_.assign(n, 1.f);
  wsd_.resize(8 * n);

  if (WarpSamples(samples_, curr_level, hn, sc, cx, cy, &warped_) < kMinSamples) {
    res.reason = "too few samples inside the current frame";
    return res;
  }
  PhotometricResiduals(samples_, warped_, weight_, &resid_);
  const double k = 1.345 * RobustSigma(resid_, &scratch_);
  int valid0 = 0;
  const double cost_before = HuberMeanCost(resid_, k, &valid0);
  res.rms_before = std::sqrt(2 * cost_before);

  const double wf = full.width - 1, hf = full.height - 1;
  const cv::Point2d corners[4] = {{0, 0}, {wf, 0}, {0, hf}, {wf, hf}};
  for (int it = 0; it < params.photometric_iterations; ++it) {
    if (it > 0) {
      if (WarpSamples(samples_, curr_level, hn, sc, cx, cy, &warped_) < kMinSamples) break;
      PhotometricResiduals(samples_, warped_, weight_, &resid_);
    }
    cv::Matx33d delta;
    if (!GaussNewtonStep(samples_, resid_, 1.345 * RobustSigma(resid_, &scratch_), &weight_, &wsd_,
                         &delta))
      break;
    const cv::Matx33d next = hn * delta.inv();
    ++res.iterations;
    const double step = MeanCornerError(to_full(next), to_full(hn), full);
    hn = next;
    if (!std::isfinite(step) || step < kConvergedPx) break;
  }

  const cv::Matx33d refined = to_full(hn);
  double shift = 0;
  for (const cv::Point2d& c : corners) {
    const cv::Point2d d = ApplyHomography(refined, c) - ApplyHomography(input, c);
    shift += std::hypot(d.x, d.y) / 4;
  }
  res.shift_px = shift;
  if (WarpSamples(samples_, curr_level, hn, sc, cx, cy, &warped_) < kMinSamples) {
    res.reason = "refined model leaves the current frame";
    return res;
  }
  std::fill(weight_.begin(), weight_.end(), 1.f);
  PhotometricResiduals(samples_, warped_, weight_, &resid_);
  int valid1 = 0;
  const double cost_after = HuberMeanCost(resid_, k, &valid1);
  res.rms_after = std::sqrt(2 * cost_after);
  if (!std::isfinite(shift) || shift > params.photometric_max_shift_px) {
    res.reason = "moved the corners " + std::to_string(shift) + " px";
    return res;
  }
  if (!(cost_after <= cost_before) || valid1 < valid0 / 2) {
    res.reason = "residual did not fall";
    return res;
  }
  *curr_from_prev = refined;
  res.applied = true;
  return res;
}

}  // namespace aw
