// `aerowatch eval-tbd --gt DIR --detections DIR [--gt DIR --detections DIR ...] --out OUT
//  [--tbd-set tbd.key=value ...] [--json F]`: runs the track-before-detect channel (core/tbd) over
// each clip that `aerowatch detect` processed (the video GT_DIR/clip.mp4, else run.json's video;
// the rotation from the homographies in the detect folder's frames.csv), writes its candidates
// as a detect folder OUT/<n>/tbd (and the union of both channels' detections as OUT/<n>/union),
// and scores the frame-difference detections, the TBD candidates and their union with the same
// rules (core/eval/detect_eval.hpp): one row per clip, then the textured-ground recall by
// contrast band summed over all clips.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/detect_eval.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/tbd/tbd.hpp"
#include "core/video/video_source.hpp"
#include "src/command.hpp"

namespace {

namespace fs = std::filesystem;

struct Opts {
  std::vector<std::string> gt;
  std::vector<std::string> detections;
  std::string out;
  std::vector<std::string> tbd_set;
  std::string json;
  double match_iou = 0.2;
};

// "tbd.key=value" overrides over the defaults; every bad one is named, then Check().
aw::TbdParams ResolveTbd(const std::vector<std::string>& overrides) {
  aw::TbdParams p;
  std::vector<std::string> errors;
  for (const std::string& o : overrides) {
    const size_t eq = o.find('=');
    const std::string prefix = std::string(aw::TbdParams::kStage) + ".";
    if (eq == std::string::npos || o.rfind(prefix, 0) != 0) {
      errors.push_back("--tbd-set " + o + ": expected tbd.key=value");
      continue;
    }
    const std::string key = o.substr(prefix.size(), eq - prefix.size()), value = o.substr(eq + 1);
    bool found = false;
    for (const auto& f : aw::TbdParams::Fields()) {
      if (f.key != key) continue;
      found = true;
      double v = NAN;
      for (size_t i = 0; i < f.choices.size(); ++i)
        if (f.choices[i] == value) v = static_cast<double>(i);
      if (std::isnan(v)) {
        try {
          size_t used = 0;
          v = std::stod(value, &used);
          if (used != value.size()) v = NAN;
        } catch (const std::exception&) {
          v = NAN;
        }
      }
      if (!std::isfinite(v) || v < f.min || v > f.max)
        errors.push_back("--tbd-set " + o + ": value must be in " + std::to_string(f.min) + ".." +
                         std::to_string(f.max));
      else
        f.set(p, v);
    }
    if (!found) errors.push_back("--tbd-set " + o + ": unknown key tbd." + key);
  }
  p.Check(&errors);
  if (!errors.empty()) {
    std::string msg = "eval-tbd: bad parameters: " + errors[0];
    for (size_t i = 1; i < errors.size(); ++i) msg += "; " + errors[i];
    throw aw::Error(aw::ExitCode::kBadParams, msg);
  }
  return p;
}

struct ClipRun {
  double tbd_ms = 0;  // mean channel time per frame
  long long candidates = 0;
};

// Runs the channel over the clip with the detect folder's homographies; writes OUT/tbd and
// OUT/union as detect folders.
ClipRun RunChannel(const std::string& video, const std::string& det_dir, const aw::TbdParams& p,
                   const std::string& out) {
  const std::vector<aw::FrameRow> rows = aw::ReadFramesCsv(det_dir + "/frames.csv");
  const std::vector<aw::DetectionRow> fd = aw::ReadDetectionsCsv(det_dir + "/detections.csv");
  aw::VideoSourceOptions vopts;
  vopts.cache_frames = 4;
  aw::VideoSource source(video, vopts);
  const aw::VideoInfo& info = source.info();
  const cv::Size size(info.width_px, info.height_px);
  aw::TbdChannel channel;
  std::vector<aw::TbdCandidate> cands;
  std::vector<aw::DetectionRow> tbd_rows, union_rows;
  aw::Frame frame;
  ClipRun run;
  size_t next_fd = 0;
  double total_ms = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!source.Next(&frame)) break;
    if (frame.corrupt || frame.gray.empty()) {
      channel.Reset();
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    channel.Process(frame.gray, rows[i].curr_from_prev, rows[i].homography_ok, p, &cands);
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const int fi = rows[i].frame_index;
    while (next_fd < fd.size() && fd[next_fd].frame_index < fi) ++next_fd;
    for (; next_fd < fd.size() && fd[next_fd].frame_index == fi; ++next_fd)
      union_rows.push_back(fd[next_fd]);
    for (const aw::TbdCandidate& c : cands) {
      tbd_rows.push_back({fi, aw::ToDetection(c)});
      union_rows.push_back({fi, aw::ToDetection(c)});
    }
    run.candidates += static_cast<long long>(cands.size());
  }
  run.tbd_ms = rows.empty() ? 0 : total_ms / static_cast<double>(rows.size());
  for (const char* sub : {"tbd", "union"}) {
    const std::string dir = out + "/" + sub;
    aw::EnsureOutputDir(dir);
    aw::WriteDetectRun(dir, video, size, info.fps, rows,
                       std::string(sub) == "tbd" ? tbd_rows : union_rows);
  }
  return run;
}

std::string Recall(int matched, int objects) {
  if (objects <= 0) return "-";
  char b[48];
  std::snprintf(b, sizeof b, "%.3f (%d/%d)", static_cast<double>(matched) / objects, matched,
                objects);
  return b;
}

int Run(const Opts& o) {
  if (o.gt.empty() || o.gt.size() != o.detections.size())
    throw aw::Error(aw::ExitCode::kUsage, "eval-tbd: give as many --gt as --detections folders (" +
                                              std::to_string(o.gt.size()) + " vs " +
                                              std::to_string(o.detections.size()) + ")");
  for (size_t i = 0; i < o.gt.size(); ++i) {
    if (!fs::exists(o.gt[i] + "/gt.csv"))
      throw aw::Error(aw::ExitCode::kInputError, o.gt[i] + ": no gt.csv");
    if (!fs::exists(o.detections[i] + "/frames.csv"))
      throw aw::Error(aw::ExitCode::kInputError,
                      o.detections[i] + ": no frames.csv (not an `aerowatch detect` folder)");
  }
  const aw::TbdParams p = ResolveTbd(o.tbd_set);
  aw::EnsureOutputDir(o.out);
  aw::DetectEvalOptions opt;
  opt.match_iou = o.match_iou;
  const char* names[3] = {"frame difference", "tbd", "union"};
  std::vector<aw::ContrastBand> bands[3];
  std::printf(
      "| clip | channel | frames | recall textured ground | false/frame | tbd ms/frame |\n"
      "|---|---|---|---|---|---|\n");
  nlohmann::json all = nlohmann::json::array();
  for (size_t i = 0; i < o.gt.size(); ++i) {
    std::string video = o.gt[i] + "/clip.mp4";
    if (!fs::exists(video)) {
      const nlohmann::json run =
          nlohmann::json::parse(aw::ReadFileText(o.detections[i] + "/run.json"));
      video = run.value("video", std::string());
    }
    const std::string out = o.out + "/" + std::to_string(i + 1);
    std::fprintf(stderr, "tbd %s\n", o.gt[i].c_str());
    const ClipRun run = RunChannel(video, o.detections[i], p, out);
    const std::string dirs[3] = {o.detections[i], out + "/tbd", out + "/union"};
    nlohmann::json row = {{"gt", o.gt[i]}, {"tbd_ms_per_frame", run.tbd_ms}};
    for (int c = 0; c < 3; ++c) {
      const aw::DetectEvalResult r = aw::EvaluateDetections(o.gt[i], dirs[c], opt);
      if (bands[c].empty()) {
        bands[c] = r.contrast_bands;
      } else {
        for (size_t b = 0; b < r.contrast_bands.size() && b < bands[c].size(); ++b) {
          bands[c][b].objects += r.contrast_bands[b].objects;
          bands[c][b].matched += r.contrast_bands[b].matched;
        }
      }
      std::printf("| %s | %s | %d | %s | %.3f | %s |\n", o.gt[i].c_str(), names[c], r.frames,
                  Recall(r.gt_matched_textured, r.gt_objects_textured).c_str(), r.false_per_frame(),
                  c == 1 ? std::to_string(run.tbd_ms).c_str() : "");
      row[names[c]] = r.ToJson();
    }
    all.push_back(row);
  }
  std::printf("\nTextured-ground recall by contrast band (grey levels), all clips:\n\n| channel |");
  for (const aw::ContrastBand& b : bands[0]) {
    if (std::isfinite(b.max_gl))
      std::printf(" %.0f-%.0f |", b.min_gl, b.max_gl);
    else
      std::printf(" %.0f+ |", b.min_gl);
  }
  std::printf("\n|---|");
  for (size_t b = 0; b < bands[0].size(); ++b) std::printf("---|");
  std::printf("\n");
  for (int c = 0; c < 3; ++c) {
    std::printf("| %s |", names[c]);
    for (const aw::ContrastBand& b : bands[c])
      std::printf(" %s |", Recall(b.matched, b.objects).c_str());
    std::printf("\n");
  }
  if (!o.json.empty()) aw::WriteFileAtomic(o.json, all.dump(2) + "\n");
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(37, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "eval-tbd",
      "run the track-before-detect channel over detect runs and score it beside the frame "
      "difference");
  sub->add_option("--gt", opts->gt, "folder with gt.csv (and gt_frames.csv); repeatable")
      ->required();
  sub->add_option("--detections", opts->detections,
                  "output folder of `aerowatch detect` for that clip, one per --gt")
      ->required();
  sub->add_option("--out", opts->out, "working folder (OUT/<n>/tbd, OUT/<n>/union)")->required();
  sub->add_option("--tbd-set", opts->tbd_set, "tbd.key=value override (repeatable)");
  sub->add_option("--json", opts->json, "also write the metrics as JSON to this file");
  sub->add_option("--match-iou", opts->match_iou, "extended-IoU match threshold")
      ->check(CLI::Range(0.01, 1.0));
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
