#include "core/warning/collision.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace aw {

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr double kPi = 3.14159265358979323846;
// Half-width of the integration windows (standard deviations).
constexpr double kWindowSigmas = 8.0;
// Simpson intervals of each integral (even).
constexpr int kSimpsonIntervals = 40;
// |τ| is bounded by this so a velocity near zero gives a finite sigma point (s).
constexpr double kMaxAbsTtcS = 1e4;

Mat3 ToEigen(const cv::Matx33d& m) {
  Mat3 e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  return e;
}

double NormalCdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

double NormalPdf(double x, double mean, double sigma) {
  const double z = (x - mean) / sigma;
  return std::exp(-0.5 * z * z) / (sigma * std::sqrt(2.0 * kPi));
}

// Simpson's rule of f over [a, b] with kSimpsonIntervals intervals.
template <class F>
double Simpson(const F& f, double a, double b) {
  if (!(b > a)) return 0.0;
  const double h = (b - a) / kSimpsonIntervals;
  double sum = f(a) + f(b);
  for (int i = 1; i < kSimpsonIntervals; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3.0;
}

// P(x² + y² <= r²) for (x, y) ~ N(mean, cov), cov 2x2 positive semi-definite.
double DiscProbability(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, double r) {
  if (r <= 0) return 0.0;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(1e-18);
  const Eigen::Vector2d mu = es.eigenvectors().transpose() * mean;
  // Axis 1: the larger std; the integral runs along it, the other axis is done in closed form.
  const int i1 = ev(1) >= ev(0) ? 1 : 0, i2 = 1 - i1;
  const double s1 = std::sqrt(ev(i1)), s2 = std::sqrt(ev(i2));
  const double a = mu(i1), b = mu(i2);
  const double lo = std::max(-r, a - kWindowSigmas * s1), hi = std::min(r, a + kWindowSigmas * s1);
  if (!(hi > lo)) return 0.0;
  // x = r sin(t): smooth integrand at the disc's ends.
  const double t_lo = std::asin(std::clamp(lo / r, -1.0, 1.0));
  const double t_hi = std::asin(std::clamp(hi / r, -1.0, 1.0));
  const auto f = [&](double t) {
    const double x = r * std::sin(t), half = r * std::cos(t);
    return NormalPdf(x, a, s1) * (NormalCdf((half - b) / s2) - NormalCdf((-half - b) / s2)) *
           half;  // dx = r cos(t) dt
  };
  return std::clamp(Simpson(f, t_lo, t_hi), 0.0, 1.0);
}

// (τ, m1, m2) of state x: τ = -p.v / |v|², m = p + v τ along e1, e2.
Vec3 ClosestApproach(const Vec6& x, const Vec3& e1, const Vec3& e2) {
  const Vec3 p = x.head<3>(), v = x.tail<3>();
  const double vv = v.squaredNorm();
  double tau = vv > 0 ? -p.dot(v) / vv : kMaxAbsTtcS;
  if (!std::isfinite(tau)) tau = kMaxAbsTtcS;
  tau = std::clamp(tau, -kMaxAbsTtcS, kMaxAbsTtcS);
  const Vec3 m = p + v * tau;
  return Vec3(tau, m.dot(e1), m.dot(e2));
}

}  // namespace

ClippedSides FindClippedSides(const cv::Rect2d& b, cv::Size frame, double margin,
                              const cv::Matx33d& curr_from_prev) {
  ClippedSides c;
  if (frame.width <= 0 || frame.height <= 0) return c;
  const double w = frame.width, h = frame.height;
  c.left = b.x <= margin;
  c.top = b.y <= margin;
  c.right = b.x + b.width >= w - margin;
  c.bottom = b.y + b.height >= h - margin;
  const cv::Matx33d inv = curr_from_prev.inv();
  bool finite = true;
  for (double v : inv.val) finite = finite && std::isfinite(v);
  if (!finite) return c;
  const auto prev = [&](double x, double y) {
    const cv::Vec3d q = inv * cv::Vec3d(x, y, 1.0);
    return std::abs(q[2]) > 1e-12 ? cv::Point2d(q[0] / q[2], q[1] / q[2]) : cv::Point2d(-1e9, -1e9);
  };
  const cv::Point2d tl = prev(b.x, b.y), tr = prev(b.x + b.width, b.y);
  const cv::Point2d bl = prev(b.x, b.y + b.height), br = prev(b.x + b.width, b.y + b.height);
  c.left = c.left || std::min(tl.x, bl.x) <= margin;
  c.right = c.right || std::max(tr.x, br.x) >= w - margin;
  c.top = c.top || std::min(tl.y, tr.y) <= margin;
  c.bottom = c.bottom || std::max(bl.y, br.y) >= h - margin;
  return c;
}

double CollisionProbability(const Vec3& mean, const Mat3& cov, double horizon_s,
                            double miss_bound) {
  if (!mean.allFinite() || !cov.allFinite() || horizon_s <= 0) return 0.0;
  const double var_t = std::max(cov(0, 0), 1e-18);
  const double st = std::sqrt(var_t);
  const Eigen::Vector2d c_mt = cov.block<2, 1>(1, 0);
  const Eigen::Matrix2d cond_cov = cov.block<2, 2>(1, 1) - c_mt * c_mt.transpose() / var_t;
  const Eigen::Vector2d mean_m = mean.tail<2>();
  const double lo = std::max(0.0, mean(0) - kWindowSigmas * st);
  const double hi = std::min(horizon_s, mean(0) + kWindowSigmas * st);
  const auto f = [&](double tau) {
    const Eigen::Vector2d mu = mean_m + c_mt * ((tau - mean(0)) / var_t);
    return NormalPdf(tau, mean(0), st) * DiscProbability(mu, cond_cov, miss_bound);
  };
  return std::clamp(Simpson(f, lo, hi), 0.0, 1.0);
}

CollisionFilter::CollisionFilter(const CollisionParams& params, const cv::Matx33d& k,
                                 cv::Size frame_px)
    : p_(params), f_px_(k(0, 0)), cx_px_(k(0, 2)), cy_px_(k(1, 2)), frame_px_(frame_px) {}

void CollisionFilter::Reset() {
  started_ = false;
  measurements_ = 0;
  log_aspect_sum_ = 0;
  aspect_count_ = 0;
  nis_sum_ = 0;
  nis_count_ = 0;
  gated_in_row_ = 0;
  noise_scale_ = 1.0;
  x_.setZero();
  cov_.setIdentity();
}

void CollisionFilter::Predict(double dt) {
  if (!started_ || !(dt > 0)) return;
  last_dt_s_ = dt;
  Mat6 f = Mat6::Identity();
  f.block<3, 3>(0, 3) = Mat3::Identity() * dt;
  const double q = p_.accel_sizes_s2 * p_.accel_sizes_s2;
  Mat6 qm = Mat6::Zero();
  qm.block<3, 3>(0, 0) = Mat3::Identity() * (q * dt * dt * dt * dt / 4.0);
  qm.block<3, 3>(0, 3) = Mat3::Identity() * (q * dt * dt * dt / 2.0);
  qm.block<3, 3>(3, 0) = Mat3::Identity() * (q * dt * dt * dt / 2.0);
  qm.block<3, 3>(3, 3) = Mat3::Identity() * (q * dt * dt);
  x_ = f * x_;
  cov_ = f * cov_ * f.transpose() + qm;
}

bool CollisionFilter::Update(const cv::Rect2d& box, const cv::Matx33d& ref_from_cam,
                             const cv::Matx33d& curr_from_prev) {
  if (!(box.width > 0) || !(box.height > 0)) return false;
  const ClippedSides c = FindClippedSides(box, frame_px_, p_.edge_margin_px, curr_from_prev);
  const bool w_clip = c.left || c.right, h_clip = c.top || c.bottom;
  if ((c.left && c.right) || (c.top && c.bottom) || (w_clip && h_clip)) return false;
  if ((w_clip || h_clip) && aspect_count_ == 0) return false;
  double s = 0, xc = box.x + 0.5 * box.width, yc = box.y + 0.5 * box.height;
  double extra_x = 0, extra_y = 0, extra_s = 0;  // stds added by the inference (px)
  // An unclipped box's log aspect against the track's mean so far (NaN: none to compare).
  double aspect_dev = std::numeric_limits<double>::quiet_NaN();
  const int aspect_n = aspect_count_;
  const bool unclipped = !w_clip && !h_clip;
  const double log_aspect = unclipped ? std::log(box.height / box.width) : 0.0;
  if (unclipped) {
    s = std::sqrt(box.width * box.height);
    if (aspect_count_ > 0) aspect_dev = log_aspect - log_aspect_sum_ / aspect_count_;
  } else {
    const double aspect = std::exp(log_aspect_sum_ / aspect_count_);  // h / w
    if (w_clip) {
      const double w_true = box.height / aspect;
      s = box.height / std::sqrt(aspect);
      xc = c.left ? box.x + box.width - 0.5 * w_true : box.x + 0.5 * w_true;
      extra_x = 0.5 * p_.clipped_rel_size * w_true;
    } else {
      const double h_true = box.width * aspect;
      s = box.width * std::sqrt(aspect);
      yc = c.top ? box.y + box.height - 0.5 * h_true : box.y + 0.5 * h_true;
      extra_y = 0.5 * p_.clipped_rel_size * h_true;
    }
    extra_s = p_.clipped_rel_size * s;
  }
  const Mat3 rot = ToEigen(ref_from_cam);
  const double f = f_px_, dx = xc - cx_px_, dy = yc - cy_px_;
  const Vec3 z_cam(dx / s, dy / s, f / s);
  // The noise is evaluated at the predicted size where there is one, so a box that happens to
  // come out small (far) is not given less weight than one that comes out large.
  double se = s;
  if (started_) {
    const Vec3 pc = rot.transpose() * x_.head<3>();
    if (pc(2) > 1e-6) se = f / pc(2);
  }
  const double sig_c = std::max(p_.meas_pos_px, p_.meas_rel_size * se);
  const double sig_s = std::hypot(std::max(p_.meas_size_px, p_.meas_rel_size * se), extra_s);
  const Vec3 sig(std::hypot(sig_c, extra_x), std::hypot(sig_c, extra_y), sig_s);
  Mat3 j;
  j << 1.0 / se, 0, -dx / (se * se), 0, 1.0 / se, -dy / (se * se), 0, 0, -f / (se * se);
  const Mat3 r_cam = j * sig.cwiseAbs2().asDiagonal() * j.transpose();
  const Mat3 r = rot * r_cam * rot.transpose();
  const Vec3 z = rot * z_cam;
  if (!z.allFinite() || !r.allFinite()) return false;
  // The box's shape joins the track's mean aspect once the box is fused.
  const auto take_aspect = [&] {
    if (!unclipped) return;
    log_aspect_sum_ += log_aspect;
    ++aspect_count_;
  };
  if (!started_) {
    take_aspect();
    x_.head<3>() = z;
    x_.tail<3>().setZero();
    cov_.setZero();
    cov_.block<3, 3>(0, 0) = r;
    cov_.block<3, 3>(3, 3) = Mat3::Identity() * (p_.init_speed_sizes_s * p_.init_speed_sizes_s);
    started_ = true;
    measurements_ = 1;
    return true;
  }
  // Noise scale from this box's NIS: the position innovation (3 dof) and, for an unclipped box,
  // its log aspect against the track's mean (1 dof; std 2 x the size's relative std per box,
  // widths and heights jittering independently). A box whose shape changes (an object entering
  // the frame, a blob that fragments) is as inconsistent as one that jumps.
  const Vec3 innov = z - x_.head<3>();
  double nis = innov.dot((cov_.block<3, 3>(0, 0) + r).inverse() * innov);
  double aspect_nis = 0;
  double dof = 3.0;
  if (std::isfinite(aspect_dev)) {
    const double rel = sig_s / se;
    aspect_nis = aspect_dev * aspect_dev / (4.0 * rel * rel * (1.0 + 1.0 / aspect_n));
    nis += aspect_nis;
    dof += 1.0;
  }
  if (std::isfinite(nis)) {
    nis_sum_ += nis / dof;
    ++nis_count_;
  }
  const double scale =
      std::max(1.0, (p_.noise_prior_boxes + nis_sum_) / (p_.noise_prior_boxes + nis_count_));
  if (scale > noise_scale_) cov_ *= scale / noise_scale_;
  noise_scale_ = scale;
  // Gate: a box far outside the prediction under the noise scale it has just updated (a blob
  // that covers part of the target on this frame, another object) is left out, up to
  // max_gated_in_row boxes in a row; the next one is fused whatever its innovation, so a track
  // whose boxes really changed is followed.
  const Mat3 rs = r * noise_scale_;
  const Mat3 s_inn_inv = (cov_.block<3, 3>(0, 0) + rs).inverse();
  if (gated_in_row_ < p_.max_gated_in_row) {
    const double gate_nis = innov.dot(s_inn_inv * innov) + aspect_nis / noise_scale_;
    if (!(gate_nis / dof <= p_.gate_nis_per_dof)) {
      ++gated_in_row_;
      return false;
    }
  }
  gated_in_row_ = 0;
  take_aspect();
  const Eigen::Matrix<double, 6, 3> gain = cov_.block<6, 3>(0, 0) * s_inn_inv;
  x_ += gain * innov;
  Eigen::Matrix<double, 6, 6> ikh = Mat6::Identity();
  ikh.block<6, 3>(0, 0) -= gain;
  cov_ = ikh * cov_ * ikh.transpose() + gain * rs * gain.transpose();
  cov_ = 0.5 * (cov_ + cov_.transpose());
  ++measurements_;
  return true;
}

CollisionEstimate CollisionFilter::Estimate() const {
  CollisionEstimate e;
  e.measurements = measurements_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.ttc_s = e.ttc_sigma_s = e.miss_sizes = e.miss_sigma_sizes = e.range_sizes = nan;
  if (!started_) return e;
  e.range_sizes = x_.head<3>().norm();
  // Axes perpendicular to the mean relative velocity (or to the line of sight when it is 0).
  Vec3 dir = x_.tail<3>();
  if (dir.norm() < 1e-9) dir = x_.head<3>();
  if (dir.norm() < 1e-9) dir = Vec3::UnitZ();
  dir.normalize();
  Eigen::Index k_min = 0;
  dir.cwiseAbs().minCoeff(&k_min);
  const Vec3 e1 = dir.cross(Vec3::Unit(k_min)).normalized();
  const Vec3 e2 = dir.cross(e1);
  // Unscented transform, symmetric set: x ± sqrt(6) L e_i, weights 1/12.
  Eigen::LLT<Mat6> llt(cov_ + Mat6::Identity() * 1e-12);
  if (llt.info() != Eigen::Success) return e;
  const Mat6 l = Mat6(llt.matrixL()) * std::sqrt(6.0);
  Eigen::Matrix<double, 3, 12> pts;
  for (int i = 0; i < 6; ++i) {
    pts.col(2 * i) = ClosestApproach(x_ + l.col(i), e1, e2);
    pts.col(2 * i + 1) = ClosestApproach(x_ - l.col(i), e1, e2);
  }
  const Vec3 mean = pts.rowwise().mean();
  const Eigen::Matrix<double, 3, 12> d = pts.colwise() - mean;
  const Mat3 cov = d * d.transpose() / 12.0;
  e.ttc_s = mean(0);
  e.ttc_sigma_s = std::sqrt(cov(0, 0));
  const Eigen::Vector2d m = mean.tail<2>();
  const Eigen::Matrix2d cm = cov.block<2, 2>(1, 1);
  e.miss_sizes = m.norm();
  e.miss_sigma_sizes =
      e.miss_sizes > 1e-9 ? std::sqrt(m.dot(cm * m)) / e.miss_sizes : std::sqrt(0.5 * cm.trace());
  const int still_needed = p_.min_measurements - measurements_;
  e.ok = still_needed <= 0 || (measurements_ >= p_.min_measurements_imminent && last_dt_s_ > 0 &&
                               e.ttc_s + 2 * e.ttc_sigma_s < still_needed * last_dt_s_);
  e.p_collision = CollisionProbability(mean, cov, p_.alert_horizon_s, p_.max_miss_sizes);
  return e;
}

bool CollisionWarns(const CollisionEstimate& e, double paper_probability,
                    const CollisionParams& params, double* p_warn) {
  const auto logit = [](double p) {
    const double q = std::clamp(p, 1e-9, 1.0 - 1e-9);
    return std::log(q / (1.0 - q));
  };
  const double paper = std::isfinite(paper_probability) ? paper_probability : 0.5;
  const double l = logit(e.p_collision) + params.aircraft_weight * logit(paper);
  const double pw = 1.0 / (1.0 + std::exp(-l));
  if (p_warn) *p_warn = pw;
  return e.ok && pw >= params.p_star;
}

}  // namespace aw
