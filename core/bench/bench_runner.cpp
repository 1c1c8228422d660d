#include "core/bench/bench_runner.hpp"

#include <malloc.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include <opencv2/core.hpp>

#include "core/bench/textbook_pipeline.hpp"
#include "core/common/error.hpp"
#include "core/common/stats.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/run/track_run.hpp"
#include "core/video/video_source.hpp"

namespace aw {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Process CPU time (all threads), milliseconds.
double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

struct PassTime {
  double fps = 0;
  double cpu_ms_per_frame = 0;
};

PassTime MakePassTime(long long frames, double wall_ms, double cpu_ms) {
  PassTime t;
  if (frames > 0 && wall_ms > 0) t.fps = 1000.0 * static_cast<double>(frames) / wall_ms;
  if (frames > 0) t.cpu_ms_per_frame = cpu_ms / static_cast<double>(frames);
  return t;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  return v[i];
}

VideoSourceOptions SourceOptions(int decode_threads) {
  VideoSourceOptions o;
  o.decode_threads = decode_threads;
  o.cache_frames = 4;
  o.cache_bytes = 64LL << 20;
  return o;
}

// Frames per second of one pass (wall clock, decode included) and CPU per frame.
PassTime DecodePass(const std::string& path, int decode_threads, long long* frames) {
  VideoSource src(path, SourceOptions(decode_threads));
  Frame f;
  long long n = 0;
  const auto t0 = Clock::now();
  const double c0 = CpuMs();
  while (src.Next(&f)) ++n;
  *frames = n;
  return MakePassTime(n, MsSince(t0), CpuMs() - c0);
}

PassTime TextbookPass(const std::string& path) {
  VideoSource src(path, SourceOptions(1));
  TextbookPipeline pipe;
  Frame f;
  long long n = 0;
  const auto t0 = Clock::now();
  const double c0 = CpuMs();
  while (src.Next(&f)) {
    pipe.Process(f.gray);
    ++n;
  }
  return MakePassTime(n, MsSince(t0), CpuMs() - c0);
}

// "tbd" is the track-before-detect channel (0 on every frame when tbd.enabled is off).
constexpr int kStages = 13;
const char* const kStageNames[kStages] = {
    "decode",    "pyramid",    "flow",  "features", "homography", "warp", "difference",
    "threshold", "morphology", "blobs", "tbd",      "track",      "total"};

struct AerowatchPass {
  PassTime time;
  int detections = 0;
  int warnings = 0;
};

// The production path: RunTrackOnVideo (decoding, frame stage and detection stage overlapped
// by RunBatch, then the tracker), observed per frame for the stage times.
AerowatchPass AerowatchRun(const std::string& path, const BenchOptions& opts,
                           std::vector<std::vector<double>>* samples) {
  Params params = opts.params;
  params.video.decode_threads = opts.decode_threads;
  AerowatchPass out;
  std::vector<std::vector<double>> mine(kStages);
  TrackRun run;
  const auto t0 = Clock::now();
  const double c0 = CpuMs();
  RunTrackOnVideo(path, params, &run, {}, [&](const FrameResultPtr& r, const TrackFrame& tf) {
    out.detections += static_cast<int>(r->detection.detections.size());
    out.warnings += static_cast<int>(tf.new_warning_ids.size());
    const StageTimings& t = r->timings;
    const double v[kStages - 2] = {t.pyramid_ms, t.flow_ms,       t.features_ms,  t.homography_ms,
                                   t.warp_ms,    t.difference_ms, t.threshold_ms, t.morphology_ms,
                                   t.blobs_ms,   t.tbd_ms,        tf.step_ms};
    for (int s = 1; s < kStages - 1; ++s) mine[static_cast<size_t>(s)].push_back(v[s - 1]);
  });
  const long long n = static_cast<long long>(run.batch.frames.size());
  out.time = MakePassTime(n, MsSince(t0), CpuMs() - c0);
  // Decode times come with the rows; "total" is the work of one frame (every stage summed; the
  // stages of consecutive frames overlap, so it is more than the wall time per frame).
  for (long long i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(i);
    mine[0].push_back(run.batch.frames[k].timings.decode_ms);
    double total = 0;
    for (int s = 0; s < kStages - 1; ++s) total += mine[static_cast<size_t>(s)][k];
    mine[kStages - 1].push_back(total);
  }
  for (int s = 0; s < kStages; ++s)
    (*samples)[static_cast<size_t>(s)].insert((*samples)[static_cast<size_t>(s)].end(),
                                              mine[static_cast<size_t>(s)].begin(),
                                              mine[static_cast<size_t>(s)].end());
  return out;
}

void Record(const PassTime& t, ModeResult* m) {
  m->rep_fps.push_back(t.fps);
  m->rep_cpu_ms.push_back(t.cpu_ms_per_frame);
}

void Finish(ModeResult* m) {
  m->fps = Median(m->rep_fps);
  m->cpu_ms_per_frame = Median(m->rep_cpu_ms);
  m->ms_per_frame = m->fps > 0 ? 1000.0 / m->fps : 0;
}

}  // namespace

std::string ConfigureAllocatorForBench() {
  // 256 MiB: every image buffer of these pipelines comes from the heap (not a fresh mmap) and
  // freed memory below 512 MiB at the top of the heap is kept rather than trimmed.
  constexpr int kMmapThreshold = 256 << 20;
  constexpr int kTrimThreshold = 512 << 20;
  const bool ok = mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1 &&
                  mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
  return ok ? "glibc mallopt M_MMAP_THRESHOLD=256MiB M_TRIM_THRESHOLD=512MiB (all modes)"
            : "glibc defaults (mallopt refused)";
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is KiB on Linux
}

ClipBench BenchClip(const std::string& path, const BenchOptions& opts) {
  ClipBench b;
  b.path = path;
  {
    VideoSource probe(path, SourceOptions(1));
    b.width_px = probe.info().width_px;
    b.height_px = probe.info().height_px;
  }
  b.label = std::to_string(b.width_px) + "x" + std::to_string(b.height_px);
  b.decode.mode = "decode";
  b.textbook.mode = "textbook";
  b.aerowatch.mode = "aerowatch";
  const int cv_threads = std::max(1, cv::getNumThreads());
  b.decode.threads = std::max(1, opts.decode_threads);
  b.textbook.threads = cv_threads;
  // Ours: the caller (detection stage + tracker), the frame stage, the decode thread; OpenCV's
  // workers (shared by the three) and the decoder's extra threads on top.
  b.aerowatch.threads =
      3 + (cv_threads > 1 ? cv_threads : 0) + std::max(0, opts.decode_threads - 1);
  std::vector<std::vector<double>> samples(kStages);
  const int reps = std::max(1, opts.reps);
  for (int rep = 0; rep < reps; ++rep) {
    Record(DecodePass(path, opts.decode_threads, &b.frames), &b.decode);
    if (opts.textbook) Record(TextbookPass(path), &b.textbook);
    const AerowatchPass a = AerowatchRun(path, opts, &samples);
    Record(a.time, &b.aerowatch);
    b.detections = a.detections;
    b.warnings = a.warnings;
  }
  Finish(&b.decode);
  Finish(&b.textbook);
  Finish(&b.aerowatch);
  for (int s = 0; s < kStages; ++s) {
    const auto& v = samples[static_cast<size_t>(s)];
    b.stages.push_back({kStageNames[s], Median(v), Percentile(v, 0.95)});
  }
  if (b.aerowatch.cpu_ms_per_frame > 0)
    b.cpu_speedup_vs_textbook = b.textbook.cpu_ms_per_frame / b.aerowatch.cpu_ms_per_frame;
  if (b.decode.cpu_ms_per_frame > 0)
    b.cpu_ratio_to_decode = b.aerowatch.cpu_ms_per_frame / b.decode.cpu_ms_per_frame;
  if (b.textbook.fps > 0) b.speedup_vs_textbook = b.aerowatch.fps / b.textbook.fps;
  if (b.decode.ms_per_frame > 0)
    b.ratio_to_decode = b.aerowatch.ms_per_frame / b.decode.ms_per_frame;
  b.peak_rss_mb = PeakRssMb();
  return b;
}

namespace {

nlohmann::json ModeJson(const ModeResult& m) {
  return {{"fps", m.fps},
          {"ms_per_frame", m.ms_per_frame},
          {"rep_fps", m.rep_fps},
          {"cpu_ms_per_frame", m.cpu_ms_per_frame},
          {"rep_cpu_ms_per_frame", m.rep_cpu_ms},
          {"threads", m.threads}};
}

}  // namespace

nlohmann::json BenchJson(const std::vector<ClipBench>& clips, const BenchOptions& opts,
                         const std::string& allocator, const std::vector<double>& load_avg) {
  nlohmann::json j;
  j["tool"] = "aerowatch bench";
  j["reps"] = opts.reps;
  j["decode_threads"] = opts.decode_threads;
  j["opencv_threads"] = cv::getNumThreads();
  j["allocator"] = allocator;
  j["load_average"] = load_avg;
  j["statistic"] = "median over repetitions (fps); median and p95 over frames (stages)";
  nlohmann::json arr = nlohmann::json::array();
  for (const ClipBench& c : clips) {
    nlohmann::json cj;
    cj["path"] = c.path;
    cj["size"] = c.label;
    cj["width_px"] = c.width_px;
    cj["height_px"] = c.height_px;
    cj["frames"] = c.frames;
    cj["decode"] = ModeJson(c.decode);
    if (!c.textbook.rep_fps.empty()) cj["textbook"] = ModeJson(c.textbook);
    cj["aerowatch"] = ModeJson(c.aerowatch);
    nlohmann::json st = nlohmann::json::object();
    for (const StageStat& s : c.stages)
      st[s.name] = {{"median_ms", s.median_ms}, {"p95_ms", s.p95_ms}};
    cj["aerowatch_stages"] = st;
    cj["speedup_vs_textbook"] = c.speedup_vs_textbook;
    cj["ratio_to_decode"] = c.ratio_to_decode;
    cj["cpu_speedup_vs_textbook"] = c.cpu_speedup_vs_textbook;
    cj["cpu_ratio_to_decode"] = c.cpu_ratio_to_decode;
    cj["peak_rss_mb"] = c.peak_rss_mb;
    cj["detections"] = c.detections;
    cj["warnings"] = c.warnings;
    arr.push_back(cj);
  }
  j["clips"] = arr;
  return j;
}

std::string FormatBenchTable(const std::vector<ClipBench>& clips) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %6s | %17s | %17s | %17s | %7s %7s %7s\n", "size",
                "frames", "decode fps (ms)", "textbook fps (ms)", "aerowatch fps (ms)", "speedup",
                "x floor", "rss MB");
  out += line;
  for (const ClipBench& c : clips) {
    std::snprintf(line, sizeof line,
                  "%-10s %6lld | %8.1f (%6.2f) | %8.1f (%6.2f) | %8.1f (%6.2f) | %6.2fx %6.2fx "
                  "%7.1f\n",
                  c.label.c_str(), c.frames, c.decode.fps, c.decode.ms_per_frame, c.textbook.fps,
                  c.textbook.ms_per_frame, c.aerowatch.fps, c.aerowatch.ms_per_frame,
                  c.speedup_vs_textbook, c.ratio_to_decode, c.peak_rss_mb);
    out += line;
  }
  out += "\nCPU ms per frame (process CPU time, all threads; median over repetitions):\n";
  std::snprintf(line, sizeof line, "%-10s | %9s | %9s | %9s | %7s %7s\n", "size", "decode",
                "textbook", "aerowatch", "speedup", "x floor");
  out += line;
  for (const ClipBench& c : clips) {
    std::snprintf(line, sizeof line, "%-10s | %9.2f | %9.2f | %9.2f | %6.2fx %6.2fx\n",
                  c.label.c_str(), c.decode.cpu_ms_per_frame, c.textbook.cpu_ms_per_frame,
                  c.aerowatch.cpu_ms_per_frame, c.cpu_speedup_vs_textbook, c.cpu_ratio_to_decode);
    out += line;
  }
  for (const ClipBench& c : clips) {
    std::snprintf(line, sizeof line,
                  "\naerowatch stages at %s (threads: %d, detections %d, warnings %d):\n",
                  c.label.c_str(), c.aerowatch.threads, c.detections, c.warnings);
    out += line;
    for (const StageStat& s : c.stages) {
      std::snprintf(line, sizeof line, "  %-11s median %7.3f ms   p95 %7.3f ms\n", s.name.c_str(),
                    s.median_ms, s.p95_ms);
      out += line;
    }
  }
  return out;
}

}  // namespace aw
