// The headless report (`aerowatch report`, `aerowatch report-suite`): one pass of the pipeline
// and tracker over a clip, drawn with the analysis tool's own views (ui/report_views.hpp) into
// a render target, written as
//   DIR/index.html    one self-contained page (every image inlined as base64 PNG)
//   DIR/summary.json  the same numbers for machines (see WriteReport)
//   DIR/*.png         the images of the page
//   DIR/tracks.csv, DIR/events.json, DIR/frames.csv   exactly as `aerowatch track` writes them
//   DIR/overlay.mp4   with `video`: the clip with rectangles and the warning banner burned in
//   DIR/eval.json     with `gt_dir`: `aerowatch eval` of the run against that folder
//
// Memory is bounded by the pages, not the clip: per frame only the small rows `track` keeps,
// the timeline marks and each track's probability series are held; the frames a page shows
// are kept only while their track is alive (key frames) or drawn at once (warning strips,
// contact sheet, overlay video).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/eval/suite.hpp"
#include "core/params/params.hpp"
#include "ui/render_target.hpp"

namespace aw::ui {

// Makes the render target once the clip size is known (framebuffer `size`). Throws
// aw::Error(kNoDisplay) when it cannot (the CLI passes an OsmesaTarget factory).
using TargetFactory = std::function<std::unique_ptr<RenderTarget>(cv::Size size)>;
// (done, total) frames of the pipeline pass; total 0 when unknown.
using ReportProgress = std::function<void(long long done, long long total)>;

struct ReportOptions {
  std::string video;
  std::string out_dir;
  Params params;
  std::string params_source = "defaults";  // how the parameters were given (for the page)
  std::string gt_dir;                      // ground-truth folder (gt.csv, ...); "" = none
  bool write_video = false;                // DIR/overlay.mp4
  int every = 0;                           // contact sheet: every Nth frame (0 = ~24 cells)
  std::string title;                       // page title ("" = the video's file name)
};

struct ReportOutcome {
  std::string index_html;  // path of DIR/index.html
  int frames = 0;
  int tracks = 0;    // tracks shown on the page (notable: warned or confirmed >= 10 frames)
  int warnings = 0;  // warning events (events.json)
  bool has_eval = false;
  RunEvaluation eval;  // with gt_dir
  size_t html_bytes = 0;
  double pass_s = 0;   // pipeline + tracker + drawing during the pass, wall clock
  double total_s = 0;  // whole report, wall clock
};

// Writes the report. Throws aw::Error: kInputError naming the video (missing, unreadable; then
// nothing is written), kNoDisplay from `make_target`, kOutputError for the folder. When the
// input breaks mid-clip, the report of the frames so far is written and
// aw::Error(kPartial) is thrown afterwards.
ReportOutcome WriteReport(const ReportOptions& opts, const TargetFactory& make_target,
                          const ReportProgress& progress = {});

// One row of the suite's index page.
struct SuiteEntry {
  std::string name;    // scenario name
  std::string report;  // its index.html, relative to the suite folder
  ReportOutcome outcome;
  SuiteScore score;
};

// Every bundled scenario (core/eval/suite.hpp) rendered into out_dir/scenes/NAME (reused when
// present), its report in out_dir/NAME with the scene as ground truth, and out_dir/index.html
// comparing them (warned?, warning lead time, false warnings, MOTA). `only` limits the
// scenarios by name. `on_scenario` is told each name before its report starts.
std::vector<SuiteEntry> WriteReportSuite(const std::string& out_dir, const Params& params,
                                         const std::string& params_source,
                                         const std::vector<std::string>& only,
                                         const TargetFactory& make_target,
                                         const std::function<void(const std::string&)>& on_scenario,
                                         const ReportProgress& progress = {});

// Helpers of the page, exposed for tests.
std::string Base64(const std::vector<unsigned char>& bytes);
std::string HtmlEscape(const std::string& s);

}  // namespace aw::ui
