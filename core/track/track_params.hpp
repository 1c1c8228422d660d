// Parameters of the tracking stage (paper §III.A): the multiple-target information manager.
// The tracking work extends this file (association, lifecycle, hypothesis, Kalman, looming).
#pragma once

#include <string>
#include <vector>

#include "core/params/param_desc.hpp"

namespace aw {

struct TrackParams {
  // Assumption 2: a detection farther than this from the track's last position is not the
  // nearest labelled contour of that track (px).
  double max_match_distance_px = 40.0;
  // Assumption 3: the area must grow by at least this ratio per frame to count as approaching.
  double min_area_growth = 1.0;

  static constexpr const char* kStage = "track";
  static const std::vector<FieldDesc<TrackParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
