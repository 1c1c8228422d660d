// `aerowatch explain-misses VIDEO --gt DIR --out DIR [--params F] [--set k=v]`: runs detection
// and says, for every ground-truth object-frame of at least 3x3 px, whether a detection matched
// it and if not why (the first stage that lost it): no homography, outside the valid region,
// below the threshold (split by whether the object moved against the ground at all), erased by
// the morphology, its blob dropped by the area bounds, or a blob there that does not match
// (merged with a neighbour or a fragment). Writes DIR/misses.csv (one row per object-frame;
// `contrast` is the box's mean grey level minus its surroundings' in the frame,
// `true_contrast_gl` the synthetic truth's contrast_gl_<id>, empty when unknown) and prints the
// count per cause (with the truth: how many of them are fainter than --min-contrast). A
// diagnostic for tuning the detection stage (issue 3).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/detect_eval.hpp"
#include "core/homography/homography.hpp"
#include "core/io/mot_io.hpp"
#include "core/pipeline/batch.hpp"
#include "core/video/video_source.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string video;
  std::string gt;
  std::string out;
  double match_iou = 0.2;
  double min_side_px = 3.0;
  double min_contrast_gl = aw::DetectEvalOptions{}.min_contrast_gl;
  aw::cli::ParamsOptions params;
};

// Relative motion below this (px per frame, against the ground) counts as "not moving".
constexpr double kStillPx = 0.5;

const char* const kCauses[] = {"matched",          "no_homography",    "outside_valid",
                               "below_thr_still",  "below_thr_moving", "erased_by_morphology",
                               "blob_area_bounds", "no_match_merged",  "no_match_other"};

int Run(const Opts& o) {
  const aw::Params params = aw::cli::ResolveParams(o.params);
  aw::EnsureOutputDir(o.out);
  std::map<int, std::vector<aw::MotRow>> gt;  // 0-based frame
  for (const aw::MotRow& r : aw::ReadMotCsv(o.gt + "/gt.csv"))
    if (r.conf != 0) gt[r.frame - 1].push_back(r);
  const std::string gf = o.gt + "/gt_frames.csv";
  const aw::GtFramesTruth gt_frames =
      std::filesystem::exists(gf) ? aw::ReadGtFramesTruth(gf) : aw::GtFramesTruth{};
  const std::map<int, cv::Matx33d>& truth = gt_frames.curr_from_prev;

  aw::VideoSourceOptions vopts;
  vopts.cache_frames = 4;
  aw::VideoSource source(o.video, vopts);
  aw::Pipeline pipeline(params);
  aw::BatchOutput out;
  aw::Frame frame;
  const auto read = [&](int, aw::DecodedFrame* f) {
    if (!source.Next(&frame)) return false;
    f->gray = frame.gray;
    f->time_s = frame.time_s;
    f->decode_error = frame.corrupt;
    return true;
  };
  std::string csv =
      "frame,id,x,y,w,h,cause,rel_motion_px,contrast,ring_std,peak_diff,threshold,raw_px,mask_px,"
      "best_iou,best_det_area,true_contrast_gl\n";
  long long counts[std::size(kCauses)] = {0};
  // Per cause, the object-frames whose true contrast is known and under o.min_contrast_gl.
  long long faint[std::size(kCauses)] = {0};
  std::map<int, cv::Point2d> prev_centre;  // id -> centre in the previous frame
  cv::Mat labels, stats, cents;
  aw::RunBatch(read, &pipeline, &out, [&](const aw::FrameResultPtr& r) {
    const int f = r->frame_index;
    std::map<int, cv::Point2d> centre_now;
    const auto it = gt.find(f);
    if (it == gt.end()) {
      prev_centre.clear();
      return;
    }
    const aw::DetectionFrame& d = r->detection;
    int n_labels = 0;
    if (d.ran) n_labels = cv::connectedComponentsWithStats(d.mask, labels, stats, cents, 8);
    (void)n_labels;
    for (const aw::MotRow& g : it->second) {
      const cv::Point2d c(g.x_px + g.w_px / 2, g.y_px + g.h_px / 2);
      centre_now[g.id] = c;
      if (g.w_px < o.min_side_px || g.h_px < o.min_side_px) continue;
      const cv::Rect2d box(g.x_px, g.y_px, g.w_px, g.h_px);
      double rel = -1;
      const auto pc = prev_centre.find(g.id);
      const auto th = truth.find(f);
      if (pc != prev_centre.end() && th != truth.end()) {
        const cv::Point2d p = aw::ApplyHomography(th->second, pc->second);
        rel = std::hypot(c.x - p.x, c.y - p.y);
      }
      const cv::Rect img(0, 0, r->gray.cols, r->gray.rows);
      const cv::Rect ib =
          cv::Rect(cvFloor(box.x), cvFloor(box.y), cvCeil(box.width) + 1, cvCeil(box.height) + 1) &
          img;
      const int m = static_cast<int>(std::max(4.0, std::max(box.width, box.height)));
      const cv::Rect ring = cv::Rect(ib.x - m, ib.y - m, ib.width + 2 * m, ib.height + 2 * m) & img;
      double contrast = 0, ring_std = 0;
      if (ib.area() > 0 && ring.area() > ib.area()) {
        cv::Mat rmask(ring.size(), CV_8U, cv::Scalar(255));
        rmask(cv::Rect(ib.x - ring.x, ib.y - ring.y, ib.width, ib.height)).setTo(0);
        cv::Scalar rm, rs;
        cv::meanStdDev(r->gray(ring), rm, rs, rmask);
        const double inner = cv::mean(r->gray(ib))[0];
        contrast = inner - rm[0];
        ring_std = rs[0];
      }
      int cause = 0;
      double peak = 0, best_iou = 0, best_area = 0;
      int raw_px = 0, mask_px = 0;
      // The search box: the object grown by 2 px (the previous-frame copy of a small mover
      // lies next to it).
      const cv::Rect sb = cv::Rect(ib.x - 2, ib.y - 2, ib.width + 4, ib.height + 4) & img;
      if (d.ran) {
        double mx = 0;
        cv::minMaxLoc(d.diff(sb), nullptr, &mx);
        peak = mx;
        raw_px = cv::countNonZero(d.mask_raw(sb));
        mask_px = cv::countNonZero(d.mask(sb));
        for (const aw::Detection& det : d.detections) {
          const double iou = aw::ExtendedIou(box, det.bbox_px);
          if (iou > best_iou) {
            best_iou = iou;
            best_area = det.area_px;
          }
        }
      }
      const cv::Point ci(std::clamp(cvRound(c.x), 0, img.width - 1),
                         std::clamp(cvRound(c.y), 0, img.height - 1));
      if (!d.ran) {
        cause = 1;
      } else if (best_iou >= o.match_iou) {
        cause = 0;
      } else if (d.valid.at<uchar>(ci) == 0) {
        cause = 2;
      } else if (raw_px == 0) {
        cause = rel >= 0 && rel < kStillPx ? 3 : 4;
      } else if (mask_px == 0) {
        cause = 5;
      } else {
        // A component under the box: kept as a detection or dropped by the area bounds?
        bool kept = false, dropped = false, big = false;
        for (int y = sb.y; y < sb.y + sb.height; ++y)
          for (int x = sb.x; x < sb.x + sb.width; ++x) {
            const int l = labels.at<int>(y, x);
            if (l <= 0) continue;
            const int a = stats.at<int>(l, cv::CC_STAT_AREA);
            const double bw = stats.at<int>(l, cv::CC_STAT_WIDTH),
                         bh = stats.at<int>(l, cv::CC_STAT_HEIGHT);
            if (a < params.detect.min_area_px || a > params.detect.max_area_px)
              dropped = true;
            else
              kept = true;
            if (bw * bh > 4 * std::max(100.0, box.area())) big = true;
          }
        cause = !kept && dropped ? 6 : big ? 7 : 8;
      }
      ++counts[cause];
      const auto tc = gt_frames.contrast_gl.find({f, g.id});
      char true_contrast[32] = "";
      if (tc != gt_frames.contrast_gl.end()) {
        std::snprintf(true_contrast, sizeof true_contrast, "%.2f", tc->second);
        if (tc->second < o.min_contrast_gl) ++faint[cause];
      }
      char line[512];
      std::snprintf(line, sizeof line,
                    "%d,%d,%.1f,%.1f,%.1f,%.1f,%s,%.3f,%.1f,%.1f,%.0f,%.1f,%d,%d,%.3f,%.0f,%s\n",
                    f + 1, g.id, g.x_px, g.y_px, g.w_px, g.h_px, kCauses[cause], rel, contrast,
                    ring_std, peak, d.threshold_used, raw_px, mask_px, best_iou, best_area,
                    true_contrast);
      csv += line;
    }
    prev_centre = centre_now;
  });
  aw::WriteFileAtomic(o.out + "/misses.csv", csv);
  long long total = 0;
  for (long long c : counts) total += c;
  std::printf("object-frames >= %.0fx%.0f px: %lld\n", o.min_side_px, o.min_side_px, total);
  if (gt_frames.has_contrast)
    std::printf("  (in brackets: of them, true contrast under %g grey levels)\n",
                o.min_contrast_gl);
  for (size_t i = 0; i < std::size(kCauses); ++i) {
    std::printf("  %-22s %6lld  %5.1f %%", kCauses[i], counts[i],
                total ? 100.0 * static_cast<double>(counts[i]) / static_cast<double>(total) : 0.0);
    if (gt_frames.has_contrast) std::printf("  (%lld)", faint[i]);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(36, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "explain-misses", "run detection and say why each ground-truth object-frame was missed");
  sub->add_option("video", opts->video, "input video")->required();
  sub->add_option("--gt", opts->gt, "folder with gt.csv (and optionally gt_frames.csv)")
      ->required();
  sub->add_option("--out", opts->out, "output folder (misses.csv)")->required();
  sub->add_option("--match-iou", opts->match_iou, "extended-IoU match threshold")
      ->check(CLI::Range(0.01, 1.0));
  sub->add_option("--min-side", opts->min_side_px, "smallest object side considered (px)")
      ->check(aw::cli::AtLeast(1));
  sub->add_option("--min-contrast", opts->min_contrast_gl,
                  "grey levels under which an object counts as faint in the summary (synthetic "
                  "clips: gt_frames.csv contrast_gl_<id>)")
      ->check(CLI::Range(0.0, 255.0));
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
