// `aerowatch bench`: three ways of processing the same clip, timed in one process.
//
//   decode floor  every frame decoded to its luma plane (VideoSource::Next), nothing else;
//   textbook      TextbookPipeline on the same frames (the naive OpenCV reference);
//   aerowatch     the real pipeline (Pipeline + Tracker), detection and tracking included.
//
// Contract
// - Times are wall-clock over the whole clip, decode included, so fps = frames / seconds and
//   ms_per_frame = 1000 / fps. A clip is run `reps` times per mode, the modes interleaved
//   (decode, textbook, aerowatch, decode, ...) so a change in machine load hits all three; the
//   figure reported is the median over the repetitions.
// - Per-stage figures (aerowatch only) are the median and the 95th percentile over every frame
//   of every repetition, milliseconds, from FrameResult::timings plus the decode and tracking
//   time the runner measures itself.
// - CPU: process CPU time (every thread: decode workers, OpenCV workers, the caller) per frame,
//   median over repetitions, milliseconds. Less sensitive to machine load than wall time.
// - Memory: peak resident set of the process (getrusage ru_maxrss) after the clip's runs, MiB.
//   It is a high-water mark over everything the process did before, so per-clip figures never
//   decrease; run a clip alone to see its own peak.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/params.hpp"

namespace aw {

struct BenchOptions {
  int reps = 3;  // repetitions per mode (>= 1)
  // Decode threads for the decode floor and the aerowatch mode (the textbook mode uses 1).
  int decode_threads = 2;
  bool textbook = true;  // also run the textbook mode
  Params params;         // aerowatch mode parameters
};

struct StageStat {
  std::string name;
  double median_ms = 0;
  double p95_ms = 0;
};

struct ModeResult {
  std::string mode;  // "decode", "textbook", "aerowatch"
  double fps = 0;    // median over repetitions
  double ms_per_frame = 0;
  std::vector<double> rep_fps;  // every repetition, in run order
  double cpu_ms_per_frame = 0;  // median over repetitions of process CPU time / frames
  std::vector<double> rep_cpu_ms;
  int threads = 1;  // OpenCV worker threads + extra decode threads used
};

struct ClipBench {
  std::string path;
  std::string label;  // e.g. "1280x720"
  int width_px = 0, height_px = 0;
  long long frames = 0;
  ModeResult decode, textbook, aerowatch;
  std::vector<StageStat> stages;       // aerowatch per stage, pipeline order, then "total"
  double speedup_vs_textbook = 0;      // aerowatch fps / textbook fps (0 when textbook not run)
  double ratio_to_decode = 0;          // aerowatch ms per frame / decode ms per frame
  double cpu_speedup_vs_textbook = 0;  // the same two ratios from CPU ms per frame
  double cpu_ratio_to_decode = 0;
  double peak_rss_mb = 0;
  int detections = 0;  // aerowatch, last repetition (sanity: the pipeline did work)
  int warnings = 0;
};

// Runs the three modes on one clip. Throws aw::Error(kInputError) when it cannot be read.
ClipBench BenchClip(const std::string& path, const BenchOptions& opts);

// Sets glibc malloc's mmap and trim thresholds high (once, before any work) so that freed
// buffers are reused instead of returned to the kernel and touched fresh again; the same
// settings then apply to every mode. Returns a one-line description for the report.
std::string ConfigureAllocatorForBench();

// Peak resident set of this process so far, MiB.
double PeakRssMb();

// The report as JSON: {"version", "allocator", "reps", "load_average", "clips": [...]}.
nlohmann::json BenchJson(const std::vector<ClipBench>& clips, const BenchOptions& opts,
                         const std::string& allocator, const std::vector<double>& load_avg);
// The same as a plain-text table.
std::string FormatBenchTable(const std::vector<ClipBench>& clips);

}  // namespace aw
