// The paper's hypothesis (§III.B): normalisation functions, eq. 7, one step of eq. 8 and the
// sigmoid. Formulas and shapes are documented on HypothesisParams.
#pragma once

#include <vector>

#include "core/params/track_params.hpp"

namespace aw {

// p_p: distance Δd between the object's previous and current centre (px) -> [min_probability, 1].
double NormalizeDistance(double delta_d_px, const HypothesisParams& p);
// p_Δa: relative area change ΔA / A(k-1) (ratio) -> [min_probability, 1].
double NormalizeAreaChange(double rel_area_change, const HypothesisParams& p);
// Eq. 7: p_con = w_Δa p_Δa + w_p p_p, floored at min_probability.
double ConnectionProbability(double p_area, double p_dist, const HypothesisParams& p);

struct HypothesisTerm {
  double p_con = 0;
  double p_obj = 0;
};
// Eq. 8: l_i = l_(i-1) + mean_j (log p_con_j + log p_obj_j) - 2 log p_ref, clamped to
// ±max_abs_log_likelihood. A first detection has no p_con: pass p_con = reference_probability
// so its term is log p_obj - log p_ref.
double UpdateLogLikelihood(double l_prev, const std::vector<HypothesisTerm>& terms,
                           const HypothesisParams& p);
// 1 / (1 + exp(-l / sigmoid_scale)).
double ApproachProbability(double l, const HypothesisParams& p);

}  // namespace aw
