#include "ui/latency_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <opencv2/core.hpp>
#include <thread>

#include "core/common/error.hpp"

namespace aw::ui {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// CPU time of the whole process (all threads, llvmpipe's too), milliseconds.
double ProcessCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double LoadAverage() {
  std::ifstream f("/proc/loadavg");
  double l = 0;
  f >> l;
  return l;
}

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  return sorted[static_cast<size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5)];
}

bool ShowsCurrent(const App& app) {
  const ShownFramePtr s = app.shown();
  return s && s->result && s->params_version == app.params_version() &&
         s->result->frame_index == app.state().current_frame;
}

}  // namespace

LatencyBenchResult RunLatencyBench(App* app, const LatencyBenchOptions& o) {
  if (app->session() == nullptr || app->state().frame_count <= 0)
    throw Error(ExitCode::kUsage, "latency bench: no clip open");
  LatencyBenchResult res;
  const UiState& s = app->state();
  res.width_px = s.width_px;
  res.height_px = s.height_px;
  res.frame = o.frame >= 0 ? std::min(o.frame, s.frame_count - 1) : s.frame_count / 3;
  app->Apply(cmd::Seek{res.frame});
  if (!app->WaitForCurrent(o.timeout_s)) throw Error(ExitCode::kFailure, "latency bench: timeout");
  app->RunFrame(1.0 / 60);
  app->RunFrame(1.0 / 60);

  // The slider that sets the threshold in force on this frame: the fixed threshold, the
  // adaptive factor k, or the adaptive floor when k x sigma is below it.
  const DetectParams& d = s.params.detect;
  double base = d.threshold, step = 4.0;
  res.key = "detect.threshold";
  if (d.threshold_mode == ThresholdMode::kAdaptive) {
    const double used = app->shown()->result->detection.threshold_used;
    if (used <= d.adaptive_min_threshold) {
      res.key = "detect.adaptive_min_threshold";
      base = d.adaptive_min_threshold;
      step = 2.0;
    } else {
      res.key = "detect.adaptive_k";
      base = d.adaptive_k;
      step = 0.5;
    }
  }

  // One UI frame with nothing new, for scale.
  std::vector<double> idle, build, render, cpu;
  for (int i = 0; i < 7; ++i) {
    const double c0 = ProcessCpuMs();
    const auto t0 = Clock::now();
    app->RunFrame(1.0 / 60);
    app->target()->Present();
    idle.push_back(Ms(t0, Clock::now()));
    cpu.push_back(ProcessCpuMs() - c0);
    build.push_back(app->last_build_ms());
    render.push_back(app->last_render_ms());
  }
  std::sort(idle.begin(), idle.end());
  std::sort(build.begin(), build.end());
  std::sort(render.begin(), render.end());
  res.ui_frame_ms = idle[idle.size() / 2];
  std::sort(cpu.begin(), cpu.end());
  res.ui_frame_cpu_ms = cpu[cpu.size() / 2];
  res.ui_build_ms = build[build.size() / 2];
  res.ui_render_ms = render[render.size() / 2];

  res.load_before = LoadAverage();
  std::vector<int> uploads;
  FrameResultPtr prev = app->shown()->result;
  for (int i = 0; i < o.changes; ++i) {
    // The background pass runs between changes, as in the window.
    const auto gap_end = Clock::now() + std::chrono::duration<double>(o.interval_s);
    while (Clock::now() < gap_end) {
      app->RunFrame(1.0 / 60);
      app->target()->Present();
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    // Up and down around the start, every value new (no cached result to fall back on).
    const double value = std::max(
        1.0, base + step * 0.5 * ((i % 2 == 0) ? (i / 2 + 1) : -(i / 2 + 1)) + 0.01 * (i + 1));
    const int uploads0 = app->textures_uploaded();
    const double c0 = ProcessCpuMs();
    const auto t0 = Clock::now();
    app->Apply(cmd::SetParam{res.key, value});
    // The window's loop (src/gui_main.cpp): while the worker computes, wait for its result (at
    // most App::kPaceWait_s) before drawing, instead of redrawing the stale frame flat out.
    while (true) {
      app->Pace();
      app->RunFrame(1.0 / 60);
      app->target()->Present();  // the frame is on screen (rendering finished)
      if (ShowsCurrent(*app)) break;
      if (Clock::now() - t0 > std::chrono::duration<double>(o.timeout_s))
        throw Error(ExitCode::kFailure,
                    "latency bench: change " + std::to_string(i + 1) + " never reached the screen");
      app->session()->WaitIdle(1.0 / 60);
    }
    res.ms.push_back(Ms(t0, Clock::now()));
    res.compute_ms.push_back(app->session()->last_compute_ms());
    res.cpu_ms.push_back(ProcessCpuMs() - c0);
    if (std::getenv("AW_BENCH_VERBOSE") != nullptr)
      std::fprintf(stderr, "change %d: %.1f ms (worker %.1f ms)\n", i + 1, res.ms.back(),
                   res.compute_ms.back());
    uploads.push_back(app->textures_uploaded() - uploads0);
    const FrameResultPtr now = app->shown()->result;
    if (prev && (now->detection.detections.size() != prev->detection.detections.size() ||
                 now->detection.threshold_used != prev->detection.threshold_used))
      ++res.detections_changed;
    prev = now;
  }
  res.load_after = LoadAverage();
  // Leave the parameter as it was.
  app->Apply(cmd::SetParam{res.key, base});
  std::sort(res.ms.begin(), res.ms.end());
  std::sort(res.compute_ms.begin(), res.compute_ms.end());
  res.compute_median_ms = Percentile(res.compute_ms, 0.5);
  std::sort(res.cpu_ms.begin(), res.cpu_ms.end());
  res.cpu_median_ms = Percentile(res.cpu_ms, 0.5);
  res.cpu_p95_ms = Percentile(res.cpu_ms, 0.95);
  std::sort(uploads.begin(), uploads.end());
  res.median_ms = Percentile(res.ms, 0.5);
  res.p95_ms = Percentile(res.ms, 0.95);
  res.max_ms = res.ms.empty() ? 0 : res.ms.back();
  res.uploads_per_change = uploads.empty() ? 0 : uploads[uploads.size() / 2];
  const cv::Size ws = app->target()->size();
  res.window_w = ws.width;
  res.window_h = ws.height;
  return res;
}

namespace {

bool WholeClipDone(App* app) {
  const std::shared_ptr<const ClipHistory> h = app->session()->History();
  return h && h->track_export && h->params_version == app->params_version();
}

// Runs UI frames until the whole-clip pass under the current parameters is complete.
void WaitWholeClip(App* app, double timeout_s, const char* what) {
  const auto t0 = Clock::now();
  while (!WholeClipDone(app)) {
    if (Clock::now() - t0 > std::chrono::duration<double>(timeout_s))
      throw Error(ExitCode::kFailure, std::string("whole-clip bench: ") + what + " timed out");
    app->RunFrame(1.0 / 60);
    app->target()->Present();
    std::this_thread::sleep_for(std::chrono::milliseconds(15));
  }
}

void Summarize(WholeClipBenchRow* row) {
  std::sort(row->whole_ms.begin(), row->whole_ms.end());
  std::sort(row->redraw_ms.begin(), row->redraw_ms.end());
  row->whole_median_ms = Percentile(row->whole_ms, 0.5);
  row->whole_p95_ms = Percentile(row->whole_ms, 0.95);
  row->redraw_median_ms = Percentile(row->redraw_ms, 0.5);
  row->redraw_p95_ms = Percentile(row->redraw_ms, 0.95);
  std::sort(row->cpu_ms.begin(), row->cpu_ms.end());
  row->cpu_median_ms = Percentile(row->cpu_ms, 0.5);
}

}  // namespace

WholeClipBenchResult RunWholeClipBench(App* app, const WholeClipBenchOptions& o) {
  if (app->session() == nullptr || app->state().frame_count <= 0)
    throw Error(ExitCode::kUsage, "whole-clip bench: no clip open");
  WholeClipBenchResult res;
  const UiState& s = app->state();
  res.width_px = s.width_px;
  res.height_px = s.height_px;
  res.frame_count = s.frame_count;
  res.frame = o.frame >= 0 ? std::min(o.frame, s.frame_count - 1) : s.frame_count / 3;
  app->Apply(cmd::Seek{res.frame});
  WaitWholeClip(app, o.timeout_s, "the first pass");
  if (!app->WaitForCurrent(o.timeout_s))
    throw Error(ExitCode::kFailure, "whole-clip bench: timeout");

  // A detection key (the threshold in force on this frame), a tracker key and a warning key.
  const DetectParams& d = s.params.detect;
  struct Key {
    std::string key;
    double base, step;
  };
  std::vector<Key> keys;
  if (d.threshold_mode != ThresholdMode::kAdaptive)
    keys.push_back({"detect.threshold", d.threshold, 2.0});
  else if (app->shown()->result->detection.threshold_used <= d.adaptive_min_threshold)
    keys.push_back({"detect.adaptive_min_threshold", d.adaptive_min_threshold, 1.0});
  else
    keys.push_back({"detect.adaptive_k", d.adaptive_k, 0.5});
  keys.push_back({"track.show_min_hit_ratio", s.params.track.show_min_hit_ratio, 0.05});
  keys.push_back({"collision.p_star", s.params.collision.p_star, 0.02});

  res.load_before = LoadAverage();
  for (const Key& k : keys) {
    WholeClipBenchRow off, on;
    off.key = on.key = k.key;
    on.incremental = true;
    for (int i = 0; i < 2 * o.changes; ++i) {
      WholeClipBenchRow* row = i % 2 == 0 ? &off : &on;
      app->session()->SetIncrementalReplay(row->incremental);
      const int n = i / 2;
      const double value = k.base + k.step * ((n % 2 == 0) ? (n / 2 + 1) : -(n / 2 + 1)) +
                           (i % 2 == 0 ? 0 : k.step * 0.25);
      const double c0 = ProcessCpuMs();
      const auto t0 = Clock::now();
      app->Apply(cmd::SetParam{k.key, value});
      double redraw = -1;
      while (true) {
        app->Pace();
        app->RunFrame(1.0 / 60);
        app->target()->Present();
        if (redraw < 0 && ShowsCurrent(*app)) redraw = Ms(t0, Clock::now());
        if (redraw >= 0 && WholeClipDone(app)) break;
        if (Clock::now() - t0 > std::chrono::duration<double>(o.timeout_s))
          throw Error(ExitCode::kFailure,
                      "whole-clip bench: a change of " + k.key + " never completed the pass");
        app->session()->WaitIdle(1.0 / 60);
      }
      row->whole_ms.push_back(Ms(t0, Clock::now()));
      row->cpu_ms.push_back(ProcessCpuMs() - c0);
      row->redraw_ms.push_back(redraw);
      if (std::getenv("AW_BENCH_VERBOSE") != nullptr)
        std::fprintf(stderr, "%s=%g (%s): whole clip %.0f ms, redraw %.0f ms\n", k.key.c_str(),
                     value, row->incremental ? "incremental" : "restart", row->whole_ms.back(),
                     redraw);
    }
    app->session()->SetIncrementalReplay(true);
    app->Apply(cmd::SetParam{k.key, k.base});
    WaitWholeClip(app, o.timeout_s, "the reset");
    Summarize(&off);
    Summarize(&on);
    res.rows.push_back(std::move(off));
    res.rows.push_back(std::move(on));
  }
  res.load_after = LoadAverage();
  return res;
}

std::string FormatWholeClipBench(const WholeClipBenchResult& r) {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "change-to-whole-clip latency on a %dx%d video of %d frames, standing on frame "
                "%d\n"
                "| key | replay | changes | whole clip median ms | p95 ms | redraw median ms | "
                "p95 ms | CPU median ms |\n|---|---|---|---|---|---|---|---|\n",
                r.width_px, r.height_px, r.frame_count, r.frame + 1);
  out += buf;
  for (const WholeClipBenchRow& row : r.rows) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %zu | %.0f | %.0f | %.0f | %.0f | %.0f |\n",
                  row.key.c_str(), row.incremental ? "incremental" : "restart (before)",
                  row.whole_ms.size(), row.whole_median_ms, row.whole_p95_ms, row.redraw_median_ms,
                  row.redraw_p95_ms, row.cpu_median_ms);
    out += buf;
  }
  std::snprintf(buf, sizeof buf,
                "load average (1 min) %.2f before, %.2f after, on %u hardware threads\n",
                r.load_before, r.load_after, std::thread::hardware_concurrency());
  out += buf;
  return out;
}

std::string FormatLatencyBench(const LatencyBenchResult& r) {
  char buf[640];
  std::snprintf(
      buf, sizeof buf,
      "slider-to-redraw latency: %s changed %zu times on frame %d of a %dx%d video, "
      "window %dx%d\n"
      "  median %.1f ms   p95 %.1f ms   max %.1f ms   (worker's part: median %.1f ms)\n"
      "  CPU time per change (all threads): median %.1f ms, p95 %.1f ms\n"
      "  one UI frame with nothing new: %.1f ms (panels %.1f, render %.1f; CPU %.1f ms); textures "
      "uploaded per change: %d; "
      "changes that moved the threshold or detections: %d\n"
      "  load average (1 min) %.2f before, %.2f after, on %u hardware threads\n",
      r.key.c_str(), r.ms.size(), r.frame + 1, r.width_px, r.height_px, r.window_w, r.window_h,
      r.median_ms, r.p95_ms, r.max_ms, r.compute_median_ms, r.cpu_median_ms, r.cpu_p95_ms,
      r.ui_frame_ms, r.ui_build_ms, r.ui_render_ms, r.ui_frame_cpu_ms, r.uploads_per_change,
      r.detections_changed, r.load_before, r.load_after, std::thread::hardware_concurrency());
  return buf;
}

}  // namespace aw::ui
