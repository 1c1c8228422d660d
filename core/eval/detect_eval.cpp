#include "core/eval/detect_eval.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/mot_io.hpp"
#include "core/homography/homography.hpp"
#include "core/pipeline/detect_io.hpp"

namespace aw {
namespace {

cv::Rect2d Grow(const cv::Rect2d& r, double min_area) {
  const double area = r.width * r.height;
  if (area >= min_area) return r;
  double w = r.width, h = r.height;
  if (w <= 0 || h <= 0) {
    w = h = std::sqrt(min_area);
  } else {
    const double s = std::sqrt(min_area / area);
    w *= s;
    h *= s;
  }
  const double cx = r.x + r.width / 2, cy = r.y + r.height / 2;
  return {cx - w / 2, cy - h / 2, w, h};
}

}  // namespace

double ExtendedIou(const cv::Rect2d& a0, const cv::Rect2d& b0, double min_area) {
  const cv::Rect2d a = Grow(a0, min_area), b = Grow(b0, min_area);
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0;
}

nlohmann::json DetectEvalResult::ToJson() const {
  nlohmann::json j = {{"frames", frames},
                      {"gt_objects", gt_objects},
                      {"gt_matched", gt_matched},
                      {"recall", recall()},
                      {"gt_objects_min_size", gt_objects_min_size},
                      {"recall_min_size", recall_min_size()},
                      {"detections", detections},
                      {"false_detections", false_detections},
                      {"false_per_frame", false_per_frame()},
                      {"frames_with_homography", frames_with_homography},
                      {"flagged_fraction", flagged_fraction}};
  if (has_true_homography) {
    j["homography_frames_compared"] = homography_frames_compared;
    j["homography_error_mean_px"] = homography_error_mean_px;
    j["homography_error_median_px"] = homography_error_median_px;
    j["homography_error_max_px"] = homography_error_max_px;
  } else {
    j["homography_error_mean_px"] = nullptr;
  }
  return j;
}

DetectEvalResult EvaluateDetections(const std::string& gt_dir, const std::string& run_dir,
                                    const DetectEvalOptions& opt) {
  DetectEvalResult res;
  const std::vector<MotRow> gt = ReadMotCsv(gt_dir + "/gt.csv");
  const std::vector<FrameRow> frames = ReadFramesCsv(run_dir + "/frames.csv");
  const std::vector<DetectionRow> dets = ReadDetectionsCsv(run_dir + "/detections.csv");
  res.frames = static_cast<int>(frames.size());
  std::map<int, std::vector<cv::Rect2d>> gt_by_frame, det_by_frame;
  for (const MotRow& r : gt)
    if (r.conf != 0 && r.frame >= 1 && r.frame <= res.frames)
      gt_by_frame[r.frame - 1].emplace_back(r.x_px, r.y_px, r.w_px, r.h_px);
  for (const DetectionRow& d : dets) det_by_frame[d.frame_index].push_back(d.det.bbox_px);

  for (int f = 0; f < res.frames; ++f) {
    const auto& g = gt_by_frame[f];
    const auto& d = det_by_frame[f];
    res.detections += static_cast<int>(d.size());
    res.gt_objects += static_cast<int>(g.size());
    struct Pair {
      double iou;
      size_t gi, di;
    };
    std::vector<Pair> pairs;
    std::vector<char> det_touches(d.size(), 0);
    for (size_t gi = 0; gi < g.size(); ++gi)
      for (size_t di = 0; di < d.size(); ++di) {
        const double iou = ExtendedIou(g[gi], d[di], opt.min_area_px);
        if (iou >= opt.match_iou) {
          pairs.push_back({iou, gi, di});
          det_touches[di] = 1;
        }
      }
    std::sort(pairs.begin(), pairs.end(),
              [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
    std::vector<char> gm(g.size(), 0), dm(d.size(), 0);
    for (const Pair& p : pairs) {
      if (gm[p.gi] || dm[p.di]) continue;
      gm[p.gi] = dm[p.di] = 1;
    }
    for (size_t gi = 0; gi < g.size(); ++gi) {
      res.gt_matched += gm[gi];
      if (g[gi].width >= opt.min_object_side_px && g[gi].height >= opt.min_object_side_px) {
        ++res.gt_objects_min_size;
        res.gt_matched_min_size += gm[gi];
      }
    }
    for (size_t di = 0; di < d.size(); ++di) res.false_detections += det_touches[di] ? 0 : 1;
  }

  int flagged = 0;
  for (const FrameRow& f : frames) {
    res.frames_with_homography += f.homography_ok ? 1 : 0;
    if (f.frame_index > 0 && !f.homography_ok) ++flagged;
  }
  res.flagged_fraction = res.frames > 1 ? static_cast<double>(flagged) / (res.frames - 1) : 0;

  const std::string gt_frames_path = gt_dir + "/gt_frames.csv";
  std::error_code ec;
  if (std::filesystem::exists(gt_frames_path, ec)) {
    const nlohmann::json run = [&] {
      const std::string p = run_dir + "/run.json";
      try {
        return nlohmann::json::parse(ReadFileText(p));
      } catch (const nlohmann::json::exception& e) {
        throw Error(ExitCode::kInputError, p + ": " + e.what());
      }
    }();
    const cv::Size size(run.value("width", 0), run.value("height", 0));
    if (size.width <= 0 || size.height <= 0)
      throw Error(ExitCode::kInputError, run_dir + "/run.json: no width/height");
    const CsvTable t = ParseCsvTable(ReadFileText(gt_frames_path), gt_frames_path);
    const int cf = t.Column("frame"), ch = t.Column("h00");
    if (cf < 0 || ch < 0)
      throw Error(ExitCode::kInputError, gt_frames_path + ": needs columns frame and h00..h22");
    std::map<int, cv::Matx33d> truth;
    for (const auto& r : t.rows) {
      cv::Matx33d h;
      bool finite = true;
      for (int i = 0; i < 9; ++i) {
        static const char* const kNames[9] = {"h00", "h01", "h02", "h10", "h11",
                                              "h12", "h20", "h21", "h22"};
        const int c = t.Column(kNames[i]);
        if (c < 0) throw Error(ExitCode::kInputError, gt_frames_path + ": missing h columns");
        h.val[i] = r[static_cast<size_t>(c)];
        finite = finite && std::isfinite(h.val[i]);
      }
      if (finite) truth[static_cast<int>(r[static_cast<size_t>(cf)]) - 1] = h;
    }
    std::vector<double> errs;
    for (const FrameRow& f : frames) {
      if (f.frame_index == 0 || !f.homography_ok) continue;
      const auto it = truth.find(f.frame_index);
      if (it == truth.end()) continue;
      errs.push_back(MeanCornerError(f.curr_from_prev, it->second, size));
    }
    res.has_true_homography = true;
    res.homography_frames_compared = static_cast<int>(errs.size());
    if (!errs.empty()) {
      double sum = 0;
      for (double e : errs) sum += e;
      res.homography_error_mean_px = sum / static_cast<double>(errs.size());
      std::sort(errs.begin(), errs.end());
      res.homography_error_median_px = errs[errs.size() / 2];
      res.homography_error_max_px = errs.back();
    }
  }
  return res;
}

}  // namespace aw
