// Replaying the collision decision (core/warning/collision.hpp) over a recorded `aerowatch
// track --log` run: every track's boxes from track_log.csv, the frame times and homographies
// from frames.csv, and which tracks were shown in which frame from tracks.csv. The result is an
// events file in the form `track` writes (core/eval/track_eval.hpp), so today's decision
// (events.json of the same run) and the new one are scored by one rule (EvaluateEvents).
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/eval/track_eval.hpp"
#include "core/io/mot_io.hpp"
#include "core/warning/collision.hpp"

namespace aw {

// One row of track_log.csv (core/run/track_run.hpp, kTrackLogHeader), the columns used here.
struct TrackLogRow {
  int frame = 0;  // 1-based
  int id = 0;
  bool detected = false;   // the box is that frame's detection (else the Kalman box)
  cv::Rect2d box_px;       // in that frame's pixels
  double probability = 0;  // the paper's approach probability (sigmoid of eq. 8)
  bool warning = false;    // today's decision held in this frame
};
// Rows in file order. Throws aw::Error(kInputError) naming the file (and line) when it is
// missing, lacks a needed column, or has a malformed row.
std::vector<TrackLogRow> ReadTrackLog(const std::string& path);

// One frame of frames.csv: time and the estimated curr_from_prev (identity when the homography
// was not usable, homography_ok = 0).
struct ReplayFrame {
  int frame = 0;  // 1-based
  double time_s = 0;
  cv::Matx33d curr_from_prev = cv::Matx33d::eye();
};
// Throws aw::Error(kInputError) naming the file when a needed column (frame, time_s,
// homography_ok, h00..h22) is missing.
std::vector<ReplayFrame> ReadReplayFrames(const std::string& path);

// The estimate and decision of one track in one frame.
struct CollisionLogRow {
  int frame = 0;  // 1-based
  int id = 0;
  bool shown = false;
  CollisionEstimate estimate;
  double p_warn = 0;  // p_collision weighed with the aircraft evidence (CollisionWarns)
  bool warns = false;
};

struct CollisionReplay {
  EventsFile events;                  // one entry per track at its first warning while shown
  std::vector<CollisionLogRow> rows;  // per track_log row, in its order
};

// Per track a CollisionFilter from its first row: each frame predicts to that frame's time and,
// when the row's box is a detection, updates with it (the camera rotation accumulated from
// every frame's curr_from_prev). A track warns in a frame where it is shown (a tracks.csv row,
// `shown` holds (frame, id)) and CollisionWarns holds with that row's paper probability.
CollisionReplay ReplayCollisionDecision(const std::vector<ReplayFrame>& frames,
                                        const std::vector<TrackLogRow>& log,
                                        const std::set<std::pair<int, int>>& shown,
                                        const CollisionParams& params, cv::Size frame_px,
                                        double fps);

// CollisionReplay::rows as CSV (frame,id,shown,measurements,ttc_s,ttc_sigma_s,miss_sizes,
// miss_sigma_sizes,range_sizes,p_collision,p_warn,warns; NaN empty).
std::string FormatCollisionLog(const std::vector<CollisionLogRow>& rows);

}  // namespace aw
