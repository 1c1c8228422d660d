// `aerowatch eval-detect --gt DIR --detections DIR [--gt DIR --detections DIR ...] [--json F]`:
// scores detect output against ground truth (see core/eval/detect_eval.hpp), one table row per
// pair.
// `aerowatch eval-detect --suite [--out DIR] [--scenario NAME...] [--no-real]`: renders (or
// reuses) every bundled scenario of assets/scenarios and takes every real clip of
// clips/real of the assets, runs detection with the adaptive and with the fixed threshold (same
// features and homography; only the detection stage differs), scores both and prints one table
// (also OUT/table.md, OUT/eval.json; per run OUT/detect/<clip>/<mode>/eval_frames.csv).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/common/assets.hpp"
#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/detect_eval.hpp"
#include "core/pipeline/batch.hpp"
#include "core/run/track_run.hpp"
#include "core/synth/synth_clip.hpp"
#include "core/video/video_source.hpp"
#include "src/command.hpp"

namespace {

namespace fs = std::filesystem;

struct Opts {
  std::vector<std::string> gt;
  std::vector<std::string> detections;
  std::string json;
  std::vector<std::string> per_frame;
  double match_iou = 0.2;
  double min_contrast_gl = aw::DetectEvalOptions{}.min_contrast_gl;
  bool suite = false;
  std::string out = "eval-detect-suite";
  std::vector<std::string> only;
  bool no_real = false;
  std::string real_dir;  // "" = clips/real of the assets
  int max_frames = 0;
  aw::cli::ParamsOptions params;
};

std::string Fmt(const char* f, double v, bool known = true) {
  if (!known || !std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// One "label  mean, median, max (n frames)" line, or `missing` when nothing was compared.
void PrintErrorLine(const char* label, bool known, const aw::ErrorStatsPx& e, const char* missing) {
  if (known && e.known())
    std::printf("%-34s mean %.3f, median %.3f, max %.3f (%d frames)\n", label, e.mean_px,
                e.median_px, e.max_px, e.frames_compared);
  else
    std::printf("%-34s %s\n", label, missing);
}

void PrintOne(const std::string& gt, const std::string& det, const aw::DetectEvalResult& r) {
  std::printf("%-34s %s\n", "ground truth", gt.c_str());
  std::printf("%-34s %s\n", "detections", det.c_str());
  std::printf("%-34s %d\n", "frames", r.frames);
  std::printf("%-34s %s (%d/%d)\n", "recall, objects >= 3x3 px",
              Fmt("%.3f", r.recall_min_size(), r.gt_objects_min_size > 0).c_str(),
              r.gt_matched_min_size, r.gt_objects_min_size);
  if (r.has_ground_truth_region)
    std::printf("%-34s %s (%d/%d)\n", "recall, >= 3x3 px, textured ground",
                Fmt("%.3f", r.recall_textured_ground(), r.gt_objects_textured > 0).c_str(),
                r.gt_matched_textured, r.gt_objects_textured);
  if (r.has_ground_truth_region && r.has_contrast)
    std::printf("%-34s %s (%d/%d)\n",
                ("  of them, contrast >= " + Fmt("%g", r.min_contrast_gl) + " gl").c_str(),
                Fmt("%.3f", r.recall_textured_contrasted(), r.gt_objects_contrasted > 0).c_str(),
                r.gt_matched_contrasted, r.gt_objects_contrasted);
  if (r.has_ground_truth_region && !r.contrast_bands.empty()) {
    std::string line;
    for (const aw::ContrastBand& b : r.contrast_bands) {
      char cell[64];
      if (std::isfinite(b.max_gl))
        std::snprintf(cell, sizeof cell, "%s%.0f-%.0f %d/%d", line.empty() ? "" : ", ", b.min_gl,
                      b.max_gl, b.matched, b.objects);
      else
        std::snprintf(cell, sizeof cell, "%s%.0f+ %d/%d", line.empty() ? "" : ", ", b.min_gl,
                      b.matched, b.objects);
      line += cell;
    }
    std::printf("%-34s %s\n", "  by contrast (grey levels)", line.c_str());
  }
  std::printf("%-34s %s (%d/%d)\n", "recall, all object-frames",
              Fmt("%.3f", r.recall(), r.gt_objects > 0).c_str(), r.gt_matched, r.gt_objects);
  std::printf("%-34s %.3f (%d in all, %d detections)\n", "false detections per frame",
              r.false_per_frame(), r.false_detections, r.detections);
  std::printf("%-34s %.3f\n", "frames flagged (no homography)", r.flagged_fraction);
  std::printf("%-34s %.3f\n", "  of them detected with fallback", r.fallback_fraction);
  PrintErrorLine("H error, whole-image corners (px)", r.has_true_homography, r.homography_error,
                 "n/a (no gt_frames.csv)");
  PrintErrorLine("H error, textured-ground corners", r.has_true_homography,
                 r.ground_homography_error, "n/a (no textured ground region in gt_frames.csv)");
}

// "mean / median / max" of the whole-image or the textured-ground corner error, or "-".
std::string HErr(const aw::DetectEvalResult& r, bool ground) {
  const aw::ErrorStatsPx& e = ground ? r.ground_homography_error : r.homography_error;
  if (!r.has_true_homography || !e.known()) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.3f / %.3f / %.2f", e.mean_px, e.median_px, e.max_px);
  return b;
}

const char* kHeader =
    "| clip | frames | recall>=3px adapt | recall>=3px fixed | recall textured ground adapt "
    "| recall textured ground fixed | recall contrasted adapt | recall contrasted fixed "
    "| recall all adapt | recall all fixed | false/frame adapt "
    "| false/frame fixed | H err whole image px mean / median / max "
    "| H err textured ground px mean / median / max | flagged |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

std::string TableRow(const std::string& name, const aw::DetectEvalResult& a,
                     const aw::DetectEvalResult& f) {
  char line[768];
  std::snprintf(
      line, sizeof line,
      "| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %.2f | %.2f | %s | %s | %.2f |\n",
      name.c_str(), a.frames, Fmt("%.3f", a.recall_min_size(), a.gt_objects_min_size > 0).c_str(),
      Fmt("%.3f", f.recall_min_size(), f.gt_objects_min_size > 0).c_str(),
      Fmt("%.3f", a.recall_textured_ground(), a.gt_objects_textured > 0).c_str(),
      Fmt("%.3f", f.recall_textured_ground(), f.gt_objects_textured > 0).c_str(),
      Fmt("%.3f", a.recall_textured_contrasted(), a.gt_objects_contrasted > 0).c_str(),
      Fmt("%.3f", f.recall_textured_contrasted(), f.gt_objects_contrasted > 0).c_str(),
      Fmt("%.3f", a.recall(), a.gt_objects > 0).c_str(),
      Fmt("%.3f", f.recall(), f.gt_objects > 0).c_str(), a.false_per_frame(), f.false_per_frame(),
      HErr(a, false).c_str(), HErr(a, true).c_str(), a.flagged_fraction);
  return line;
}

// Detection of one clip with the adaptive and the fixed threshold: the frame stage runs once,
// the detection stage twice (Pipeline::Redetect).
void DetectBothModes(const std::string& video, const aw::Params& base, int max_frames,
                     const std::string& adaptive_dir, const std::string& fixed_dir) {
  aw::Params adaptive = base;
  adaptive.detect.threshold_mode = aw::ThresholdMode::kAdaptive;
  aw::DetectParams fixed = base.detect;
  fixed.threshold_mode = aw::ThresholdMode::kFixed;
  aw::VideoSourceOptions vopts;
  vopts.cache_frames = 4;
  aw::VideoSource source(video, vopts);
  const aw::VideoInfo& info = source.info();
  aw::Pipeline pipeline(adaptive);
  aw::BatchOutput out_a, out_f;
  aw::Frame frame;
  const auto read = [&](int index, aw::DecodedFrame* f) {
    if (max_frames > 0 && index >= max_frames) return false;
    if (!source.Next(&frame)) return false;
    f->gray = frame.gray;
    f->time_s = frame.time_s;
    f->decode_error = frame.corrupt;
    return true;
  };
  // The fixed threshold's detections: the adaptive run's frame stage, detected again.
  aw::RunBatch(read, &pipeline, &out_a, [&](const aw::FrameResultPtr& r) {
    const aw::FrameResultPtr rf = pipeline.Redetect(*r, fixed);
    out_f.frames.push_back(aw::SummarizeFrame(*rf));
    for (const aw::Detection& d : rf->detection.detections)
      out_f.detections.push_back({rf->frame_index, d});
  });
  const cv::Size size(info.width_px, info.height_px);
  aw::EnsureOutputDir(adaptive_dir);
  aw::WriteDetectRun(adaptive_dir, video, size, info.fps, out_a.frames, out_a.detections);
  aw::EnsureOutputDir(fixed_dir);
  aw::WriteDetectRun(fixed_dir, video, size, info.fps, out_f.frames, out_f.detections);
}

int RunSuite(const Opts& o) {
  const aw::Params base = aw::cli::ResolveParams(o.params);
  aw::EnsureOutputDir(o.out);
  struct Clip {
    std::string name, video, gt_dir;
  };
  std::vector<Clip> clips;
  const std::string scen_dir = aw::AssetsDir() + "/scenarios";
  std::vector<fs::path> scenarios;
  std::error_code ec;
  if (fs::is_directory(scen_dir, ec))
    for (const auto& e : fs::directory_iterator(scen_dir))
      if (e.path().extension() == ".json") scenarios.push_back(e.path());
  std::sort(scenarios.begin(), scenarios.end());
  const auto wanted = [&](const std::string& name) {
    return o.only.empty() || std::find(o.only.begin(), o.only.end(), name) != o.only.end();
  };
  for (const fs::path& s : scenarios) {
    const std::string name = s.stem().string();
    if (!wanted(name)) continue;
    const std::string dir = o.out + "/scenes/" + name;
    // Renders again when the clip is missing or its gt_frames.csv predates the textured-ground
    // columns.
    const bool has_region =
        fs::exists(dir + "/gt_frames.csv") &&
        aw::ReadFileText(dir + "/gt_frames.csv").find("textured_top_y_px_0") != std::string::npos;
    if (!fs::exists(dir + "/clip.mp4") || !has_region) {
      std::fprintf(stderr, "rendering %s\n", name.c_str());
      aw::synth::SynthOptions so;
      so.out_dir = dir;
      so.max_frames = o.max_frames;
      aw::EnsureOutputDir(dir);
      aw::synth::WriteSyntheticClip(aw::synth::LoadScenario(s.string()), so);
    }
    clips.push_back({name, dir + "/clip.mp4", dir});
  }
  const std::string real_dir = o.real_dir.empty() ? aw::AssetsDir() + "/clips/real" : o.real_dir;
  if (!o.no_real && fs::is_directory(real_dir, ec)) {
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(real_dir))
      if (fs::exists(e.path() / "clip.mp4") && fs::exists(e.path() / "gt.csv"))
        dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& d : dirs)
      if (wanted(d.filename().string()) || wanted("real"))
        clips.push_back({"real/" + d.filename().string(), (d / "clip.mp4").string(), d.string()});
  }
  if (clips.empty()) throw aw::Error(aw::ExitCode::kInputError, scen_dir + ": no clip to evaluate");
  aw::DetectEvalOptions opt;
  opt.match_iou = o.match_iou;
  opt.min_contrast_gl = o.min_contrast_gl;
  std::string table = kHeader;
  nlohmann::json all = nlohmann::json::array();
  for (const Clip& c : clips) {
    std::fprintf(stderr, "detect %s\n", c.name.c_str());
    const std::string a_dir = o.out + "/detect/" + c.name + "/adaptive";
    const std::string f_dir = o.out + "/detect/" + c.name + "/fixed";
    DetectBothModes(c.video, base, o.max_frames, a_dir, f_dir);
    const aw::DetectEvalResult a = aw::EvaluateDetections(c.gt_dir, a_dir, opt);
    const aw::DetectEvalResult f = aw::EvaluateDetections(c.gt_dir, f_dir, opt);
    aw::WriteFileAtomic(a_dir + "/eval_frames.csv", aw::FormatEvalFramesCsv(a.per_frame));
    aw::WriteFileAtomic(f_dir + "/eval_frames.csv", aw::FormatEvalFramesCsv(f.per_frame));
    table += TableRow(c.name, a, f);
    all.push_back({{"clip", c.name}, {"adaptive", a.ToJson()}, {"fixed", f.ToJson()}});
  }
  std::fputs(table.c_str(), stdout);
  aw::WriteFileAtomic(o.out + "/table.md", table);
  aw::WriteFileAtomic(o.json.empty() ? o.out + "/eval.json" : o.json, all.dump(2) + "\n");
  return 0;
}

int Run(const Opts& o) {
  if (o.suite) return RunSuite(o);
  if (o.gt.empty() || o.gt.size() != o.detections.size())
    throw aw::Error(aw::ExitCode::kUsage,
                    "eval-detect: give --suite, or as many --gt as --detections folders (" +
                        std::to_string(o.gt.size()) + " vs " + std::to_string(o.detections.size()) +
                        ")");
  if (!o.per_frame.empty() && o.per_frame.size() != o.gt.size())
    throw aw::Error(aw::ExitCode::kUsage,
                    "eval-detect: give one --per-frame file per --gt/--detections pair (" +
                        std::to_string(o.per_frame.size()) + " vs " + std::to_string(o.gt.size()) +
                        ")");
  aw::DetectEvalOptions opt;
  opt.match_iou = o.match_iou;
  opt.min_contrast_gl = o.min_contrast_gl;
  std::vector<aw::DetectEvalResult> results;
  (void)aw::cli::ResolveParams(o.params);  // a bad --params/--set is an error here too
  for (size_t i = 0; i < o.gt.size(); ++i) {
    results.push_back(aw::EvaluateDetections(o.gt[i], o.detections[i], opt));
    if (!o.per_frame.empty())
      aw::WriteFileAtomic(o.per_frame[i], aw::FormatEvalFramesCsv(results.back().per_frame));
  }
  if (results.size() == 1) {
    PrintOne(o.gt[0], o.detections[0], results[0]);
  } else {
    std::fputs(
        "| run | frames | recall>=3px | recall textured ground | recall contrasted "
        "| recall all | false/frame | H err whole image px mean / median / max "
        "| H err textured ground px mean / median / max | flagged |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n",
        stdout);
    for (size_t i = 0; i < results.size(); ++i) {
      const aw::DetectEvalResult& r = results[i];
      std::printf("| %s | %d | %s | %s | %s | %s | %.2f | %s | %s | %.2f |\n",
                  o.detections[i].c_str(), r.frames,
                  Fmt("%.3f", r.recall_min_size(), r.gt_objects_min_size > 0).c_str(),
                  Fmt("%.3f", r.recall_textured_ground(), r.gt_objects_textured > 0).c_str(),
                  Fmt("%.3f", r.recall_textured_contrasted(), r.gt_objects_contrasted > 0).c_str(),
                  Fmt("%.3f", r.recall(), r.gt_objects > 0).c_str(), r.false_per_frame(),
                  HErr(r, false).c_str(), HErr(r, true).c_str(), r.flagged_fraction);
    }
  }
  if (!o.json.empty()) {
    nlohmann::json j;
    if (results.size() == 1) {
      j = results[0].ToJson();
      j["gt"] = o.gt[0];
      j["detections_dir"] = o.detections[0];
    } else {
      j = nlohmann::json::array();
      for (size_t i = 0; i < results.size(); ++i) {
        nlohmann::json e = results[i].ToJson();
        e["gt"] = o.gt[i];
        e["detections_dir"] = o.detections[i];
        j.push_back(e);
      }
    }
    aw::WriteFileAtomic(o.json, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(35, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "eval-detect",
      "score detect output against ground truth, or (--suite) every scenario and real clip");
  sub->add_option("--gt", opts->gt,
                  "folder with gt.csv (and optionally gt_frames.csv); repeatable");
  sub->add_option("--detections", opts->detections,
                  "output folder of `aerowatch detect`, one per --gt");
  sub->add_option("--json", opts->json, "also write the metrics as JSON to this file");
  sub->add_option("--per-frame", opts->per_frame,
                  "write per-frame numbers (H error whole image / textured ground, inliers, "
                  "matches) as CSV to this file; one per --gt/--detections pair (--suite: "
                  "always written as eval_frames.csv beside each run)");
  sub->add_option("--match-iou", opts->match_iou, "extended-IoU match threshold")
      ->check(CLI::Range(0.01, 1.0));
  sub->add_option("--min-contrast", opts->min_contrast_gl,
                  "grey levels an object must stand out from what it hides (gt_frames.csv "
                  "contrast_gl_<id>) to count in the contrasted textured-ground recall")
      ->check(CLI::Range(0.0, 255.0));
  sub->add_flag("--suite", opts->suite,
                "render/reuse every bundled scenario, take every real clip, detect with the "
                "adaptive and the fixed threshold, print one table");
  sub->add_option("--out", opts->out, "--suite: working folder (scenes, detect, table.md)");
  sub->add_option("--scenario", opts->only,
                  "--suite: only these scenario or real clip names ('real' = all real clips)")
      ->take_all();
  sub->add_flag("--no-real", opts->no_real, "--suite: skip the real clips");
  sub->add_option("--real-dir", opts->real_dir,
                  "--suite: folder of real clips (default: clips/real of the assets)");
  sub->add_option("--frames", opts->max_frames,
                  "--suite: render and detect only the first N frames of each clip")
      ->check(aw::cli::AtLeast(0));
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
