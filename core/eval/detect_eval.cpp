#include "core/eval/detect_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <limits>
#include <map>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/homography/homography.hpp"
#include "core/io/mot_io.hpp"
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

double GroundCornerError(const cv::Matx33d& a, const cv::Matx33d& b, cv::Size image,
                         const std::vector<double>& top_y_px) {
  const int n = static_cast<int>(top_y_px.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n < 2) return nan;
  const double bottom = image.height - 1.0;
  int first = -1, last = -1;
  for (int k = 0; k < n; ++k)
    if (top_y_px[static_cast<size_t>(k)] <= bottom) {
      if (first < 0) first = k;
      last = k;
    }
  if (first < 0) return nan;
  const auto col = [&](int k) { return static_cast<double>(k) * (image.width - 1.0) / (n - 1); };
  const cv::Point2d pts[4] = {{col(first), std::max(0.0, top_y_px[static_cast<size_t>(first)])},
                              {col(last), std::max(0.0, top_y_px[static_cast<size_t>(last)])},
                              {col(first), bottom},
                              {col(last), bottom}};
  double sum = 0;
  for (const auto& p : pts) {
    const cv::Point2d d = ApplyHomography(a, p) - ApplyHomography(b, p);
    sum += std::hypot(d.x, d.y);
  }
  return sum / 4.0;
}

std::string FormatEvalFramesCsv(const std::vector<FrameEval>& frames) {
  std::string out =
      "frame,homography_ok,inliers,corner_error_px,ground_corner_error_px,textured_fraction,"
      "gt_objects,matched,false_detections\n";
  const auto num = [](double v, const char* f) {
    if (!std::isfinite(v)) return std::string();
    char b[32];
    std::snprintf(b, sizeof b, f, v);
    return std::string(b);
  };
  for (const FrameEval& f : frames) {
    out += std::to_string(f.frame_index + 1) + "," + (f.homography_ok ? "1" : "0") + "," +
           std::to_string(f.inliers) + "," + num(f.corner_error_px, "%.4f") + "," +
           num(f.ground_corner_error_px, "%.4f") + "," + num(f.textured_fraction, "%.4f") + "," +
           std::to_string(f.gt_objects) + "," + std::to_string(f.matched) + "," +
           std::to_string(f.false_detections) + "\n";
  }
  return out;
}

namespace {

// Columns `<prefix><id>` of t: id -> column.
std::map<int, int> PerObjectColumns(const CsvTable& t, const std::string& prefix) {
  std::map<int, int> cols;
  for (size_t c = 0; c < t.header.size(); ++c) {
    const std::string& h = t.header[c];
    if (h.rfind(prefix, 0) != 0) continue;
    char* end = nullptr;
    const long id = std::strtol(h.c_str() + prefix.size(), &end, 10);
    if (end && *end == '\0') cols[static_cast<int>(id)] = static_cast<int>(c);
  }
  return cols;
}

}  // namespace

GtFramesTruth ReadGtFramesTruth(const std::string& path) {
  GtFramesTruth g;
  const CsvTable t = ParseCsvTable(ReadFileText(path), path);
  const int cf = t.Column("frame");
  if (cf < 0 || t.Column("h00") < 0)
    throw Error(ExitCode::kInputError, path + ": needs columns frame and h00..h22");
  static const char* const kNames[9] = {"h00", "h01", "h02", "h10", "h11",
                                        "h12", "h20", "h21", "h22"};
  int hc[9];
  for (int i = 0; i < 9; ++i) {
    hc[i] = t.Column(kNames[i]);
    if (hc[i] < 0) throw Error(ExitCode::kInputError, path + ": missing h columns");
  }
  std::vector<int> top_cols;
  for (int k = 0;; ++k) {
    const int c = t.Column("textured_top_y_px_" + std::to_string(k));
    if (c < 0) break;
    top_cols.push_back(c);
  }
  const int tf = t.Column("textured_fraction");
  const std::map<int, int> share_cols = PerObjectColumns(t, "ground_share_");
  const std::map<int, int> contrast_cols = PerObjectColumns(t, "contrast_gl_");
  g.has_contrast = !contrast_cols.empty();
  g.has_region = top_cols.size() >= 2 && tf >= 0;
  for (const auto& r : t.rows) {
    const int f = static_cast<int>(std::lround(r[static_cast<size_t>(cf)])) - 1;
    cv::Matx33d h;
    bool finite = true;
    for (int i = 0; i < 9; ++i) {
      h.val[i] = r[static_cast<size_t>(hc[i])];
      finite = finite && std::isfinite(h.val[i]);
    }
    if (finite) g.curr_from_prev[f] = h;
    if (g.has_region) {
      std::vector<double> top;
      for (int c : top_cols) top.push_back(r[static_cast<size_t>(c)]);
      g.textured_top_y_px[f] = top;
      g.textured_fraction[f] = r[static_cast<size_t>(tf)];
    }
    for (const auto& [id, c] : share_cols)
      if (std::isfinite(r[static_cast<size_t>(c)]))
        g.ground_share[{f, id}] = r[static_cast<size_t>(c)];
    for (const auto& [id, c] : contrast_cols)
      if (std::isfinite(r[static_cast<size_t>(c)]))
        g.contrast_gl[{f, id}] = r[static_cast<size_t>(c)];
  }
  return g;
}

ErrorStatsPx ErrorStatsPx::Of(std::vector<double> values_px) {
  ErrorStatsPx s;
  s.frames_compared = static_cast<int>(values_px.size());
  if (values_px.empty()) return s;
  double sum = 0;
  for (double e : values_px) sum += e;
  s.mean_px = sum / static_cast<double>(values_px.size());
  std::sort(values_px.begin(), values_px.end());
  s.median_px = values_px[values_px.size() / 2];
  s.max_px = values_px.back();
  return s;
}

void ErrorStatsPx::AddToJson(const std::string& prefix, nlohmann::json* j) const {
  const auto value = [&](double v) { return known() ? nlohmann::json(v) : nlohmann::json(); };
  (*j)[prefix + "_frames_compared"] = frames_compared;
  (*j)[prefix + "_error_mean_px"] = value(mean_px);
  (*j)[prefix + "_error_median_px"] = value(median_px);
  (*j)[prefix + "_error_max_px"] = value(max_px);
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
                      {"flagged_fraction", flagged_fraction},
                      {"fallback_fraction", fallback_fraction}};
  if (has_ground_truth_region) {
    j["gt_objects_textured_ground"] = gt_objects_textured;
    j["recall_textured_ground"] =
        gt_objects_textured ? nlohmann::json(recall_textured_ground()) : nlohmann::json();
  } else {
    j["recall_textured_ground"] = nullptr;
  }
  if (has_ground_truth_region && has_contrast) {
    j["min_contrast_gl"] = min_contrast_gl;
    j["gt_objects_textured_contrasted"] = gt_objects_contrasted;
    j["recall_textured_contrasted"] =
        gt_objects_contrasted ? nlohmann::json(recall_textured_contrasted()) : nlohmann::json();
    nlohmann::json bands = nlohmann::json::array();
    for (const ContrastBand& b : contrast_bands)
      bands.push_back(
          {{"min_gl", b.min_gl},
           {"max_gl", std::isfinite(b.max_gl) ? nlohmann::json(b.max_gl) : nlohmann::json()},
           {"objects", b.objects},
           {"matched", b.matched},
           {"recall", b.objects ? nlohmann::json(static_cast<double>(b.matched) / b.objects)
                                : nlohmann::json()}});
    j["contrast_bands"] = bands;
  } else {
    j["recall_textured_contrasted"] = nullptr;
  }
  if (has_true_homography) {
    homography_error.AddToJson("homography", &j);
  } else {
    j["homography_error_mean_px"] = nullptr;
  }
  if (has_true_homography && has_ground_truth_region) {
    ground_homography_error.AddToJson("ground_homography", &j);
  } else {
    j["ground_homography_error_mean_px"] = nullptr;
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

  const std::string gt_frames_path = gt_dir + "/gt_frames.csv";
  std::error_code ec;
  const bool has_gt_frames = std::filesystem::exists(gt_frames_path, ec);
  const GtFramesTruth truth = has_gt_frames ? ReadGtFramesTruth(gt_frames_path) : GtFramesTruth{};
  res.has_ground_truth_region = truth.has_region;
  res.has_contrast = truth.has_contrast;
  res.min_contrast_gl = opt.min_contrast_gl;
  if (res.has_contrast) {
    const size_t n = std::size(kContrastBandEdgesGl);
    for (size_t b = 0; b < n; ++b)
      res.contrast_bands.push_back(
          {kContrastBandEdgesGl[b],
           b + 1 < n ? kContrastBandEdgesGl[b + 1] : std::numeric_limits<double>::infinity()});
  }

  struct GtBox {
    int id;
    cv::Rect2d box;
  };
  std::map<int, std::vector<GtBox>> gt_by_frame;
  std::map<int, std::vector<cv::Rect2d>> det_by_frame;
  for (const MotRow& r : gt)
    if (r.conf != 0 && r.frame >= 1 && r.frame <= res.frames)
      gt_by_frame[r.frame - 1].push_back({r.id, cv::Rect2d(r.x_px, r.y_px, r.w_px, r.h_px)});
  for (const DetectionRow& d : dets) det_by_frame[d.frame_index].push_back(d.det.bbox_px);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  res.per_frame.resize(frames.size());
  for (int f = 0; f < res.frames; ++f) {
    FrameEval& fe = res.per_frame[static_cast<size_t>(f)];
    fe.frame_index = f;
    fe.corner_error_px = fe.ground_corner_error_px = fe.textured_fraction = nan;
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
        const double iou = ExtendedIou(g[gi].box, d[di], opt.min_area_px);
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
      fe.matched += gm[gi];
      const cv::Rect2d& b = g[gi].box;
      if (b.width >= opt.min_object_side_px && b.height >= opt.min_object_side_px) {
        ++res.gt_objects_min_size;
        res.gt_matched_min_size += gm[gi];
        const auto it = truth.ground_share.find({f, g[gi].id});
        if (it != truth.ground_share.end() && it->second >= opt.min_ground_share) {
          ++res.gt_objects_textured;
          res.gt_matched_textured += gm[gi];
          const auto c = truth.contrast_gl.find({f, g[gi].id});
          if (c != truth.contrast_gl.end()) {
            if (c->second >= opt.min_contrast_gl) {
              ++res.gt_objects_contrasted;
              res.gt_matched_contrasted += gm[gi];
            }
            size_t band = res.contrast_bands.size() - 1;
            while (band > 0 && c->second < res.contrast_bands[band].min_gl) --band;
            ++res.contrast_bands[band].objects;
            res.contrast_bands[band].matched += gm[gi];
          }
        }
      }
    }
    fe.gt_objects = static_cast<int>(g.size());
    for (size_t di = 0; di < d.size(); ++di) fe.false_detections += det_touches[di] ? 0 : 1;
    res.false_detections += fe.false_detections;
  }

  int flagged = 0, fallback = 0;
  for (const FrameRow& f : frames) {
    res.frames_with_homography += f.homography_ok ? 1 : 0;
    if (f.frame_index > 0 && !f.homography_ok) ++flagged;
    if (f.frame_index > 0 && !f.homography_ok && f.homography_fallback) ++fallback;
  }
  res.flagged_fraction = res.frames > 1 ? static_cast<double>(flagged) / (res.frames - 1) : 0;
  res.fallback_fraction = res.frames > 1 ? static_cast<double>(fallback) / (res.frames - 1) : 0;

  if (has_gt_frames) {
    const cv::Size size = ReadRunJsonFrameSize(run_dir + "/run.json");
    if (size.empty()) throw Error(ExitCode::kInputError, run_dir + "/run.json: no width/height");
    std::vector<double> errs, ground_errs;
    for (size_t i = 0; i < frames.size(); ++i) {
      const FrameRow& f = frames[i];
      FrameEval* fe = f.frame_index >= 0 && f.frame_index < res.frames
                          ? &res.per_frame[static_cast<size_t>(f.frame_index)]
                          : nullptr;
      if (fe) {
        fe->homography_ok = f.homography_ok;
        fe->inliers = f.inliers;
        const auto tf = truth.textured_fraction.find(f.frame_index - 1);
        if (tf != truth.textured_fraction.end()) fe->textured_fraction = tf->second;
      }
      if (f.frame_index == 0 || !f.homography_ok) continue;
      const auto it = truth.curr_from_prev.find(f.frame_index);
      if (it == truth.curr_from_prev.end()) continue;
      const double e = MeanCornerError(f.curr_from_prev, it->second, size);
      errs.push_back(e);
      if (fe) fe->corner_error_px = e;
      // The compared points lie in the previous frame: its textured region.
      const auto top = truth.textured_top_y_px.find(f.frame_index - 1);
      if (top == truth.textured_top_y_px.end()) continue;
      const double ge = GroundCornerError(f.curr_from_prev, it->second, size, top->second);
      if (!std::isfinite(ge)) continue;
      ground_errs.push_back(ge);
      if (fe) fe->ground_corner_error_px = ge;
    }
    res.has_true_homography = true;
    res.homography_error = ErrorStatsPx::Of(std::move(errs));
    res.ground_homography_error = ErrorStatsPx::Of(std::move(ground_errs));
  }
  return res;
}

}  // namespace aw
