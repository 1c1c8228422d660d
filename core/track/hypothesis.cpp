#include "core/track/hypothesis.hpp"

#include <algorithm>
#include <cmath>

namespace aw {

double NormalizeDistance(double d, const HypothesisParams& p) {
  const double x = std::max(d, 0.0) / p.distance_scale_px;
  double v = 0;
  switch (p.distance_shape) {
    case DistanceShape::kGaussian:
      v = std::exp(-0.5 * x * x);
      break;
    case DistanceShape::kExponential:
      v = std::exp(-x);
      break;
    case DistanceShape::kLinear:
      v = std::max(0.0, 1.0 - x);
      break;
  }
  return std::clamp(v, p.min_probability, 1.0);
}

double NormalizeAreaChange(double r, const HypothesisParams& p) {
  double v = 0;
  switch (p.area_shape) {
    case AreaShape::kLogistic:
      v = 1.0 / (1.0 + std::exp(-(r - p.area_mid) / p.area_scale));
      break;
    case AreaShape::kLinear:
      v = 0.5 + (r - p.area_mid) / (2.0 * p.area_scale);
      break;
  }
  return std::clamp(v, p.min_probability, 1.0);
}

double ConnectionProbability(double p_area, double p_dist, const HypothesisParams& p) {
  return std::clamp(p.w_area * p_area + p.w_dist * p_dist, p.min_probability, 1.0);
}

double UpdateLogLikelihood(double l_prev, const std::vector<HypothesisTerm>& terms,
                           const HypothesisParams& p) {
  if (terms.empty()) return l_prev;
  double sum = 0;
  const double log_ref = std::log(p.reference_probability);
  for (const HypothesisTerm& t : terms) {
    sum += std::log(std::max(t.p_con, p.min_probability)) +
           std::log(std::max(t.p_obj, p.min_probability)) - 2.0 * log_ref;
  }
  const double l = l_prev + sum / static_cast<double>(terms.size());
  return std::clamp(l, -p.max_abs_log_likelihood, p.max_abs_log_likelihood);
}

double ApproachProbability(double l, const HypothesisParams& p) {
  return 1.0 / (1.0 + std::exp(-l / p.sigmoid_scale));
}

}  // namespace aw
