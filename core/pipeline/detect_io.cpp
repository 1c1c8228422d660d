#include "core/pipeline/detect_io.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/common/read_file.hpp"

namespace aw {
namespace {

void Append(std::string* s, const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  *s += buf;
}

}  // namespace

FrameRow SummarizeFrame(const FrameResult& r) {
  FrameRow row;
  row.frame_index = r.frame_index;
  row.time_s = r.time_s;
  row.features = r.features.total();
  row.new_features = static_cast<int>(r.features.new_px.size());
  row.discarded_features = static_cast<int>(r.features.discarded.size());
  row.inliers = r.homography.inliers;
  row.homography_ok = r.homography.ok;
  row.homography_fallback = r.homography.fallback;
  row.flow_predicted = r.features.flow.predicted;
  row.flow_guided = r.features.flow.guided;
  row.flow_retried = r.features.flow.retried;
  row.status = r.homography.status;
  row.residual_px = r.homography.residual_px;
  row.detections = static_cast<int>(r.detection.detections.size());
  row.threshold = r.detection.threshold_used;
  row.decode_error = r.decode_error;
  row.curr_from_prev = r.homography.curr_from_prev;
  row.timings = r.timings;
  return row;
}

const char* const kFramesCsvHeader =
    "frame,time_s,features,new_features,discarded_features,inliers,homography_ok,"
    "homography_status,reprojection_error_px,detections,threshold,decode_error,"
    "h00,h01,h02,h10,h11,h12,h20,h21,h22,"
    "pyramid_ms,flow_ms,features_ms,homography_ms,warp_ms,difference_ms,threshold_ms,"
    "morphology_ms,blobs_ms,total_ms,raw_detections,homography_fallback,flow_predicted,"
    "flow_guided,flow_retried";

std::string FormatFrameRow(const FrameRow& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d,%.6f,%d,%d,%d,%d,%d,%d,%.4f,%d,%.3f,%d", r.frame_index + 1,
                r.time_s, r.features, r.new_features, r.discarded_features, r.inliers,
                r.homography_ok ? 1 : 0, static_cast<int>(r.status), r.residual_px, r.detections,
                r.threshold, r.decode_error ? 1 : 0);
  std::string s = buf;
  for (int i = 0; i < 9; ++i) Append(&s, ",%.10g", r.curr_from_prev.val[i]);
  const StageTimings& t = r.timings;
  for (double v :
       {t.pyramid_ms, t.flow_ms, t.features_ms, t.homography_ms, t.warp_ms, t.difference_ms,
        t.threshold_ms, t.morphology_ms, t.blobs_ms, t.FrameStageMs() + t.DetectionStageMs()})
    Append(&s, ",%.4f", v);
  s += ',';
  s += std::to_string(r.detections);  // raw_detections
  s += r.homography_fallback ? ",1" : ",0";
  s += r.flow_predicted ? ",1," : ",0,";
  s += std::to_string(r.flow_guided) + ',' + std::to_string(r.flow_retried);
  return s;
}

std::string FormatDetectionRows(int frame_index, const std::vector<Detection>& detections) {
  std::string s;
  for (const Detection& d : detections) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%d,%.0f,%.0f,%.0f,%.0f,%.0f,%.3f\n", frame_index + 1,
                  d.bbox_px.x, d.bbox_px.y, d.bbox_px.width, d.bbox_px.height, d.area_px,
                  d.mean_diff);
    s += buf;
  }
  return s;
}

namespace {
constexpr const char* kDetectionsCsvHeader = "frame,x,y,w,h,area,mean_diff\n";
}  // namespace

const char* const kWeakDetectionsCsv = "weak_detections.csv";
const char* const kTbdDetectionsCsv = "tbd_detections.csv";

std::string FormatFramesCsv(const std::vector<FrameRow>& rows) {
  std::string s = std::string(kFramesCsvHeader) + "\n";
  for (const FrameRow& r : rows) {
    s += FormatFrameRow(r);
    s += '\n';
  }
  return s;
}

std::string FormatDetectionsCsv(const std::vector<DetectionRow>& rows) {
  std::string s = kDetectionsCsvHeader;
  std::vector<Detection> one(1);
  for (const DetectionRow& r : rows) {
    one[0] = r.det;
    s += FormatDetectionRows(r.frame_index, one);
  }
  return s;
}

namespace {
int Need(const CsvTable& t, const std::string& col, const std::string& path) {
  const int c = t.Column(col);
  if (c < 0) throw Error(ExitCode::kInputError, path + ": no column '" + col + "'");
  return c;
}

// Frame numbers in a detect folder: 1-based, at most this (a day at 1000 fps).
constexpr double kMaxFrameNumber = 1e8;

[[noreturn]] void BadCell(const std::string& path, const CsvTable& t, size_t row,
                          const std::string& what) {
  throw Error(ExitCode::kInputError,
              path + ":" + std::to_string(t.line_numbers[row]) + ": " + what);
}

// Cell `col` of row `row` as an integer in lo..hi; throws naming the file, line and column.
int IntCell(const std::string& path, const CsvTable& t, size_t row, int col, double lo, double hi) {
  const double v = t.rows[row][static_cast<size_t>(col)];
  const std::string& name = t.header[static_cast<size_t>(col)];
  if (std::isnan(v)) BadCell(path, t, row, name + " is empty or NaN");
  if (!(v >= lo && v <= hi) || v != std::floor(v)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    BadCell(path, t, row,
            name + " must be an integer in " + std::to_string(static_cast<long long>(lo)) + ".." +
                std::to_string(static_cast<long long>(hi)) + ", got " + buf);
  }
  return static_cast<int>(v);
}
}  // namespace

std::vector<FrameRow> ReadFramesCsv(const std::string& path) {
  const CsvTable t = ParseCsvTable(ReadInputFile(path, kTableFileMaxBytes), path);
  const int cf = Need(t, "frame", path), cok = Need(t, "homography_ok", path);
  const int cdet = Need(t, "detections", path);
  const int ch = t.Column("h00"), cerr = t.Column("reprojection_error_px");
  const int cin = t.Column("inliers");
  const int cfb = t.Column("homography_fallback");  // absent before the fallback existed
  const int cfp = t.Column("flow_predicted");       // the flow_* columns: absent before
  const int cfg = t.Column("flow_guided");          // guided flow existed
  const int cfr = t.Column("flow_retried");
  const int ct = t.Column("time_s");
  std::vector<FrameRow> rows;
  for (size_t row = 0; row < t.rows.size(); ++row) {
    const std::vector<double>& r = t.rows[row];
    FrameRow f;
    // Frames strictly ascending, times finite and strictly increasing (a frame rate follows).
    f.frame_index = IntCell(path, t, row, cf, 1, kMaxFrameNumber) - 1;
    if (!rows.empty() && f.frame_index <= rows.back().frame_index)
      BadCell(path, t, row,
              "frame " + std::to_string(f.frame_index + 1) + " does not follow frame " +
                  std::to_string(rows.back().frame_index + 1) + " (frames must ascend)");
    if (ct >= 0) {
      f.time_s = r[static_cast<size_t>(ct)];
      if (std::isnan(f.time_s)) BadCell(path, t, row, "time_s is empty or NaN");
      if (!std::isfinite(f.time_s) || f.time_s < 0)
        BadCell(path, t, row, "time_s must be a finite time >= 0 s");
      if (!rows.empty() && !(f.time_s > rows.back().time_s))
        BadCell(path, t, row, "time_s does not increase (frame times must ascend)");
    }
    f.homography_ok = IntCell(path, t, row, cok, 0, 1) != 0;
    f.detections = IntCell(path, t, row, cdet, 0, 1e9);
    if (ch >= 0 && ch + 8 < static_cast<int>(r.size()))
      for (int i = 0; i < 9; ++i) f.curr_from_prev.val[i] = r[static_cast<size_t>(ch + i)];
    if (cerr >= 0) f.residual_px = r[static_cast<size_t>(cerr)];
    if (cin >= 0) f.inliers = IntCell(path, t, row, cin, 0, 1e9);
    f.homography_fallback = cfb >= 0 && r[static_cast<size_t>(cfb)] == 1;
    f.flow_predicted = cfp >= 0 && r[static_cast<size_t>(cfp)] == 1;
    if (cfg >= 0 && std::isfinite(r[static_cast<size_t>(cfg)]))
      f.flow_guided = IntCell(path, t, row, cfg, 0, 1e9);
    if (cfr >= 0 && std::isfinite(r[static_cast<size_t>(cfr)]))
      f.flow_retried = IntCell(path, t, row, cfr, 0, 1e9);
    rows.push_back(f);
  }
  return rows;
}

std::vector<DetectionRow> ReadDetectionsCsv(const std::string& path) {
  const CsvTable t = ParseCsvTable(ReadInputFile(path, kTableFileMaxBytes), path);
  const int cf = Need(t, "frame", path), cx = Need(t, "x", path), cy = Need(t, "y", path);
  const int cw = Need(t, "w", path), chh = Need(t, "h", path);
  const int ca = t.Column("area"), cm = t.Column("mean_diff");
  std::vector<DetectionRow> rows;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::vector<double>& r = t.rows[i];
    DetectionRow d;
    d.frame_index = IntCell(path, t, i, cf, 1, kMaxFrameNumber) - 1;
    for (const int c : {cx, cy, cw, chh})
      if (!std::isfinite(r[static_cast<size_t>(c)]))
        BadCell(path, t, i, t.header[static_cast<size_t>(c)] + " must be a finite number");
    if (r[static_cast<size_t>(cw)] < 0 || r[static_cast<size_t>(chh)] < 0)
      BadCell(path, t, i, "negative box size");
    d.det.bbox_px = cv::Rect2d(r[static_cast<size_t>(cx)], r[static_cast<size_t>(cy)],
                               r[static_cast<size_t>(cw)], r[static_cast<size_t>(chh)]);
    d.det.centroid_px = (d.det.bbox_px.tl() + d.det.bbox_px.br()) * 0.5;
    if (ca >= 0) d.det.area_px = r[static_cast<size_t>(ca)];
    if (cm >= 0) d.det.mean_diff = r[static_cast<size_t>(cm)];
    rows.push_back(d);
  }
  return rows;
}

namespace {
void WritePng(const std::string& path, const cv::Mat& img) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf))
    throw Error(ExitCode::kOutputError, path + ": PNG encoding failed");
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}
}  // namespace

void DumpFrameStages(const FrameResult& r, const std::string& dir) {
  EnsureOutputDir(dir);
  char prefix[64];
  std::snprintf(prefix, sizeof prefix, "/frame_%06d_", r.frame_index + 1);
  const std::string base = dir + prefix;
  if (r.gray.empty()) return;
  cv::Mat color;
  cv::cvtColor(r.gray, color, cv::COLOR_GRAY2BGR);
  cv::Mat feat = color.clone();
  const cv::Scalar kept(255, 255, 0), green(0, 255, 0), red(0, 0, 255);
  for (size_t i = 0; i < r.features.kept_curr_px.size(); ++i) {
    cv::line(feat, r.features.kept_prev_px[i], r.features.kept_curr_px[i], kept, 1, cv::LINE_AA);
    cv::circle(feat, r.features.kept_curr_px[i], 3, kept, 1, cv::LINE_AA);
  }
  for (const auto& p : r.features.new_px) cv::circle(feat, p, 3, green, 1, cv::LINE_AA);
  for (const auto& d : r.features.discarded) cv::circle(feat, d.curr_px, 3, red, 1, cv::LINE_AA);
  WritePng(base + "features.png", feat);
  if (r.detection.ran) {
    cv::Mat heat, scaled;
    // Stretch so the threshold sits at mid-scale; the colour map shows how far above it is.
    const double s = r.detection.threshold_used > 0 ? 128.0 / r.detection.threshold_used : 1.0;
    r.detection.diff.convertTo(scaled, CV_8U, s);
    cv::applyColorMap(scaled, heat, cv::COLORMAP_INFERNO);
    WritePng(base + "difference.png", heat);
    WritePng(base + "mask_raw.png", r.detection.mask_raw);
    WritePng(base + "mask.png", r.detection.mask);
  }
  cv::Mat det = color.clone();
  for (const Detection& d : r.detection.detections) cv::rectangle(det, cv::Rect(d.bbox_px), red, 1);
  if (!r.homography.ok)
    cv::putText(det,
                (r.homography.fallback ? "fallback: " : "no homography: ") + r.homography.reason,
                {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, red, 1, cv::LINE_AA);
  WritePng(base + "detections.png", det);
}

namespace {
std::string RunJson(const std::string& video, cv::Size size, double fps, long long frames) {
  const nlohmann::json run = {{"video", video},
                              {"width", size.width},
                              {"height", size.height},
                              {"fps", fps},
                              {"frames", frames}};
  return run.dump(2) + "\n";
}
// A detect folder written without the channel holds no tbd_detections.csv: a previous run's
// candidates are not this run's.
void RemoveTbdCandidates(const std::string& dir) {
  std::error_code ec;
  std::filesystem::remove(dir + "/" + kTbdDetectionsCsv, ec);
}

}  // namespace

DetectRunWriter::DetectRunWriter(const std::string& dir, const std::string& video, cv::Size size,
                                 double fps, bool with_tbd)
    : dir_(dir),
      video_(video),
      size_(size),
      fps_(fps),
      frames_csv_(std::make_unique<AtomicFileWriter>(dir + "/frames.csv")),
      detections_csv_(std::make_unique<AtomicFileWriter>(dir + "/detections.csv")),
      weak_csv_(std::make_unique<AtomicFileWriter>(dir + "/" + kWeakDetectionsCsv)) {
  frames_csv_->Append(kFramesCsvHeader);
  frames_csv_->Append("\n");
  detections_csv_->Append(kDetectionsCsvHeader);
  weak_csv_->Append(kDetectionsCsvHeader);
  if (with_tbd) {
    tbd_csv_ = std::make_unique<AtomicFileWriter>(dir + "/" + kTbdDetectionsCsv);
    tbd_csv_->Append(kDetectionsCsvHeader);
  }
}

DetectRunWriter::~DetectRunWriter() = default;

void DetectRunWriter::Add(const FrameRow& row, const std::vector<Detection>& detections,
                          const std::vector<Detection>& weak, const std::vector<Detection>& tbd) {
  frames_csv_->Append(FormatFrameRow(row) + "\n");
  if (!detections.empty())
    detections_csv_->Append(FormatDetectionRows(row.frame_index, detections));
  if (!weak.empty()) weak_csv_->Append(FormatDetectionRows(row.frame_index, weak));
  if (tbd_csv_ && !tbd.empty()) tbd_csv_->Append(FormatDetectionRows(row.frame_index, tbd));
  ++frames_;
  detections_ += static_cast<long long>(detections.size());
  homography_ok_ += row.homography_ok ? 1 : 0;
}

bool DetectRunWriter::writable() const {
  return !frames_csv_->aborted() && !detections_csv_->aborted() && !weak_csv_->aborted() &&
         !(tbd_csv_ && tbd_csv_->aborted());
}

void DetectRunWriter::Commit() {
  AtomicFileWriter run(dir_ + "/run.json");
  run.Append(RunJson(video_, size_, fps_, frames_));
  CommitAll({&run, frames_csv_.get(), detections_csv_.get(), weak_csv_.get(), tbd_csv_.get()});
  if (!tbd_csv_) RemoveTbdCandidates(dir_);
}

cv::Size ReadRunJsonFrameSize(const std::string& path) {
  nlohmann::json run;
  try {
    const std::string text = ReadInputFile(path, kJsonFileMaxBytes);
    RejectNulBytes(text, path);
    run = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ExitCode::kInputError, path + ": " + e.what());
  }
  const auto dim = [&](const char* key) {
    const auto it = run.find(key);
    if (it == run.end()) return 0;
    if (!it->is_number_integer() || it->get<long long>() <= 0 || it->get<long long>() > 1 << 16)
      throw Error(ExitCode::kInputError, path + ": " + key + " is not a frame size in px");
    return it->get<int>();
  };
  const cv::Size size(dim("width"), dim("height"));
  return size.width > 0 && size.height > 0 ? size : cv::Size();
}

void WriteDetectRun(const std::string& dir, const std::string& video, cv::Size size, double fps,
                    const std::vector<FrameRow>& frames,
                    const std::vector<DetectionRow>& detections,
                    const std::vector<DetectionRow>& weak, const std::vector<DetectionRow>* tbd) {
  WriteFileAtomic(dir + "/run.json",
                  RunJson(video, size, fps, static_cast<long long>(frames.size())));
  WriteFileAtomic(dir + "/frames.csv", FormatFramesCsv(frames));
  WriteFileAtomic(dir + "/detections.csv", FormatDetectionsCsv(detections));
  WriteFileAtomic(dir + "/" + kWeakDetectionsCsv, FormatDetectionsCsv(weak));
  if (tbd)
    WriteFileAtomic(dir + "/" + kTbdDetectionsCsv, FormatDetectionsCsv(*tbd));
  else
    RemoveTbdCandidates(dir);
}

}  // namespace aw
