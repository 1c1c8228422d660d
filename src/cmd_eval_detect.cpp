// `aerowatch eval-detect --gt DIR --detections DIR [--json FILE]`: scores detect output
// against ground truth (see core/eval/detect_eval.hpp).
#include <cstdio>

#include "core/common/fs_util.hpp"
#include "core/eval/detect_eval.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string gt;
  std::string detections;
  std::string json;
  double match_iou = 0.2;
};

int Run(const Opts& o) {
  aw::DetectEvalOptions opt;
  opt.match_iou = o.match_iou;
  const aw::DetectEvalResult r = aw::EvaluateDetections(o.gt, o.detections, opt);
  std::printf("%-34s %s\n", "ground truth", o.gt.c_str());
  std::printf("%-34s %s\n", "detections", o.detections.c_str());
  std::printf("%-34s %d\n", "frames", r.frames);
  std::printf("%-34s %.3f (%d/%d)\n", "recall (extended IoU >= 0.2)", r.recall(), r.gt_matched,
              r.gt_objects);
  std::printf("%-34s %.3f (%d/%d)\n", "recall, objects >= 3x3 px", r.recall_min_size(),
              r.gt_matched_min_size, r.gt_objects_min_size);
  std::printf("%-34s %.3f (%d in all, %d detections)\n", "false detections per frame",
              r.false_per_frame(), r.false_detections, r.detections);
  std::printf("%-34s %.3f\n", "frames flagged (no homography)", r.flagged_fraction);
  if (r.has_true_homography && r.homography_frames_compared > 0)
    std::printf("%-34s mean %.3f, median %.3f, max %.3f (%d frames)\n",
                "homography corner error (px)", r.homography_error_mean_px,
                r.homography_error_median_px, r.homography_error_max_px,
                r.homography_frames_compared);
  else
    std::printf("%-34s %s\n", "homography corner error (px)", "n/a (no gt_frames.csv)");
  if (!o.json.empty()) {
    nlohmann::json j = r.ToJson();
    j["gt"] = o.gt;
    j["detections_dir"] = o.detections;
    aw::WriteFileAtomic(o.json, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(35, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("eval-detect", "score detect output against ground truth");
  sub->add_option("--gt", opts->gt, "folder with gt.csv (and optionally gt_frames.csv)")
      ->required();
  sub->add_option("--detections", opts->detections, "output folder of `aerowatch detect`")
      ->required();
  sub->add_option("--json", opts->json, "also write the metrics as JSON to this file");
  sub->add_option("--match-iou", opts->match_iou, "extended-IoU match threshold")
      ->check(CLI::Range(0.01, 1.0));
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
