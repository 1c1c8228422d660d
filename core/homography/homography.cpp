#include "core/homography/homography.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

namespace aw {
namespace {

// The four corner pixels of an image of `image` size (x right, y down).
std::array<cv::Point2d, 4> ImageCorners(cv::Size image) {
  return {{{0, 0},
           {image.width - 1.0, 0},
           {0, image.height - 1.0},
           {image.width - 1.0, image.height - 1.0}}};
}

// Hartley normalisation: translate the centroid to the origin, scale the mean distance to
// sqrt(2). Returns T (3x3) with x_normalised = T x.
template <class Pt, class Index>
bool Normalization(const std::vector<Pt>& pts, const Index& index, int n, Eigen::Matrix3d* t) {
  double cx = 0, cy = 0;
  for (int k = 0; k < n; ++k) {
    const Pt& p = pts[static_cast<size_t>(index(k))];
    cx += p.x;
    cy += p.y;
  }
  cx /= n;
  cy /= n;
  double mean_dist = 0;
  for (int k = 0; k < n; ++k) {
    const Pt& p = pts[static_cast<size_t>(index(k))];
    mean_dist += std::hypot(p.x - cx, p.y - cy);
  }
  mean_dist /= n;
  if (!(mean_dist > 1e-9)) return false;
  const double s = std::sqrt(2.0) / mean_dist;
  *t << s, 0, -s * cx, 0, s, -s * cy, 0, 0, 1;
  return true;
}

template <class Pt, class Index>
std::optional<cv::Matx33d> DltImpl(const std::vector<Pt>& src, const std::vector<Pt>& dst,
                                   const Index& index, int n) {
  if (n < 4) return std::nullopt;
  Eigen::Matrix3d ts, td;
  if (!Normalization(src, index, n, &ts) || !Normalization(dst, index, n, &td)) return std::nullopt;
  Eigen::Matrix<double, Eigen::Dynamic, 9> a(2 * n, 9);
  for (int k = 0; k < n; ++k) {
    const size_t i = static_cast<size_t>(index(k));
    const double x = ts(0, 0) * src[i].x + ts(0, 2), y = ts(1, 1) * src[i].y + ts(1, 2);
    const double u = td(0, 0) * dst[i].x + td(0, 2), v = td(1, 1) * dst[i].y + td(1, 2);
    // Two rows of x' x (H x) = 0 (eq. 5) for x = (x, y, 1), x' = (u, v, 1).
    a.row(2 * k) << 0, 0, 0, -x, -y, -1, v * x, v * y, v;
    a.row(2 * k + 1) << x, y, 1, 0, 0, 0, -u * x, -u * y, -u;
  }
  Eigen::Matrix<double, 9, 1> h;
  Eigen::Matrix<double, 9, 1> sv;
  if (n == 4) {
    // Minimal sample: 8x9, pad to 9x9 with a zero row so the full V is available.
    Eigen::Matrix<double, 9, 9> a9 = Eigen::Matrix<double, 9, 9>::Zero();
    a9.topRows<8>() = a;
    Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(a9, Eigen::ComputeFullV);
    h = svd.matrixV().col(8);
    sv = svd.singularValues();
    // Rank 8 required: the second-smallest singular value must not vanish.
    if (!(sv(7) > 1e-9 * sv(0))) return std::nullopt;
  } else {
    Eigen::BDCSVD<Eigen::Matrix<double, Eigen::Dynamic, 9>> svd(a, Eigen::ComputeThinV);
    h = svd.matrixV().col(8);
    sv = svd.singularValues();
    if (!(sv(7) > 1e-9 * sv(0))) return std::nullopt;
  }
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const Eigen::Matrix3d hd = td.inverse() * hn * ts;
  cv::Matx33d out;
  const double scale = std::abs(hd(2, 2)) > 1e-12 ? 1.0 / hd(2, 2) : 1.0 / hd.norm();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = hd(r, c) * scale;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(out(r, c))) return std::nullopt;
  return out;
}

// Twice the signed area of triangle abc.
double Cross(const cv::Point2f& a, const cv::Point2f& b, const cv::Point2f& c) {
  return static_cast<double>(b.x - a.x) * (c.y - a.y) -
         static_cast<double>(b.y - a.y) * (c.x - a.x);
}

// A minimal sample is degenerate when any three of its points are (nearly) collinear in
// either image.
bool SampleDegenerate(const std::vector<cv::Point2f>& pts, const std::vector<int>& s) {
  static constexpr int kTriples[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  for (const auto& t : kTriples) {
    const cv::Point2f& a = pts[static_cast<size_t>(s[static_cast<size_t>(t[0])])];
    const cv::Point2f& b = pts[static_cast<size_t>(s[static_cast<size_t>(t[1])])];
    const cv::Point2f& c = pts[static_cast<size_t>(s[static_cast<size_t>(t[2])])];
    if (std::abs(Cross(a, b, c)) < 4.0) return true;  // < 2 px^2 triangle
  }
  return false;
}

// Levenberg-Marquardt on the 8 free entries of H (h22 = 1) minimising the sum of squared
// transfer errors of the listed pairs, in Hartley-normalised coordinates (a similarity per
// image, so the minimiser is the one of the pixel error). Returns false (h untouched) when it
// cannot improve on h.
bool RefineHomographyLm(const std::vector<cv::Point2f>& src, const std::vector<cv::Point2f>& dst,
                        const std::vector<int>& index, int iterations, cv::Matx33d* h_px) {
  const int n = static_cast<int>(index.size());
  if (n < 5 || iterations <= 0) return false;
  const auto id = [&index](int k) { return index[static_cast<size_t>(k)]; };
  Eigen::Matrix3d ts, td;
  if (!Normalization(src, id, n, &ts) || !Normalization(dst, id, n, &td)) return false;
  Eigen::Matrix3d hp;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) hp(r, c) = (*h_px)(r, c);
  Eigen::Matrix3d hn = td * hp * ts.inverse();
  if (!(std::abs(hn(2, 2)) > 1e-12)) return false;
  hn /= hn(2, 2);
  const auto cost = [&](const Eigen::Matrix3d& m) {
    double sum = 0;
    for (int k = 0; k < n; ++k) {
      const size_t i = static_cast<size_t>(id(k));
      const double x = ts(0, 0) * src[i].x + ts(0, 2), y = ts(1, 1) * src[i].y + ts(1, 2);
      const double u = td(0, 0) * dst[i].x + td(0, 2), v = td(1, 1) * dst[i].y + td(1, 2);
      const double w = m(2, 0) * x + m(2, 1) * y + 1.0;
      if (!(w > 1e-9)) return 1e300;
      const double du = (m(0, 0) * x + m(0, 1) * y + m(0, 2)) / w - u;
      const double dv = (m(1, 0) * x + m(1, 1) * y + m(1, 2)) / w - v;
      sum += du * du + dv * dv;
    }
    return sum;
  };
  double current = cost(hn);
  const double start = current;
  double lambda = 1e-3;
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, 8, 8> jtj = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 8, 1> jtr = Eigen::Matrix<double, 8, 1>::Zero();
    for (int k = 0; k < n; ++k) {
      const size_t i = static_cast<size_t>(id(k));
      const double x = ts(0, 0) * src[i].x + ts(0, 2), y = ts(1, 1) * src[i].y + ts(1, 2);
      const double u = td(0, 0) * dst[i].x + td(0, 2), v = td(1, 1) * dst[i].y + td(1, 2);
      const double w = hn(2, 0) * x + hn(2, 1) * y + 1.0;
      const double pu = (hn(0, 0) * x + hn(0, 1) * y + hn(0, 2)) / w;
      const double pv = (hn(1, 0) * x + hn(1, 1) * y + hn(1, 2)) / w;
      Eigen::Matrix<double, 8, 1> ju, jv;
      ju << x / w, y / w, 1 / w, 0, 0, 0, -pu * x / w, -pu * y / w;
      jv << 0, 0, 0, x / w, y / w, 1 / w, -pv * x / w, -pv * y / w;
      jtj.noalias() += ju * ju.transpose() + jv * jv.transpose();
      jtr.noalias() += ju * (pu - u) + jv * (pv - v);
    }
    bool stepped = false;
    for (int tries = 0; tries < 6 && !stepped; ++tries) {
      Eigen::Matrix<double, 8, 8> a = jtj;
      for (int d = 0; d < 8; ++d) a(d, d) *= 1.0 + lambda;
      const Eigen::Matrix<double, 8, 1> step = a.ldlt().solve(-jtr);
      if (!step.allFinite()) break;
      Eigen::Matrix3d cand = hn;
      for (int p = 0; p < 8; ++p) cand(p / 3, p % 3) += step(p);
      const double c = cost(cand);
      if (c < current) {
        hn = cand;
        const bool converged = current - c < 1e-12 * (1 + current);
        current = c;
        lambda = std::max(1e-9, lambda / 10);
        stepped = true;
        if (converged) it = iterations;
      } else {
        lambda *= 10;
      }
    }
    if (!stepped) break;
  }
  if (!(current < start)) return false;
  const Eigen::Matrix3d out = td.inverse() * hn * ts;
  if (!out.allFinite() || !(std::abs(out(2, 2)) > 1e-12)) return false;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*h_px)(r, c) = out(r, c) / out(2, 2);
  return true;
}

// Predicted standard error (px) of the images of the frame's four corners under h, averaged:
// first-order propagation of the inliers' residual scatter through the Gauss-Newton normal
// matrix of the transfer error (in Hartley-normalised coordinates). Large when the inliers
// constrain the model only in a small part of the frame, so that the rest is extrapolated.
double CornerUncertaintyPx(const std::vector<cv::Point2f>& src, const std::vector<cv::Point2f>& dst,
                           const std::vector<int>& index, const cv::Matx33d& h_px, cv::Size image) {
  const int n = static_cast<int>(index.size());
  if (n < 5) return std::numeric_limits<double>::infinity();
  const auto id = [&index](int k) { return index[static_cast<size_t>(k)]; };
  Eigen::Matrix3d ts, td;
  if (!Normalization(src, id, n, &ts) || !Normalization(dst, id, n, &td))
    return std::numeric_limits<double>::infinity();
  Eigen::Matrix3d hp;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) hp(r, c) = h_px(r, c);
  Eigen::Matrix3d hn = td * hp * ts.inverse();
  if (!(std::abs(hn(2, 2)) > 1e-12)) return std::numeric_limits<double>::infinity();
  hn /= hn(2, 2);
  const auto jacobian = [&hn](double x, double y, Eigen::Matrix<double, 8, 1>* ju,
                              Eigen::Matrix<double, 8, 1>* jv, double* pu, double* pv) {
    const double w = hn(2, 0) * x + hn(2, 1) * y + 1.0;
    *pu = (hn(0, 0) * x + hn(0, 1) * y + hn(0, 2)) / w;
    *pv = (hn(1, 0) * x + hn(1, 1) * y + hn(1, 2)) / w;
    *ju << x / w, y / w, 1 / w, 0, 0, 0, -*pu * x / w, -*pu * y / w;
    *jv << 0, 0, 0, x / w, y / w, 1 / w, -*pv * x / w, -*pv * y / w;
    return w;
  };
  Eigen::Matrix<double, 8, 8> jtj = Eigen::Matrix<double, 8, 8>::Zero();
  double sum2 = 0;
  Eigen::Matrix<double, 8, 1> ju, jv;
  for (int k = 0; k < n; ++k) {
    const size_t i = static_cast<size_t>(id(k));
    const double x = ts(0, 0) * src[i].x + ts(0, 2), y = ts(1, 1) * src[i].y + ts(1, 2);
    const double u = td(0, 0) * dst[i].x + td(0, 2), v = td(1, 1) * dst[i].y + td(1, 2);
    double pu, pv;
    if (!(jacobian(x, y, &ju, &jv, &pu, &pv) > 1e-9))
      return std::numeric_limits<double>::infinity();
    jtj.noalias() += ju * ju.transpose() + jv * jv.transpose();
    sum2 += (pu - u) * (pu - u) + (pv - v) * (pv - v);
  }
  // Per-coordinate residual variance, floored at (0.1 px)^2 so an exact fit still reports how
  // far the model is extrapolated.
  const double floor_n = 0.1 * td(0, 0);
  const double var = std::max(sum2 / std::max(1, 2 * n - 8), floor_n * floor_n);
  Eigen::LDLT<Eigen::Matrix<double, 8, 8>> ldlt(jtj);
  if (ldlt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const std::array<cv::Point2d, 4> corners = ImageCorners(image);
  double sum_sd = 0;
  for (const auto& c : corners) {
    const double x = ts(0, 0) * c.x + ts(0, 2), y = ts(1, 1) * c.y + ts(1, 2);
    double pu, pv;
    if (!(jacobian(x, y, &ju, &jv, &pu, &pv) > 1e-9))
      return std::numeric_limits<double>::infinity();
    const double vu = ju.dot(ldlt.solve(ju)), vv = jv.dot(ldlt.solve(jv));
    sum_sd += std::sqrt(std::max(0.0, var * (vu + vv))) / td(0, 0);
  }
  const double out = sum_sd / 4.0;
  return std::isfinite(out) ? out : std::numeric_limits<double>::infinity();
}

}  // namespace

std::optional<cv::Matx33d> NormalizedDlt(const std::vector<cv::Point2f>& src,
                                         const std::vector<cv::Point2f>& dst) {
  if (src.size() != dst.size()) return std::nullopt;
  return DltImpl(
      src, dst, [](int k) { return k; }, static_cast<int>(src.size()));
}

std::optional<cv::Matx33d> NormalizedDlt(const std::vector<cv::Point2d>& src,
                                         const std::vector<cv::Point2d>& dst) {
  if (src.size() != dst.size()) return std::nullopt;
  return DltImpl(
      src, dst, [](int k) { return k; }, static_cast<int>(src.size()));
}

std::optional<cv::Matx33d> NormalizedDlt(const std::vector<cv::Point2f>& src,
                                         const std::vector<cv::Point2f>& dst,
                                         const std::vector<int>& index) {
  if (src.size() != dst.size()) return std::nullopt;
  return DltImpl(
      src, dst, [&index](int k) { return index[static_cast<size_t>(k)]; },
      static_cast<int>(index.size()));
}

cv::Point2d ApplyHomography(const cv::Matx33d& h, cv::Point2d p) {
  const double w = h(2, 0) * p.x + h(2, 1) * p.y + h(2, 2);
  return {(h(0, 0) * p.x + h(0, 1) * p.y + h(0, 2)) / w,
          (h(1, 0) * p.x + h(1, 1) * p.y + h(1, 2)) / w};
}

double MeanCornerError(const cv::Matx33d& a, const cv::Matx33d& b, cv::Size image) {
  const std::array<cv::Point2d, 4> corners = ImageCorners(image);
  double sum = 0;
  for (const auto& c : corners) {
    const cv::Point2d d = ApplyHomography(a, c) - ApplyHomography(b, c);
    sum += std::hypot(d.x, d.y);
  }
  return sum / 4.0;
}

HomographyStatus CheckPlausible(const cv::Matx33d& h, cv::Size image,
                                const HomographyParams& params, std::string* reason) {
  const double cx = image.width / 2.0, cy = image.height / 2.0;
  // Every corner must stay in front (w > 0) and finite.
  const std::array<cv::Point2d, 4> corners = ImageCorners(image);
  for (const auto& c : corners) {
    const double w = h(2, 0) * c.x + h(2, 1) * c.y + h(2, 2);
    if (!(w > 1e-6)) {
      *reason = "a corner maps behind the camera (projective flip)";
      return HomographyStatus::kImplausible;
    }
  }
  // Jacobian of the mapping at the image centre: the local affine part.
  const double w = h(2, 0) * cx + h(2, 1) * cy + h(2, 2);
  const double u = (h(0, 0) * cx + h(0, 1) * cy + h(0, 2)) / w;
  const double v = (h(1, 0) * cx + h(1, 1) * cy + h(1, 2)) / w;
  Eigen::Matrix2d j;
  j << (h(0, 0) - u * h(2, 0)) / w, (h(0, 1) - u * h(2, 1)) / w, (h(1, 0) - v * h(2, 0)) / w,
      (h(1, 1) - v * h(2, 1)) / w;
  const double det = j.determinant();
  if (!std::isfinite(det) || std::abs(det) < 1e-8) {
    *reason = "near-singular homography";
    return HomographyStatus::kDegenerate;
  }
  if (det < 0) {
    *reason = "homography flips the image";
    return HomographyStatus::kImplausible;
  }
  const double scale = std::sqrt(det);
  if (scale > params.max_scale_change || 1.0 / scale > params.max_scale_change) {
    *reason = "scale change " + std::to_string(scale) + " beyond max_scale_change";
    return HomographyStatus::kImplausible;
  }
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(j);
  const double aniso = svd.singularValues()(0) / svd.singularValues()(1);
  if (!(aniso <= params.max_anisotropy)) {
    *reason = "anisotropy " + std::to_string(aniso) + " beyond max_anisotropy";
    return HomographyStatus::kImplausible;
  }
  return HomographyStatus::kOk;
}

namespace {

int MinimalSample(FallbackModel model) {
  switch (model) {
    case FallbackModel::kTranslation:
      return 1;
    case FallbackModel::kSimilarity:
      return 2;
    case FallbackModel::kAffine:
      return 3;
    case FallbackModel::kOff:
      break;
  }
  return 0;
}

}  // namespace

std::optional<cv::Matx33d> FitLowDofModel(FallbackModel model, const std::vector<cv::Point2f>& src,
                                          const std::vector<cv::Point2f>& dst,
                                          const std::vector<int>& index) {
  const int need = MinimalSample(model);
  const int n = static_cast<int>(index.size());
  if (need == 0 || n < need) return std::nullopt;
  // Centroids, then the linear part on centred coordinates (well conditioned in pixels).
  double sx = 0, sy = 0, dx = 0, dy = 0;
  for (int i : index) {
    const size_t k = static_cast<size_t>(i);
    sx += src[k].x;
    sy += src[k].y;
    dx += dst[k].x;
    dy += dst[k].y;
  }
  sx /= n;
  sy /= n;
  dx /= n;
  dy /= n;
  Eigen::Matrix2d a = Eigen::Matrix2d::Identity();
  if (model == FallbackModel::kSimilarity) {
    // u' = p x' - q y', v' = q x' + p y' in the least-squares sense.
    double ss = 0, pn = 0, qn = 0;
    for (int i : index) {
      const size_t k = static_cast<size_t>(i);
      const double x = src[k].x - sx, y = src[k].y - sy, u = dst[k].x - dx, v = dst[k].y - dy;
      ss += x * x + y * y;
      pn += x * u + y * v;
      qn += x * v - y * u;
    }
    if (!(ss > 1e-9)) return std::nullopt;
    a << pn / ss, -qn / ss, qn / ss, pn / ss;
  } else if (model == FallbackModel::kAffine) {
    Eigen::Matrix2d sst = Eigen::Matrix2d::Zero(), dst_st = Eigen::Matrix2d::Zero();
    for (int i : index) {
      const size_t k = static_cast<size_t>(i);
      const Eigen::Vector2d p(src[k].x - sx, src[k].y - sy), q(dst[k].x - dx, dst[k].y - dy);
      sst += p * p.transpose();
      dst_st += q * p.transpose();
    }
    const double tr = sst.trace();
    if (!(tr > 1e-9) || !(std::abs(sst.determinant()) > 1e-9 * tr * tr)) return std::nullopt;
    a = dst_st * sst.inverse();
  }
  const Eigen::Vector2d t = Eigen::Vector2d(dx, dy) - a * Eigen::Vector2d(sx, sy);
  const cv::Matx33d out(a(0, 0), a(0, 1), t(0), a(1, 0), a(1, 1), t(1), 0, 0, 1);
  for (double v : out.val)
    if (!std::isfinite(v)) return std::nullopt;
  return out;
}

std::optional<cv::Matx33d> FitLowDofModelRobust(FallbackModel model,
                                                const std::vector<cv::Point2f>& src,
                                                const std::vector<cv::Point2f>& dst,
                                                double threshold_px, int max_iterations, int seed,
                                                std::vector<int>* inliers) {
  inliers->clear();
  const int need = MinimalSample(model);
  const int n = static_cast<int>(std::min(src.size(), dst.size()));
  if (need == 0 || n < need) return std::nullopt;
  const double thr2 = threshold_px * threshold_px;
  const auto count = [&](const cv::Matx33d& m, std::vector<int>* in, double* score) {
    if (in) in->clear();
    int c = 0;
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const size_t k = static_cast<size_t>(i);
      const double du = m(0, 0) * src[k].x + m(0, 1) * src[k].y + m(0, 2) - dst[k].x;
      const double dv = m(1, 0) * src[k].x + m(1, 1) * src[k].y + m(1, 2) - dst[k].y;
      const double e2 = std::min(thr2, du * du + dv * dv);
      if (e2 < thr2) {
        ++c;
        if (in) in->push_back(i);
      }
      s += e2;
    }
    *score = s;
    return c;
  };
  std::mt19937 rng(static_cast<std::uint32_t>(seed));
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> sample(static_cast<size_t>(need));
  std::optional<cv::Matx33d> best;
  int best_count = -1;
  double best_score = 0;
  long long max_iter = max_iterations;
  for (long long it = 0; it < max_iter; ++it) {
    for (int k = 0; k < need; ++k) {
      int idx;
      bool dup;
      do {
        idx = pick(rng);
        dup = false;
        for (int j = 0; j < k; ++j) dup = dup || sample[static_cast<size_t>(j)] == idx;
      } while (dup);
      sample[static_cast<size_t>(k)] = idx;
    }
    const auto m = FitLowDofModel(model, src, dst, sample);
    if (!m) continue;
    double score = 0;
    const int c = count(*m, nullptr, &score);
    if (c > best_count || (c == best_count && score < best_score)) {
      best = m;
      best_count = c;
      best_score = score;
      const double p_good = std::pow(static_cast<double>(c) / n, need);
      if (p_good >= 1.0 - 1e-12) {
        max_iter = std::min<long long>(max_iter, it + 1);
      } else if (p_good > 1e-12) {
        const double k = std::log(1.0 - 0.995) / std::log(1.0 - p_good);
        max_iter = std::min<long long>(max_iterations,
                                       static_cast<long long>(std::ceil(std::max(k, 1.0))));
      }
    }
  }
  if (!best) return std::nullopt;
  double score = 0;
  count(*best, inliers, &score);
  std::vector<int> next;
  for (int pass = 0; pass < 2; ++pass) {
    const auto refit = FitLowDofModel(model, src, dst, *inliers);
    if (!refit) break;
    if (count(*refit, &next, &score) < static_cast<int>(inliers->size())) break;
    best = refit;
    inliers->swap(next);
  }
  return best;
}

void HomographyEstimator::TryFallback(const std::vector<cv::Point2f>& prev_px,
                                      const std::vector<cv::Point2f>& curr_px, cv::Size image,
                                      const HomographyParams& params, HomographyResult* out) {
  if (params.fallback_model == FallbackModel::kOff) return;
  const auto m = FitLowDofModelRobust(params.fallback_model, prev_px, curr_px,
                                      params.fallback_inlier_threshold_px, params.max_iterations,
                                      params.seed, &fallback_inliers_);
  if (!m || static_cast<int>(fallback_inliers_.size()) < params.fallback_min_inliers) return;
  std::string reason;
  if (CheckPlausible(*m, image, params, &reason) != HomographyStatus::kOk) return;
  double sum2 = 0;
  for (int i : fallback_inliers_) {
    const cv::Point2d d = ApplyHomography(*m, prev_px[static_cast<size_t>(i)]) -
                          cv::Point2d(curr_px[static_cast<size_t>(i)]);
    sum2 += d.x * d.x + d.y * d.y;
  }
  out->fallback = true;
  out->fallback_curr_from_prev = *m;
  out->fallback_inliers = static_cast<int>(fallback_inliers_.size());
  out->fallback_residual_px = std::sqrt(sum2 / out->fallback_inliers);
  out->reason += "; " + std::string(FallbackModelName(params.fallback_model)) +
                 " fallback on the smooth part of the frame";
}

int HomographyEstimator::CountInliers(const cv::Matx33d& h, const std::vector<cv::Point2f>& src,
                                      const std::vector<cv::Point2f>& dst, double thr2,
                                      double* score, std::vector<int>* inliers) const {
  int count = 0;
  double s = 0;
  if (inliers) inliers->clear();
  for (size_t i = 0; i < src.size(); ++i) {
    const double x = src[i].x, y = src[i].y;
    const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
    double e2 = thr2;
    if (w > 1e-12) {
      const double du = (h(0, 0) * x + h(0, 1) * y + h(0, 2)) / w - dst[i].x;
      const double dv = (h(1, 0) * x + h(1, 1) * y + h(1, 2)) / w - dst[i].y;
      e2 = std::min(thr2, du * du + dv * dv);
    }
    if (e2 < thr2) {
      ++count;
      if (inliers) inliers->push_back(static_cast<int>(i));
    }
    s += e2;
  }
  *score = s;
  return count;
}

void HomographyEstimator::Estimate(const std::vector<cv::Point2f>& prev_px,
                                   const std::vector<cv::Point2f>& curr_px, cv::Size image,
                                   const HomographyParams& params, HomographyResult* out) {
  *out = HomographyResult{};
  const int n = static_cast<int>(std::min(prev_px.size(), curr_px.size()));
  out->matches = n;
  out->inlier_mask.assign(static_cast<size_t>(n), 0);
  const int need = std::max(4, params.min_inliers);
  if (n < need) {
    out->status = HomographyStatus::kTooFewMatches;
    out->reason = std::to_string(n) + " matches < min_inliers " + std::to_string(need);
    TryFallback(prev_px, curr_px, image, params, out);
    return;
  }
  const double thr2 = params.inlier_threshold_px * params.inlier_threshold_px;
  std::mt19937 rng(static_cast<std::uint32_t>(params.seed));
  std::uniform_int_distribution<int> pick(0, n - 1);
  sample_.resize(4);
  double best_score = 0;
  int best_count = -1;
  cv::Matx33d best;
  long long max_iter = params.max_iterations;
  int iter = 0;
  for (; iter < max_iter; ++iter) {
    for (int k = 0; k < 4; ++k) {
      int idx;
      bool dup;
      do {
        idx = pick(rng);
        dup = false;
        for (int j = 0; j < k; ++j) dup = dup || sample_[static_cast<size_t>(j)] == idx;
      } while (dup);
      sample_[static_cast<size_t>(k)] = idx;
    }
    if (SampleDegenerate(prev_px, sample_) || SampleDegenerate(curr_px, sample_)) continue;
    const auto h = NormalizedDlt(prev_px, curr_px, sample_);
    if (!h) continue;
    double score = 0;
    const int count = CountInliers(*h, prev_px, curr_px, thr2, &score, nullptr);
    const bool better = params.method == RobustMethod::kMsac
                            ? (best_count < 0 || score < best_score)
                            : (count > best_count || (count == best_count && score < best_score));
    if (better) {
      best = *h;
      best_score = score;
      best_count = count;
      // Adaptive iteration count: enough samples for `confidence` of one all-inlier sample.
      const double w = static_cast<double>(count) / n;
      const double p_good = std::pow(w, 4.0);
      if (p_good >= 1.0 - 1e-12) {
        max_iter = std::min<long long>(max_iter, iter + 1);
      } else if (p_good > 1e-12) {
        const double k = std::log(1.0 - params.confidence) / std::log(1.0 - p_good);
        max_iter = std::min<long long>(params.max_iterations,
                                       static_cast<long long>(std::ceil(std::max(k, 1.0))));
      }
    }
  }
  out->iterations = iter;
  if (best_count < 4) {
    out->status = HomographyStatus::kDegenerate;
    out->reason = "no non-degenerate sample";
    return;
  }
  // Refit on all inliers (twice: the refit can admit or drop a few).
  CountInliers(best, prev_px, curr_px, thr2, &best_score, &best_inliers_);
  cv::Matx33d h = best;
  for (int pass = 0; pass < 2 && best_inliers_.size() >= 4; ++pass) {
    const auto refit = NormalizedDlt(prev_px, curr_px, best_inliers_);
    if (!refit) break;
    double score = 0;
    CountInliers(*refit, prev_px, curr_px, thr2, &score, &inliers_);
    if (inliers_.size() < best_inliers_.size() * 9 / 10) break;  // refit went astray
    h = *refit;
    best_inliers_.swap(inliers_);
  }
  // Final nonlinear refinement of the transfer error on the inliers (the DLT minimises an
  // algebraic error, which weights points unevenly), then the inlier set under the refined H.
  if (params.refine_iterations > 0 && best_inliers_.size() >= 8) {
    cv::Matx33d refined = h;
    if (RefineHomographyLm(prev_px, curr_px, best_inliers_, params.refine_iterations, &refined)) {
      double score = 0;
      CountInliers(refined, prev_px, curr_px, thr2, &score, &inliers_);
      if (inliers_.size() >= best_inliers_.size() * 9 / 10) {
        h = refined;
        best_inliers_.swap(inliers_);
      }
    }
  }
  out->curr_from_prev = h;
  out->inliers = static_cast<int>(best_inliers_.size());
  double sum2 = 0;
  for (int i : best_inliers_) {
    out->inlier_mask[static_cast<size_t>(i)] = 1;
    const cv::Point2d d = ApplyHomography(h, prev_px[static_cast<size_t>(i)]) -
                          cv::Point2d(curr_px[static_cast<size_t>(i)]);
    sum2 += d.x * d.x + d.y * d.y;
  }
  out->residual_px = out->inliers > 0 ? std::sqrt(sum2 / out->inliers) : 0;
  if (out->inliers < need) {
    out->status = HomographyStatus::kTooFewInliers;
    out->reason = std::to_string(out->inliers) + " inliers < min_inliers " + std::to_string(need);
    TryFallback(prev_px, curr_px, image, params, out);
    return;
  }
  if (params.max_corner_uncertainty_px > 0) {
    const double sd = CornerUncertaintyPx(prev_px, curr_px, best_inliers_, h, image);
    if (!(sd <= params.max_corner_uncertainty_px)) {
      out->status = HomographyStatus::kDegenerate;
      out->reason = "predicted corner error " + std::to_string(sd) +
                    " px > max_corner_uncertainty_px (inliers do not constrain the frame)";
      TryFallback(prev_px, curr_px, image, params, out);
      return;
    }
  }
  std::string reason;
  out->status = CheckPlausible(h, image, params, &reason);
  if (out->status != HomographyStatus::kOk) {
    out->reason = reason;
    return;
  }
  out->ok = true;
}

}  // namespace aw
