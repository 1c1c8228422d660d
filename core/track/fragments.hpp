// Grouping of detections that are pieces of one object (beyond the paper). A small or thin
// target (a 2-3 px high wing) is often segmented into several connected components whose
// boxes jump from frame to frame; tracked one by one, the pieces are born as tracks of their
// own (and warn as "false" approaches), and the target's track sees a box that is the whole
// object in one frame and a piece of it in the next.
//
// The track rule (TrackParams::group_margin_rel; 0 = off): each live confirmed (or coasting)
// track's predicted box, grown on every side by group_margin_rel times its larger side, is the
// region its object can occupy in this frame. Detections lying entirely inside that region are
// one measurement of the track. Larger tracks claim first, so a track living on a piece inside a
// larger track's box loses its pieces to the larger one (Tracker then ends it: it is merged into
// the larger). A group is kept only when its union box is not more than max_area_ratio times the
// prediction's area (otherwise the pieces are not one object of the predicted size).
// A group's measurement: the union of the boxes, the summed pixel area, the area-weighted
// centroid and mean difference.
#pragma once

#include <vector>

#include "core/types/detection.hpp"

namespace aw {

struct FragmentGroup {
  Detection merged;         // the group's one measurement (current-frame pixels)
  std::vector<int> pieces;  // indices into the input detections, increasing
  int largest_piece = -1;   // the input index of the piece with the largest area
  int owner = -1;           // index into the predicted boxes of the claiming track; -1: none
};

// The union measurement of dets[pieces] (pieces not empty).
Detection MergeDetections(const std::vector<Detection>& dets, const std::vector<int>& pieces);

// Partitions dets into groups (every detection in exactly one group, singletons included),
// ordered by their smallest piece index. predicted_px: the predicted boxes (current-frame
// pixels) of the tracks that may claim pieces; margin_rel, max_area_ratio as TrackParams
// (ratios). With margin_rel 0 every detection is its own group.
std::vector<FragmentGroup> GroupFragments(const std::vector<Detection>& dets,
                                          const std::vector<cv::Rect2d>& predicted_px,
                                          double margin_rel, double max_area_ratio);

// predicted_px grown on every side by margin_rel times its larger side (at least 1 px).
cv::Rect2d GrowBox(const cv::Rect2d& predicted_px, double margin_rel);

}  // namespace aw
