// The panels of the analysis tool. Each is a function of (results, UI state) that draws with
// ImGui and emits commands; none changes state. One file per panel (ui/panel_*.cpp).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/eval/clip_truth.hpp"
#include "core/track/track_frame.hpp"
#include "ui/commands.hpp"
#include "ui/render_target.hpp"
#include "ui/session.hpp"
#include "ui/sweep_view.hpp"

namespace aw::ui {

// Uploads a panel's images once per (slot, ShownFrame serial) and hands out ImGui texture ids.
class TextureCache {
 public:
  enum Slot { kFrame = 0, kHeat, kMaskRaw, kMask, kTbdResponse, kTbdStatistic, kSlotCount };
  explicit TextureCache(RenderTarget* target) : target_(target) {}
  ~TextureCache();
  TextureCache(const TextureCache&) = delete;
  TextureCache& operator=(const TextureCache&) = delete;
  // The texture of `image` for `slot`. Uploads only when the slot last showed another image:
  // the cache holds a reference to each image it uploaded (published images are never written
  // while referenced), so the same buffer means the same pixels; a result that reran only the
  // detection stage re-uploads the masks and the heat map, not the frame. `serial` (the
  // ShownFrame's) is kept for callers; it no longer forces an upload. Null for an empty image.
  const Texture* Get(Slot slot, std::uint64_t serial, const cv::Mat& image, TextureFormat format);
  int uploads() const { return uploads_; }  // textures uploaded so far (for tests, benchmarks)

 private:
  RenderTarget* target_;
  Texture textures_[kSlotCount];
  cv::Mat held_[kSlotCount];
  TextureFormat formats_[kSlotCount] = {};
  int uploads_ = 0;
};

// What every panel reads this frame.
struct ViewInput {
  const UiState* state = nullptr;
  const ShownFrame* frame = nullptr;  // the newest result on hand (null before the first)
  bool stale = false;  // `frame` is not the current frame under the current parameters
  bool busy = false;   // the worker is computing
  const std::vector<FrameSummary>* summaries = nullptr;  // the worker's own marks
  const ClipHistory* history = nullptr;             // whole-clip pass (tracks, marks); null if none
  bool history_stale = false;                       // made with other parameters, or not finished
  const std::vector<TruthObject>* truth = nullptr;  // ground truth of the shown frame, or null
  std::string error;                                // last worker error, one line
  double playback_fps = 0;  // frames put on screen per second of playback (0 = not measured)
  // A/B: whether parameters are pinned as A, and A against the current pass (B) as lines
  // (FormatTrackDiff; null while B's pass runs).
  bool ab_pinned = false;
  const std::string* ab_text = nullptr;
  // The split A/B view (state->split_ab, A pinned): A's tracker output for the shown frame
  // (null when A has none for it) and the parameter hashes the two views are labelled with.
  const TrackFrame* ab_a_tracks = nullptr;
  std::string ab_a_hash, ab_b_hash;
  // The export path field's buffer (null: no field) and the names an empty field exports to.
  char* export_path = nullptr;
  size_t export_path_size = 0;
  std::string export_png_default, export_tracks_default;
  // The open sweep folder (null: none) and the parameter set its encounter list shows.
  const SweepView* sweep = nullptr;
  int sweep_set = 0;
};

// What the viewport measured while drawing (for the status bar and for tests).
struct ViewportReadout {
  ImVec2 canvas_min, canvas_max;  // screen rectangle of the (left) view
  // The right view's screen rectangle beside it (side by side, split A/B; both 0 with one view)
  // and the views' common image -> screen mapping (they are linked).
  ImVec2 right_min, right_max;
  float zoom = 1, center_x_px = 0, center_y_px = 0;
  // Screen position of image pixel centre (x, y) in the left (or the right) view.
  ImVec2 ImageToScreen(float x, float y, bool right = false) const {
    const ImVec2 a = right ? right_min : canvas_min, b = right ? right_max : canvas_max;
    return ImVec2(a.x + (b.x - a.x) * 0.5f + (x - center_x_px) * zoom,
                  a.y + (b.y - a.y) * 0.5f + (y - center_y_px) * zoom);
  }
  bool hovered = false;
  int pixel_x = -1, pixel_y = -1;  // image pixel under the cursor
  int gray = -1, diff = -1, mask = -1;
  // The tbd grids' values at the cell under the cursor (NaN without them).
  double tbd_response_gl = std::numeric_limits<double>::quiet_NaN();
  double tbd_statistic = std::numeric_limits<double>::quiet_NaN();
  // Screen rectangles of the track labels drawn (min, max), for tests: they never overlap.
  std::vector<std::pair<ImVec2, ImVec2>> track_labels;
};

// Frame with zoom/pan, layers, banner; `out` gets the cursor readout.
void DrawViewport(const ViewInput& in, TextureCache* textures, CommandQueue* cmds,
                  ViewportReadout* out);
// Layer toggles and opacities, side-by-side choice.
void DrawLayersPanel(const ViewInput& in, CommandQueue* cmds);
// Transport buttons, frame slider, timeline strip (detections, warnings, no-homography frames).
void DrawScrubber(const ViewInput& in, CommandQueue* cmds);

// Text fields of the parameters panel that persist between frames.
struct ParamsPanelMemory {
  char path[512] = "params.json";
  char search[64] = "";  // the search box: rows whose key contains it (any case); "" = all
  std::vector<std::string> rows_drawn;  // keys of the rows the last draw showed (for tests)
  // The bundled presets (name, path), read on first draw.
  std::vector<std::pair<std::string, std::string>> presets;
  bool presets_listed = false;
};
void DrawParamsPanel(const ViewInput& in, ParamsPanelMemory* mem, CommandQueue* cmds);

// Tracks table and the probability-against-frame plot (paper Fig. 8).
void DrawTracksPanel(const ViewInput& in, CommandQueue* cmds);
// The tracks table's order: warned tracks first (earliest warning first), then the longest;
// then, for column 0..kTrackColumns-1 (id, first, last, age, growth, p max, tau s, warned;
// -1 = none), stably by that column, ascending or not, unknown values (no tau, no warning) last.
inline constexpr int kTrackColumns = 8;
void SortTrackRows(std::vector<const TrackSummary*>* rows, int column, bool ascending);
// Per track against frame, the probability the warning decision thresholds (the paper's approach
// probability, or the collision decision's p_warn) with that threshold dashed; a click seeks.
void DrawProbabilityPlot(const ViewInput& in, ImVec2 size, CommandQueue* cmds);
// The 1-based frame numbers the probability plot labels under its x axis (`plot_w_px` wide over
// frame_count frames, labels at least `min_gap_px` apart): frame 1, the multiples of a round step
// (1, 2 or 5 x 10^n frames), and always the clip's last frame (a multiple too close to it is
// dropped). Empty for no frames.
std::vector<int> FrameAxisTicks(int frame_count, float plot_w_px, float min_gap_px);

// What the Sweep tab drew (for tests): each plotted parameter set's point and each listed
// encounter's row, in screen coordinates.
struct SweepPanelReadout {
  std::vector<std::pair<size_t, ImVec2>> points;  // (param set, centre)
  std::vector<std::pair<size_t, ImVec2>> rows;    // (clip, a point inside its row)
};
// The Sweep tab: the open sweep's parameter sets on median lead against false alerts per hour
// (Pareto front in red; a click applies a set), their table (a click lists a set's results), and
// the encounters under the listed set, worst first (a double-click opens the clip with that
// set's parameters). Without a sweep: how to open one.
void DrawSweepPanel(const ViewInput& in, CommandQueue* cmds, SweepPanelReadout* out);

// Homography, inliers, residual, features per quadrant, stage timings of the shown frame.
void DrawInspector(const ViewInput& in);
// The inspector's one line on how the frame's flow was searched (features.lk_guide_features):
// from the guides' prediction, or in full and why.
std::string FlowSummary(const FeatureFrame& features);
// The inspector's line on one ground-truth object of the frame: its id, size, contrast and
// textured-ground share when the clip's truth has them, and whether a detection matches it
// (extended IoU >= 0.2, as eval-detect scores) or how close the best one came.
std::string TruthSummary(const TruthObject& truth, const std::vector<Detection>& detections);

// Every key binding, drawn from the table. Appends each line it draws to `drawn` when not null.
void DrawHelpOverlay(const ViewInput& in, CommandQueue* cmds, std::vector<std::string>* drawn);

}  // namespace aw::ui
