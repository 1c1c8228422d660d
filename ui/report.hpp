// The headless report (`aerowatch report`, `aerowatch report-suite`): one pass of the pipeline
// and tracker over a clip, drawn with the analysis tool's own views (ui/report_views.hpp) into
// a render target, written as
//   DIR/index.html    one page: verdict, warnings with lead time and truth object, pictures
//                     (every image inlined: PNG for plots, JPEG for frames), glossary; only
//                     overlay.mp4 is beside it (<video>)
//   DIR/summary.json  the same numbers for machines (see WriteReport)
//   DIR/*.png, *.jpg  the images of the page
//   DIR/tracks.csv, DIR/events.json, DIR/frames.csv   exactly as `aerowatch track` writes them
//   DIR/overlay.mp4   with `video`: the clip with rectangles and the warning banner burned in
//   DIR/eval.json     with `gt_dir`: `aerowatch eval` of the run against that folder
//   DIR/compare/      with `compare` naming a parameter file: tracks.csv, events.json,
//                     frames.csv (and eval.json) of the run with those parameters
//
// The folder is written fresh: files of the report's own names (the list above, and the
// warning_frame_N / track_N_* / filmstrip_track_N images) that this run did not write are
// removed after it is written; any other file in the folder is left alone.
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
  // Warned tracks whose key frames and filmstrip are drawn, the first to end (the page and its
  // memory stay bounded on a clip of any length; the tables list every track).
  int max_warned_key_tracks = 24;
  // Distinct frames held at once for the key images of tracks still open (each keeps that
  // frame's pipeline images alive): past it, unwarned tracks give up their first and largest
  // frames, unshown and shortest-lived first. Bounds the report's memory on a clip of any length.
  int max_held_key_frames = 32;
  std::string title;  // page title ("" = the video's file name)
  // Run against run: "" = none; a parameter file (the clip is tracked again with it, into
  // DIR/compare/) or an earlier report folder of the same clip (its summary.json, tracks.csv,
  // events.json, frames.csv).
  std::string compare;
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
  // The input ended before the container said it would, or broke mid-clip: the report covers
  // the frames so far, says so on the page and in summary.json (input.complete = false), and
  // WriteReport throws aw::Error(kPartial) with `input_note` after writing it.
  bool complete = true;
  std::string input_note;
  // SourceNotes of the input (rotation, skipped or unreadable images): also in summary.json
  // (input.notes) and on the page.
  std::vector<std::string> notes;
  // With ReportOptions::compare: the other run's warnings and, with gt_dir, its evaluation.
  bool compared = false;
  int other_warnings = 0;
  bool other_has_eval = false;
  RunEvaluation other_eval;
};

// Writes the report. Every input is checked before the first frame, and nothing is written when
// one is bad: aw::Error kInputError naming the video (missing, unreadable), the ground-truth
// folder (not a folder, no gt.csv, a malformed gt.csv, gt_frames.csv or gt_objects.json) or the
// compare folder (not a report, another clip); kBadParams naming a compare parameter file;
// kNoDisplay from `make_target`, kOutputError for the folder. When the input is truncated or
// breaks mid-clip, the report of the frames so far is written and aw::Error(kPartial) (as
// `aerowatch track`) is thrown afterwards.
ReportOutcome WriteReport(const ReportOptions& opts, const TargetFactory& make_target,
                          const ReportProgress& progress = {});

// One row of the suite's index page.
struct SuiteEntry {
  std::string name;    // scenario name
  std::string report;  // its index.html, relative to the suite folder
  ReportOutcome outcome;
  SuiteScore score;
  SuiteScore other_score;  // with `compare`: the run with the compare parameters
};

// Every bundled scenario (core/eval/suite.hpp) rendered into out_dir/scenes/NAME (reused when
// present), its report in out_dir/NAME with the scene as ground truth, and out_dir/index.html
// comparing them (warned?, warning lead time, false warnings, MOTA). `only` limits the
// scenarios by name. `on_scenario` is told each name before its report starts. `compare` ("" =
// none): a parameter file, checked before any scenario (aw::Error kBadParams / kInputError);
// each report then compares with it and the index puts both runs' numbers side by side.
std::vector<SuiteEntry> WriteReportSuite(const std::string& out_dir, const Params& params,
                                         const std::string& params_source,
                                         const std::vector<std::string>& only,
                                         const TargetFactory& make_target,
                                         const std::function<void(const std::string&)>& on_scenario,
                                         const ReportProgress& progress = {},
                                         const std::string& compare = "");

// Helpers of the page, exposed for tests.
std::string Base64(const std::vector<unsigned char>& bytes);
std::string HtmlEscape(const std::string& s);

}  // namespace aw::ui
