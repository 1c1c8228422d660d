// A/B comparison of two whole-clip tracking runs (parameters A pinned, B current): which tracks
// and warnings B gains and loses against A, and per matched track how it changed.
//
// Matching: a track of A and a track of B match when their boxes overlap with IoU >= 0.5 in at
// least one frame; pairs are taken greedily by the number of such frames (most first, then by
// A id and B id), each track in one pair at most. A track of A with no partner is lost, one of
// B gained. A warning is a track's first warning frame (events.json); it is lost when a warned
// track of A is lost or its partner does not warn, gained the other way round.
#pragma once

#include <string>
#include <vector>

#include "core/eval/track_eval.hpp"
#include "core/io/mot_io.hpp"

namespace aw::ui {

struct TrackSpan {
  int id = 0;
  int first_frame = 0, last_frame = 0;  // 1-based, as in tracks.csv
  int rows = 0;                         // frames with a row in tracks.csv
  int warning_frame = 0;                // 1-based first warning; 0 = none
};

struct TrackMatch {
  TrackSpan a, b;
  int overlapping_frames = 0;  // frames where their boxes overlap with IoU >= 0.5
};

struct TrackDiff {
  std::vector<TrackMatch> matched;                        // by A id
  std::vector<TrackSpan> lost;                            // tracks of A without a partner, by id
  std::vector<TrackSpan> gained;                          // tracks of B without a partner, by id
  std::vector<TrackSpan> warnings_lost, warnings_gained;  // the warned track (of A, of B)
};

TrackDiff CompareTrackRuns(const std::vector<MotRow>& a_rows, const EventsFile& a_events,
                           const std::vector<MotRow>& b_rows, const EventsFile& b_events);

// Lines for people and tests: "lost A7 frames 12-80", "gained B3 ...", "warning lost A2 at
// frame 150", "matched A1 B1 frames 10-200 -> 12-200, warning 150 -> none".
std::string FormatTrackDiff(const TrackDiff& d);

}  // namespace aw::ui
