// Files written by `aerowatch detect` and read by `aerowatch eval-detect`.
//
// DIR/frames.csv, one row per frame with a header (frame is 1-based):
//   frame,time_s,features,new_features,discarded_features,inliers,homography_ok,
//   homography_status,reprojection_error_px,detections,threshold,decode_error,
//   h00,h01,h02,h10,h11,h12,h20,h21,h22,            (estimated curr_from_prev, row-major)
//   pyramid_ms,flow_ms,features_ms,homography_ms,warp_ms,difference_ms,threshold_ms,
//   morphology_ms,blobs_ms,total_ms,raw_detections,homography_fallback,flow_predicted,
//   flow_guided,flow_retried
//   (detections = the detection stage's detections; raw_detections = the same count, a column of
//   its own in the file's column order; homography_fallback = 1 on a frame without a usable
//   homography (homography_ok = 0) whose detection ran on its low-texture part with the lower-DOF
//   fallback model, homography.fallback_model; flow_*: the guided flow, features.lk_guide_features:
//   1 when the guides' homography predicted the other features, how many were searched from that
//   prediction, and how many of those were searched again over the whole pyramid because they were
//   lost or failed the forward-backward check)
// DIR/detections.csv, one row per detection with a header:
//   frame,x,y,w,h,area,mean_diff        (bbox top-left and size in current-frame pixels)
// DIR/weak_detections.csv, the same columns, one row per weak candidate
//   (DetectionFrame::weak_detections; header only when detect.weak_seed_ratio is off)
// DIR/tbd_detections.csv, the same columns, one row per candidate of the track-before-detect
//   channel (TbdFrame::detections); only when the channel ran (tbd.enabled), so that its absence
//   says the folder cannot replay a run with the channel on
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/io/csv.hpp"  // CsvTable, ParseCsvTable (readers here and in eval, track)
#include "core/types/frame_result.hpp"

namespace aw {

// The small, per-frame summary kept for a whole clip (the images are not).
struct FrameRow {
  int frame_index = 0;  // 0-based
  double time_s = 0;
  int features = 0, new_features = 0, discarded_features = 0, inliers = 0;
  bool homography_ok = false;
  bool homography_fallback = false;  // !homography_ok, detection ran with the fallback model
  HomographyStatus status = HomographyStatus::kNotComputed;
  double residual_px = 0;
  int detections = 0;  // of the detection stage (reported, tracked)
  double threshold = 0;
  bool decode_error = false;
  bool flow_predicted = false;  // FlowStats::predicted
  int flow_guided = 0;          // FlowStats::guided (count)
  int flow_retried = 0;         // FlowStats::retried (count)
  cv::Matx33d curr_from_prev = cv::Matx33d::eye();
  StageTimings timings;
};
FrameRow SummarizeFrame(const FrameResult& r);

struct DetectionRow {
  int frame_index = 0;  // 0-based
  Detection det;
};
// The weak candidates' and the track-before-detect candidates' file names inside a detect folder.
extern const char* const kWeakDetectionsCsv;
extern const char* const kTbdDetectionsCsv;

// The frames.csv header (no newline) and one frame's line (no newline).
extern const char* const kFramesCsvHeader;
std::string FormatFrameRow(const FrameRow& r);
// One frame's detections.csv lines (each with its newline; "" when none).
std::string FormatDetectionRows(int frame_index, const std::vector<Detection>& detections);

std::string FormatFramesCsv(const std::vector<FrameRow>& rows);
std::string FormatDetectionsCsv(const std::vector<DetectionRow>& rows);

class AtomicFileWriter;

// Streams a `detect` output folder: frames.csv, detections.csv, weak_detections.csv and, with
// `with_tbd`, tbd_detections.csv grow frame by frame under temporary names (AtomicFileWriter);
// Commit() writes run.json (with the frame count) and renames them all into place. Destroyed
// without Commit() (a write error, an abort), it leaves no temporary file and the previous files
// untouched. Holds no per-frame data: the files' bytes go out through a fixed buffer each. Throws
// aw::Error(kOutputError) naming the file.
class DetectRunWriter {
 public:
  DetectRunWriter(const std::string& dir, const std::string& video, cv::Size size, double fps,
                  bool with_tbd = false);
  ~DetectRunWriter();
  // One frame's row, its detections, its weak candidates and its track-before-detect candidates
  // (kept only `with_tbd`), in frame order.
  void Add(const FrameRow& row, const std::vector<Detection>& detections,
           const std::vector<Detection>& weak = {}, const std::vector<Detection>& tbd = {});
  void Commit();

  long long frames() const { return frames_; }
  long long detections() const { return detections_; }
  long long homography_ok() const { return homography_ok_; }
  // False once a file failed to write (then Commit() is impossible; the error said why).
  bool writable() const;

 private:
  std::string dir_, video_;
  cv::Size size_;
  double fps_ = 0;
  std::unique_ptr<AtomicFileWriter> frames_csv_, detections_csv_, weak_csv_;
  std::unique_ptr<AtomicFileWriter> tbd_csv_;  // null without with_tbd
  long long frames_ = 0, detections_ = 0, homography_ok_ = 0;
};

// Writes a `detect` output folder: DIR/run.json (video, width, height, fps, frames),
// DIR/frames.csv, DIR/detections.csv, DIR/weak_detections.csv and, when `tbd` is given,
// DIR/tbd_detections.csv (each to a temporary name, then renamed).
void WriteDetectRun(const std::string& dir, const std::string& video, cv::Size size, double fps,
                    const std::vector<FrameRow>& frames,
                    const std::vector<DetectionRow>& detections,
                    const std::vector<DetectionRow>& weak = {},
                    const std::vector<DetectionRow>* tbd = nullptr);

// The frame size (px) in a run.json that WriteDetectRun or DetectRunWriter wrote: empty when it
// names no width or height; throws aw::Error(kInputError) naming the file when it is missing,
// is not JSON, or gives a size that is not a positive integer.
cv::Size ReadRunJsonFrameSize(const std::string& path);

// Readers (throw aw::Error(kInputError) naming the file and line). Columns are found by
// header name; unknown extra columns are ignored. Files go through ReadInputFile (regular
// files up to kTableFileMaxBytes). frames.csv: frame numbers integers 1..1e8, strictly
// ascending; time_s (when present) finite, >= 0 and strictly increasing; counts integers.
// detections.csv: frame numbers 1..1e8, finite boxes of size >= 0.
std::vector<FrameRow> ReadFramesCsv(const std::string& path);
std::vector<DetectionRow> ReadDetectionsCsv(const std::string& path);

// Writes PNGs of one frame's stages into `dir` (prefix frame_NNNNNN_, 1-based): the frame
// with features (green = new, red = discarded, cyan = kept with flow lines), the warped
// difference as a heat map, the raw and final masks, and the detections.
void DumpFrameStages(const FrameResult& r, const std::string& dir);

}  // namespace aw
