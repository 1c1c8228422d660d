// The ground truth beside a clip, frame by frame, for the views (GUI, report): gt.csv's boxes
// and, on synthetic clips (gt_frames.csv, core/synth/synth_clip.hpp), how far each object
// stands out from what it hides and how much of it is seen against textured ground.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "core/io/mot_io.hpp"

namespace aw {

struct TruthObject {
  MotRow box;  // gt.csv row (frame 1-based, MOT box in px)
  // gt_frames.csv contrast_gl_<id> (grey levels) and ground_share_<id> (0..1); NaN when the
  // clip has no such column or the cell is empty.
  double contrast_gl = std::numeric_limits<double>::quiet_NaN();
  double ground_share = std::numeric_limits<double>::quiet_NaN();
};

// Index k holds 0-based frame k's objects (every gt.csv row of frame k + 1, in file order, its
// consider flag in box.conf); the size is the last frame gt.csv names. Empty when dir has no
// gt.csv. Throws aw::Error (kInputError) naming the file when gt.csv or gt_frames.csv is unreadable
// or malformed.
std::vector<std::vector<TruthObject>> LoadClipTruth(const std::string& dir);

}  // namespace aw
