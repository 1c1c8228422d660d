// Slider-to-redraw latency of the analysis tool: a detection-threshold change, made through the
// same command the parameters panel's slider emits, until the redrawn viewport shows the new
// result of the current frame (read back from the render target). Runs on any RenderTarget;
// `aerowatch gui --bench-latency N` runs it headless on OSMesa.
#pragma once

#include <string>
#include <vector>

#include "ui/app.hpp"

namespace aw::ui {

struct LatencyBenchOptions {
  int changes = 20;  // slider changes measured
  int frame = -1;    // 0-based frame to stand on; -1 = a third into the clip
  // Time between changes (an analyst nudging a slider), seconds. The background pass runs in
  // the gaps, as it would in the window.
  double interval_s = 0.3;
  double timeout_s = 30;  // per change
};

struct LatencyBenchResult {
  std::string key;  // the parameter changed ("detect.adaptive_k" or "detect.threshold")
  int frame = 0;    // 0-based
  int width_px = 0, height_px = 0;  // video
  int window_w = 0, window_h = 0;   // render target
  std::vector<double> ms;           // per change, sorted
  std::vector<double> compute_ms;   // the worker's part of each change, sorted
  double compute_median_ms = 0;
  // Process CPU time (all threads) per change: what the change costs independent of how many
  // other processes share the cores.
  std::vector<double> cpu_ms;
  double cpu_median_ms = 0, cpu_p95_ms = 0;
  double ui_frame_cpu_ms = 0;
  double median_ms = 0, p95_ms = 0, max_ms = 0;
  double ui_frame_ms = 0;                    // median UI frame with nothing new to show
  double ui_build_ms = 0, ui_render_ms = 0;  // its parts: panels (ImGui), render (GL)
  int uploads_per_change = 0;                // textures uploaded per change (median)
  int detections_changed = 0;  // changes after which the frame's mask or detections differed
  double load_before = 0, load_after = 0;  // 1-minute load average (/proc/loadavg)
};

// Opens nothing: `app` must have a clip open. Throws aw::Error when a change never shows.
LatencyBenchResult RunLatencyBench(App* app, const LatencyBenchOptions& options);

// Change-to-whole-clip latency: a parameter change until the whole-clip pass under it is
// complete (timeline, plot and tracks table show the new results), and in the same changes the
// current frame's redraw (until the viewport shows the frame under the new parameters). Changes
// of three kinds, each made in turn with the incremental replay off (before: a detect.* change
// restarts the pass from frame 0) and on (after), interleaved so both see the same load.
struct WholeClipBenchOptions {
  int changes = 6;         // per key and mode
  int frame = -1;          // 0-based frame to stand on; -1 = a third into the clip
  double timeout_s = 120;  // per change
};

struct WholeClipBenchRow {
  std::string key;  // the parameter changed
  bool incremental = false;
  std::vector<double> whole_ms, redraw_ms;  // sorted
  // Process CPU time (all threads) from the change to the complete pass: what it costs
  // whatever else shares the cores.
  std::vector<double> cpu_ms;
  double cpu_median_ms = 0;
  double whole_median_ms = 0, whole_p95_ms = 0, redraw_median_ms = 0, redraw_p95_ms = 0;
};

struct WholeClipBenchResult {
  int frame = 0;
  int width_px = 0, height_px = 0, frame_count = 0;
  std::vector<WholeClipBenchRow> rows;  // per key: off, then on
  double load_before = 0, load_after = 0;
};

WholeClipBenchResult RunWholeClipBench(App* app, const WholeClipBenchOptions& options);
std::string FormatWholeClipBench(const WholeClipBenchResult& r);

// Lines for people: what was measured, median, p95, max, load.
std::string FormatLatencyBench(const LatencyBenchResult& r);

}  // namespace aw::ui
