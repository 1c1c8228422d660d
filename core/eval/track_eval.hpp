// Evaluation of tracker output against ground truth:
// - track level (CLEAR-MOT MOTA and ID switches, IDF1) with the extended IoU of the Airborne
//   Object Tracking challenge: boxes under 100 px^2 are grown about their centre to 100 px^2,
//   a match needs IoU >= 0.2;
// - event level (warnings against the synthetic ground truth's approaching objects);
// - real clips without approach labels: recall by a track box, false boxes, ids per object.
// Frames are 1-based in every row here (as in the files).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/io/mot_io.hpp"

namespace aw {

inline constexpr double kMinBoxAreaPx2 = 100.0;
inline constexpr double kMatchIoU = 0.2;
// EvaluateEvents: share of a warned track's box inside a gt box that makes it a piece of that
// object (ratio).
inline constexpr double kPieceInsideFraction = 0.9;

// IoU of a and b after growing each box with area < min_area_px2 about its centre (same
// aspect ratio; a degenerate box becomes a square) to exactly min_area_px2.
double ExtendedIoU(const cv::Rect2d& a, const cv::Rect2d& b, double min_area_px2 = kMinBoxAreaPx2);

struct MotMetrics {
  long long gt_boxes = 0;     // considered ground-truth boxes
  long long track_boxes = 0;  // tracker boxes
  long long matches = 0;      // true positives
  long long false_positives = 0;
  long long misses = 0;
  long long id_switches = 0;
  double mota = 0;  // 1 - (misses + false_positives + id_switches) / gt_boxes
  long long idtp = 0, idfp = 0, idfn = 0;
  double idf1 = 0;  // 2 IDTP / (gt_boxes + track_boxes)
};

// Ground-truth rows with consider == 0 are ignored, and tracker boxes matching them are not
// false positives. Per frame the matching is the CLEAR-MOT one: a Hungarian assignment
// maximising IoU (>= iou_threshold) with a preference for each ground-truth object's previous
// track id; an ID switch is a ground-truth object matched to a different track id than at its
// last match. IDF1 uses one global one-to-one assignment of gt ids to track ids maximising
// the number of frames where the pair matches.
MotMetrics EvaluateMot(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                       double iou_threshold = kMatchIoU);

// gt_objects.json (synthetic clips).
struct GtObject {
  int id = 0;
  int cls = 0;
  bool approaching = false;
  double closest_time_s = 0;  // time of closest approach (s from the clip start)
  double closest_range_m = 0;
};
std::vector<GtObject> ReadGtObjects(const std::string& path);

// gt_frames.csv: per frame (1-based) time, true curr_from_prev, and per object range_m_<id>,
// tca_s_<id> (time to closest approach, s).
struct GtFrames {
  std::vector<int> frame;
  std::vector<double> time_s;
  std::map<int, std::vector<double>> range_m;  // per object id, per row
  std::map<int, std::vector<double>> tca_s;
};
GtFrames ReadGtFrames(const std::string& path);

// One entry of events.json (frame 1-based; ttc_s NaN = null).
struct WarningEvent {
  int track_id = 0;
  int frame = 0;
  double time_s = 0;
  double probability = 0;
  cv::Rect2d box_px;
  double ttc_s = 0;
};
struct EventsFile {
  std::string video;
  double fps = 0;
  int frames = 0;
  std::vector<WarningEvent> warnings;
};
std::string FormatEventsJson(const EventsFile& e);
EventsFile ReadEventsJson(const std::string& path);

struct ObjectEventResult {
  int gt_id = 0;
  int cls = 0;
  bool approaching = false;
  bool warned = false;
  int first_warning_frame = 0;              // 1-based; 0 when not warned
  double time_to_closest_at_warning_s = 0;  // closest_time_s - warning time (NaN if not warned)
  double range_at_warning_m = 0;            // NaN if not warned or unknown
};
struct EventMetrics {
  std::vector<ObjectEventResult> objects;  // every gt object
  int approaching = 0;
  int approaching_warned = 0;
  int false_warnings = 0;  // warned tracks not on an approaching object
  double duration_min = 0;
  double false_warnings_per_min = 0;
};
// A warning belongs to the gt object its track is on in the most frames of tracks.csv: in a
// frame the track is on the gt box it overlaps best (extended IoU >= 0.2) or, failing that, on
// the smallest gt box that holds at least kPieceInsideFraction of the track box's area (a
// track on a piece of a large object, e.g. one wing of a near aircraft, warns of that
// object). A warning whose track is on no approaching object is false.
EventMetrics EvaluateEvents(const std::vector<GtObject>& objects, const GtFrames& frames,
                            const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                            const EventsFile& events);

// Real clips (no approach labels): per frame with a considered gt box, whether a track box
// matches it; track boxes matching no gt box; distinct track ids matched per gt object.
struct RealClipMetrics {
  long long gt_frames = 0;
  long long recalled = 0;
  double recall = 0;
  long long frames = 0;  // frames in the clip (for the per-frame rate)
  long long false_boxes = 0;
  double false_boxes_per_frame = 0;
  double ids_per_object = 0;  // mean over gt objects with at least one match
  // Warnings (events.json) whose track is on a gt object (EvaluateEvents' rule: the object it
  // is on in the most frames, whole or as a piece) and those on none: clutter, a false warning
  // whatever the objects do (CountWarningsOnObjects).
  int warnings_on_objects = 0;
  int warnings_on_clutter = 0;
  // Per events.json warning, in file order: the gt id its track is on by that rule, -1 on none.
  std::vector<int> warning_gt_ids;
};
RealClipMetrics EvaluateRealClip(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                                 long long frames, double iou_threshold = kMatchIoU);
// Fills m->warnings_on_objects, m->warnings_on_clutter and m->warning_gt_ids.
void CountWarningsOnObjects(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                            const EventsFile& events, RealClipMetrics* m);

}  // namespace aw

namespace aw {

// Everything `aerowatch eval` reports for one run against one ground-truth folder.
struct RunEvaluation {
  MotMetrics mot;
  RealClipMetrics real;
  bool has_events = false;  // gt_objects.json present (synthetic clip)
  EventMetrics events;
};
// gt_dir: gt.csv, optional gt_objects.json and gt_frames.csv. run_dir: tracks.csv,
// events.json and frames.csv as `aerowatch track` writes them. Throws aw::Error naming the file.
RunEvaluation EvaluateRunDirs(const std::string& gt_dir, const std::string& run_dir);
// The same numbers as JSON text (NaN as null).
std::string RunEvaluationJson(const RunEvaluation& e);

}  // namespace aw
