// Encodes frames into a video file (libavformat/libavcodec directly), used by the synthetic
// scene renderer and by tests that need clips with known content.
//
// Colour: frames are stored full range (JPEG levels, BT.601 matrix), so a gray frame written to
// any stream reads back as the same luma values, and the luma of a BGR frame is
// 0.299 R + 0.587 G + 0.114 B as in cv::cvtColor.
//
// Codecs and pixel formats:
//   libx264  yuv420p (yuv444p when width or height is odd, which 4:2:0 cannot hold),
//            yuv420p10le with bit_depth 10, gray / gray10le with `gray`.
//   mjpeg    yuvj420p only (8-bit; with `gray` the chroma is neutral). Quality: qscale =
//            clamp(crf / 4, 2, 31).
//   ffv1     lossless; yuv420p / yuv420p10le, gray / gray10le with `gray`.
// Containers from the extension: .mp4 .mov (libx264, mjpeg), .mkv (all), .avi (mjpeg, ffv1,
// libx264). AVI holds one frame per 1/fps tick, so explicit pts there are rounded to ticks.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace aw {

struct VideoWriterOptions {
  std::string codec = "libx264";    // "libx264", "mjpeg", "ffv1"
  double fps = 30.0;                // nominal frame rate (time base)
  int crf = 20;                     // libx264 quality 0..51, lower is better
  std::string preset = "veryfast";  // libx264 preset
  int gop_frames = 60;              // keyframe interval (frames)
  int b_frames = 2;                 // libx264 B-frames (0 = none)
  int bit_depth = 8;                // 8 or 10 where the codec allows
  bool gray = false;                // single-channel stream where the codec allows (ffv1, libx264)
};

class VideoWriter {
 public:
  // Container from the extension (.mp4 .mkv .avi .mov). Throws aw::Error(kOutputError) naming
  // path: unknown extension, codec not available or not allowed in the container, bad size or
  // option, folder not writable.
  VideoWriter(const std::string& path, int width_px, int height_px,
              const VideoWriterOptions& opts = {});
  ~VideoWriter();  // finishes the file if Close() was not called; never throws
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // One frame: CV_8UC3 BGR or CV_8UC1 gray of the opened size; with bit_depth 10 also CV_16UC1
  // holding 10-bit luma 0..1023 (stored as is). pts_s < 0: frames_written()/fps. Timestamps
  // must increase. Throws aw::Error(kOutputError) naming the path (wrong size/type, write
  // failure such as a full disk, timestamps not increasing).
  void Write(const cv::Mat& frame, double pts_s = -1.0);

  // Flushes the encoder, writes the trailer; the file appears under its final name only now
  // (written to a temporary name, then renamed). Idempotent. Throws aw::Error(kOutputError).
  void Close();

  int64_t frames_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aw
