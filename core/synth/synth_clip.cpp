#include "core/synth/synth_clip.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/synth/renderer.hpp"
#include "core/video/video_writer.hpp"

namespace aw::synth {
namespace {

using Clock = std::chrono::steady_clock;
double ThreadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Fmt(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

SynthStats WriteSyntheticClip(const Scenario& scenario_in, const SynthOptions& opts) {
  Scenario sc = scenario_in;
  if (opts.max_frames > 0 && opts.max_frames < sc.frame_count())
    sc.duration_s = opts.max_frames / sc.fps;
  EnsureOutputDir(opts.out_dir);
  const std::string dir = opts.out_dir;
  if (opts.png_every > 0) EnsureOutputDir(dir + "/frames");

  SynthStats st;
  auto t0 = Clock::now();
  SceneRenderer renderer(sc);
  st.setup_s = Since(t0);
  const int n = renderer.frame_count();

  VideoWriterOptions vo;
  vo.codec = "libx264";
  vo.fps = sc.fps;
  vo.crf = sc.imaging.crf;
  VideoWriter writer(dir + "/clip.mp4", sc.width_px, sc.height_px, vo);

  std::vector<MotRow> gt;
  std::string frames_csv = "frame,time_s,h00,h01,h02,h10,h11,h12,h20,h21,h22";
  for (const ObjectSpec& o : sc.objects)
    frames_csv += ",range_m_" + std::to_string(o.id) + ",tca_s_" + std::to_string(o.id);
  frames_csv += ",horizon_left_y_px,horizon_right_y_px,ground_fraction,textured_fraction";
  for (int k = 0; k < kGroundProfileColumns; ++k)
    frames_csv += ",textured_top_y_px_" + std::to_string(k);
  for (const ObjectSpec& o : sc.objects) frames_csv += ",ground_share_" + std::to_string(o.id);
  for (const ObjectSpec& o : sc.objects) frames_csv += ",contrast_gl_" + std::to_string(o.id);
  frames_csv += "\n";
  struct Seen {
    int first = 0, last = 0, count = 0;
  };
  std::vector<Seen> seen(sc.objects.size());

  cv::Mat frame;
  FrameTruth truth;
  for (int i = 0; i < n; ++i) {
    auto tr = Clock::now();
    const double c0 = ThreadCpuS();
    renderer.Render(i, &frame, &truth);
    st.render_cpu_s += ThreadCpuS() - c0;
    st.render_s += Since(tr);
    auto te = Clock::now();
    writer.Write(frame);
    st.encode_s += Since(te);
    if (opts.png_every > 0 && i % opts.png_every == 0) {
      char name[32];
      std::snprintf(name, sizeof name, "/frames/%06d.png", i + 1);
      cv::imwrite(dir + name, frame);
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%d,%.6f", i + 1, truth.time_s);
    frames_csv += buf;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) frames_csv += Fmt(",%.12g", truth.curr_from_prev(r, c));
    for (size_t k = 0; k < truth.objects.size(); ++k) {
      const ObjectTruth& o = truth.objects[k];
      frames_csv += Fmt(",%.4f", o.range_m) + Fmt(",%.4f", o.time_to_cpa_s);
      if (!o.visible) continue;
      MotRow row;
      row.frame = i + 1;
      row.id = o.id;
      row.x_px = o.x_px;
      row.y_px = o.y_px;
      row.w_px = o.w_px;
      row.h_px = o.h_px;
      row.conf = 1;
      row.cls = static_cast<int>(o.cls);
      row.visibility = std::round(o.visibility * 1000) / 1000;
      gt.push_back(row);
      if (seen[k].count == 0) seen[k].first = i + 1;
      seen[k].last = i + 1;
      ++seen[k].count;
    }
    const auto finite_or_empty = [](double v, const char* f) {
      return std::isfinite(v) ? Fmt(f, v) : std::string(",");
    };
    frames_csv += finite_or_empty(truth.horizon_left_y_px, ",%.3f") +
                  finite_or_empty(truth.horizon_right_y_px, ",%.3f") +
                  Fmt(",%.4f", truth.ground_fraction) + Fmt(",%.4f", truth.textured_fraction);
    for (double y : truth.textured_top_y_px) frames_csv += Fmt(",%.0f", y);
    for (const ObjectTruth& o : truth.objects)
      frames_csv += o.visible ? Fmt(",%.3f", o.ground_share) : std::string(",");
    for (const ObjectTruth& o : truth.objects)
      frames_csv += o.visible ? finite_or_empty(o.contrast_gl, ",%.2f") : std::string(",");
    frames_csv += "\n";
    if (opts.progress) opts.progress(i + 1, n);
  }
  auto te = Clock::now();
  writer.Close();
  st.encode_s += Since(te);
  st.frames = n;
  st.background_s = renderer.timings().background_s;
  st.objects_s = renderer.timings().objects_s;
  st.blur_s = renderer.timings().blur_s;
  st.expose_s = renderer.timings().expose_s;

  WriteFileAtomic(dir + "/gt.csv", FormatGtCsv(gt));
  WriteFileAtomic(dir + "/gt_frames.csv", frames_csv);

  nlohmann::ordered_json objs = nlohmann::ordered_json::array();
  for (size_t k = 0; k < sc.objects.size(); ++k) {
    const ObjectSpec& o = sc.objects[k];
    const ClosestApproach& ca = renderer.closest_approaches()[k];
    nlohmann::ordered_json j;
    j["id"] = o.id;
    j["class"] = static_cast<int>(o.cls);
    j["class_name"] = ObjectClassName(o.cls);
    j["model"] = o.model;
    j["span_m"] = o.span_m;
    j["approaching"] = o.approaching;
    const double cpa_frame = ca.time_s * sc.fps + 1;
    j["closest_approach"] = {{"time_s", std::round(ca.time_s * 1e4) / 1e4},
                             {"frame", std::lround(cpa_frame)},
                             {"range_m", std::round(ca.range_m * 1e4) / 1e4},
                             {"in_clip", cpa_frame >= 0.5 && cpa_frame <= n + 0.5}};
    if (seen[k].count) {
      j["first_frame"] = seen[k].first;
      j["last_frame"] = seen[k].last;
    } else {
      j["first_frame"] = nullptr;
      j["last_frame"] = nullptr;
    }
    j["visible_frames"] = seen[k].count;
    objs.push_back(j);
  }
  nlohmann::ordered_json go;
  go["scenario"] = sc.name;
  go["seed"] = sc.seed;
  go["fps"] = sc.fps;
  go["frames"] = n;
  go["objects"] = objs;
  WriteFileAtomic(dir + "/gt_objects.json", go.dump(2) + "\n");

  nlohmann::ordered_json info;
  info["clip"] = "clip.mp4";
  info["width"] = sc.width_px;
  info["height"] = sc.height_px;
  info["fps"] = sc.fps;
  info["frames"] = n;
  info["objects"] = static_cast<int>(sc.objects.size());
  info["scenario"] = sc.name;
  info["seed"] = sc.seed;
  info["source"] = "aerowatch synth " + std::filesystem::path(sc.source).filename().string();
  info["note"] = sc.description;
  WriteFileAtomic(dir + "/info.json", info.dump(1) + "\n");
  return st;
}

}  // namespace aw::synth
