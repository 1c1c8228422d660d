// Frame-exact video input: any file FFmpeg reads (mp4/H.264, mkv, avi/MJPEG, mov, raw streams)
// and folders of numbered images, addressed by 0-based frame index in presentation order.
//
// Contract
// - Frames: `gray` is CV_8UC1 full-range luma (0..255): the Y plane of the decoded picture,
//   expanded from limited (16..235) to full range when the stream is limited range, and scaled
//   to 8 bits for deeper sources (10-bit: v * 255 / 1023, rounded). Images are read with
//   cv::imread as gray (16-bit images scaled to 8 bits). `bgr` (CV_8UC3) is filled only when
//   VideoSourceOptions::bgr is set.
// - time_s: the frame's presentation time from its pts, relative to the first frame (so it is
//   right for variable frame rate). Without timestamps (raw elementary streams) and for image
//   folders, time_s = (index or image number - first number) / fps.
// - Random access: opening demuxes every packet once without decoding (pts, dts, keyframe flag,
//   size) to build the index. Read(i) continues decoding when i lies ahead in the current
//   group of pictures, otherwise seeks backward to the keyframe at or before frame i and
//   decodes forward to the frame whose pts is frame i's. Decoded frames go into an LRU cache
//   bounded by cache_frames and cache_bytes, so stepping backwards is cheap. Streams without
//   usable timestamps (raw .h264) are decoded from the start instead of seeking (exact, slower
//   for backward jumps; there a picture the decoder drops entirely shifts the later indices,
//   since only the output order identifies frames).
// - Limits: width and height must each be 1..kMaxSidePx (8192); larger sources are refused.
// - Bad input: the constructor throws aw::Error(kInputError) with one line naming the path and
//   the problem: missing, unreadable, empty, not a video FFmpeg can read, no video stream,
//   unsupported codec, too large, a first frame that cannot be decoded (the first frame is
//   decoded while opening), a folder with no numbered images, a folder none of whose numbered
//   images has a readable header, images of mixed sizes (naming the first odd file), two
//   images with the same number.
// - Truncated files: the frames that demux are indexed (info().truncated is set when the
//   container declared more or demuxing stopped with an error); Read() past the last frame
//   throws kInputError saying where the file stops.
// - Corrupt frames: a frame the decoder rejects or reports as damaged is returned with
//   `corrupt = true` and never throws; its pixels are the decoder's concealed picture when it
//   produced one, otherwise a copy of the previous decoded frame (the next one when decoding
//   started at the damaged frame; black when there is none). The frame count never changes.
//   Images that cannot be decoded (also those whose header cannot be read while opening)
//   keep their place in the numbering and are returned black with `corrupt = true`.
// - Not thread-safe: one VideoSource per thread. Frames returned share the cache's pixel
//   buffers: treat them as read-only. A buffer you still hold is never overwritten.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace aw {

enum class SourceKind { kVideo, kImages };

struct VideoInfo {
  std::string path;
  SourceKind kind = SourceKind::kVideo;
  std::string codec;  // FFmpeg decoder name ("h264", "mjpeg", ...), or "png", "jpeg", ...
  int width_px = 0;
  int height_px = 0;
  int64_t frame_count = 0;  // frames that can be addressed, 0..frame_count-1
  double fps = 0.0;         // nominal frames per second (the container's, or assumed)
  double duration_s = 0.0;  // frame_count / fps for constant rate; last - first time + 1/fps
  bool variable_frame_rate = false;  // frame intervals differ by more than 1% (or image gaps)
  // No usable rate or timestamps in the container: fps is the rate the stream itself declares
  // (H.264 VUI timing) if any, else VideoSourceOptions::default_fps (image folders: always).
  bool fps_assumed = false;
  int bit_depth = 8;            // bits per luma sample of the source
  std::string pixel_format;     // FFmpeg pixel format name ("yuv420p", "gray10le", ...)
  bool truncated = false;       // the file ends before the container said it would
  int64_t declared_frames = 0;  // what the container declared (0 when unknown)
  // Frames whose packets were lost inside the file (a damaged stretch the demuxer skipped):
  // their numbers are kept as gaps (frames flagged corrupt), so later frames keep theirs.
  int64_t lost_frames = 0;
  // Video files: every stream of the file, one line each ("video h264 640x480 30 fps, ...",
  // "audio aac, 12.00 s"), and the index of the one read (the video stream with the most
  // frames, the default disposition breaking ties). The frame count to expect (declared_frames)
  // comes from that stream alone.
  std::vector<std::string> streams;
  int stream_index = -1;
  // Display rotation the file asks for (clockwise degrees, 0/90/180/270 from its display
  // matrix). Frames are always analysed as stored; `info` and the runs note it.
  int rotation_deg = 0;
  // Image folders: numbers taken from the last run of digits in each file name.
  int64_t first_number = 0;
  int64_t missing_numbers = 0;  // gaps in the numbering (frames are still indexed 0..n-1)
  std::string gaps;             // e.g. "5-7, 12" (first gaps only), empty when none
  int64_t ignored_files = 0;    // files in the folder that are not numbered images
  // The first few of them, "name (why)": "notes.txt (not an image file)", "sub (a folder)".
  std::vector<std::string> ignored_examples;
  // Numbered images whose header cannot be read: kept as frames, read as corrupt (black).
  int64_t unreadable_images = 0;
  std::vector<std::string> unreadable_examples;  // the first few, "name (why)"
};

// One-line notes on what a run does with a source's peculiarities, for the run's log and
// summary (`track`, `detect` print them as "aerowatch: note: ..."; `report` lists them in
// summary.json and on the page; `info` prints them), each naming info.path: a display rotation
// (frames are analysed as stored, not rotated, so boxes are in stored-frame pixels); the
// image-folder entries skipped as not numbered images (how many, the first 5 named with the
// reason); numbered images whose header cannot be read (kept at their numbers as decode_error
// frames, the first 5 named). Empty when there is nothing to say.
std::vector<std::string> SourceNotes(const VideoInfo& info);

struct VideoSourceOptions {
  int cache_frames = 64;              // LRU cache bound in frames (>= 1)
  int64_t cache_bytes = 256LL << 20;  // and in bytes of pixel data
  double default_fps = 30.0;          // used when the source has no frame rate
  bool bgr = false;                   // also produce Frame::bgr (swscale, buffers reused)
  // FFmpeg frame threads. With 2, the next packets decode on a worker thread while the caller
  // works on the frame it has (decode-ahead); faster Next() when a core is free.
  int decode_threads = 1;
};

struct Frame {
  int64_t index = -1;  // 0-based presentation index
  double time_s = 0.0;
  cv::Mat gray;  // CV_8UC1
  cv::Mat bgr;   // CV_8UC3 when VideoSourceOptions::bgr, else empty
  bool corrupt = false;
};

class VideoSource {
 public:
  static constexpr int kMaxSidePx = 8192;

  // Opens a video file or an image folder. Throws aw::Error(kInputError) (see above).
  explicit VideoSource(const std::string& path, const VideoSourceOptions& opts = {});
  ~VideoSource();
  VideoSource(const VideoSource&) = delete;
  VideoSource& operator=(const VideoSource&) = delete;

  const VideoInfo& info() const;

  // Frame `index` exactly. Throws aw::Error(kInputError) for an index outside
  // 0..frame_count-1 (naming where a truncated file stops) or when the file cannot be read.
  Frame Read(int64_t index);

  // Sequential fast path for batch processing: the next frame in order (the first call gives
  // frame 0), decoded in order without seeking; `frame` shares the source's recycled buffers
  // (no allocation per frame once warm). Returns false after the last frame.
  bool Next(Frame* frame);
  // Makes the next Next() return frame `index`.
  void Rewind(int64_t index = 0);

  // Presentation time of frame `index` from the index (no decoding).
  double TimeOf(int64_t index) const;

  // What the random-access cache holds now: frames, and bytes of their pixel data. Never more
  // than VideoSourceOptions::cache_frames, nor cache_bytes unless a single frame is larger.
  int64_t CachedFrames() const;
  int64_t CachedBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aw
