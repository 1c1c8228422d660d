// The analysis tool: UI state, the pipeline worker, the panels laid out in one window, and the
// command loop. The same App runs in the GLFW window (aerowatch-gui) and headless in OSMesa
// (tests, report): only the RenderTarget differs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ui/ab_compare.hpp"
#include "ui/commands.hpp"
#include "ui/panels.hpp"
#include "ui/param_history.hpp"
#include "ui/render_target.hpp"
#include "ui/session.hpp"
#include "ui/ui_state.hpp"

namespace aw::ui {

// 8 hex digits identifying a parameter set (every key but video.*, which changes no result).
std::string ParamsHash(const Params& params);

class App {
 public:
  explicit App(RenderTarget* target);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // Opens a clip (the pipeline over it), or any processor (tests). A gt.csv beside the clip
  // becomes the truth layer. A sweep folder (plan.json inside) opens as OpenSweep does. Open()
  // reports a bad file in the status line and returns false.
  bool Open(const std::string& path);
  // Reads a sweep folder into the Sweep tab (cmd::OpenSweep) and brings the tab to the front;
  // the clip open stays open. False, with the reason in the status line, for a folder that is
  // not a sweep's. Opening the same folder again re-reads its results.
  bool OpenSweep(const std::string& dir);
  // Applies a parameter set of the open sweep (cmd::ApplySweepSet): its params/NAME.json become
  // the current parameters (one undo step) and the encounter list shows its results.
  bool ApplySweepSet(int param_set);
  const SweepView* sweep() const { return sweep_.get(); }
  int sweep_set() const { return sweep_set_; }  // the set the encounter list shows
  // What the Sweep tab drew last (empty while another tab shows).
  const SweepPanelReadout& sweep_readout() const { return sweep_readout_; }
  void OpenProcessor(std::unique_ptr<FrameProcessor> processor, const std::string& label);

  // One UI frame: BeginFrame, keys, panels, EndFrame, then the queued commands are applied and
  // playback advances by dt_s. False when the window was closed.
  bool RunFrame(double dt_s);

  // Carries out one command (panels' and keys' commands go through here too).
  void Apply(const Command& c);

  // Blocks until the worker has the current frame under the current parameters (or timeout).
  bool WaitForCurrent(double timeout_s);

  // Writes what `aerowatch track --out DIR` writes (tracks.csv, events.json, frames.csv) from the
  // finished whole-clip pass under the current parameters (cmd::ExportTracks). False, with the
  // reason in the status line, while the pass runs or when writing fails.
  bool ExportTracks(const std::string& dir);

  // Where an export without a name goes (cmd::ExportPng / cmd::ExportTracks with an empty
  // path): CLIPSTEM-fFRAME-pHASH.png for the view (FRAME 1-based, 4 digits), CLIPSTEM-pHASH-tracks
  // for the tracks folder (HASH: ParamsHash of the current parameters), in the working folder;
  // "-2", "-3", ... before the extension when that name exists (never an overwrite).
  std::string DefaultExportPath(const std::string& suffix) const;

  // A/B comparison. PinA (cmd::PinA) keeps the finished pass under the current parameters as
  // A; false, with the reason in the status line, while it runs. CompareWithA: A against the
  // finished pass under the current parameters (B); false while B runs or with nothing pinned.
  bool PinA();
  // Brings a tab of the side panel to the front on the next frame ("Layers", "Parameters",
  // "Tracks", "Inspector", "Sweep"; false for another name), with `search` typed into the parameter
  // search box when it is the Parameters tab (scripted screenshots).
  bool ShowTab(const std::string& tab, const std::string& search = "");
  bool CompareWithA(TrackDiff* out) const;
  bool has_pinned() const { return pinned_ != nullptr; }
  const Params& pinned_params() const { return pinned_params_; }
  // A's tracker output for 0-based frame k (what the split A/B view draws on the left); null
  // with nothing pinned or none for that frame.
  const TrackFrame* PinnedTracks(int k) const;
  // ParamsHash of the current parameters (B), made once per parameter set.
  const std::string& CurrentHash() const;

  UiState& state() { return state_; }
  const UiState& state() const { return state_; }
  Session* session() { return session_.get(); }
  // The ShownFrame drawn by the last RunFrame (null before the first result).
  ShownFramePtr shown() const { return shown_; }
  // Distinct (frame, params) results put on screen so far.
  int frames_displayed() const { return frames_displayed_; }
  const ViewportReadout& viewport() const { return readout_; }
  // Lines the help overlay drew in the last frame (empty when hidden).
  const std::vector<std::string>& help_lines() const { return help_lines_; }
  // Commands applied in the last RunFrame (for tests).
  const CommandQueue& last_commands() const { return last_commands_; }
  std::uint64_t params_version() const { return params_version_; }
  const ParamHistory& param_history() const { return undo_; }
  // Keys of the parameter rows the Parameters tab drew last (empty while another tab shows).
  const std::vector<std::string>& param_rows_drawn() const { return params_mem_.rows_drawn; }
  // The nearest frame after (direction +1) or before (-1) 0-based `from` where a track warns,
  // under the current parameters, as far as they are computed; -1 when none.
  int WarningFrame(int from, int direction) const;
  RenderTarget* target() const { return target_; }
  // Ground truth of 0-based frame k: the gt.csv beside the clip, with gt_frames.csv's contrast
  // and textured share on synthetic clips (LoadClipTruth; null when none).
  const std::vector<TruthObject>* truth(int k) const {
    return k >= 0 && k < static_cast<int>(truth_.size()) ? &truth_[static_cast<size_t>(k)]
                                                         : nullptr;
  }
  // Textures uploaded so far (the viewport uploads only images that changed).
  int textures_uploaded() const { return textures_.uploads(); }
  // Nothing to redraw: not playing, the worker idle and the current frame on screen, no command
  // in the last frame. The window sleeps until input then (see src/gui_main.cpp).
  bool Settled() const;
  // Pacing for the window loop: while the worker computes the frame on screen, waits for it at
  // most kPaceWait_s (then the next frame shows the result, or the stale frame marked as such).
  static constexpr double kPaceWait_s = 0.08;
  void Pace();
  // Wall time of the last RunFrame's parts: building the ImGui frame (panels) and rendering it.
  double last_build_ms() const { return build_ms_; }
  double last_render_ms() const { return render_ms_; }
  // Frames put on screen per second while playing, over the last kFpsWindow_s of UI time (the
  // dt_s RunFrame is given: wall time in the window); 0 when paused or not yet measured.
  static constexpr double kFpsWindow_s = 1.0;
  double playback_fps() const;

 private:
  void Draw();
  void AdvancePlayback(double dt_s);
  void RequestCurrent();
  void ParamsChanged();
  void ExportViewport(const std::string& path);
  void SetSplitAB(bool on);            // cmd::SetSplitAB: on only with parameters pinned as A
  void SelectSweepSet(int param_set);  // cmd::SelectSweepSet
  void OpenSweepClip(int clip, int param_set);  // cmd::OpenSweepClip
  bool history_incomplete() const;

  RenderTarget* target_;
  UiState state_;
  std::unique_ptr<Session> session_;
  TextureCache textures_;
  ParamsPanelMemory params_mem_;
  ParamHistory undo_;  // parameter sets before each change (Ctrl+Z / Ctrl+Shift+Z)
  std::vector<std::vector<TruthObject>> truth_;  // per 0-based frame
  ShownFramePtr shown_;
  std::uint64_t last_shown_serial_ = 0;
  int frames_displayed_ = 0;
  ViewportReadout readout_;
  std::vector<std::string> help_lines_;
  CommandQueue queue_;
  CommandQueue last_commands_;
  std::uint64_t params_version_ = 1;
  int requested_frame_ = -1;
  bool want_heat_ = false;
  bool want_color_ = false;
  double build_ms_ = 0, render_ms_ = 0;
  std::uint64_t requested_version_ = 0;
  std::string pending_export_;
  double ui_time_s_ = 0;               // sum of RunFrame's dt_s
  std::vector<double> shown_times_s_;  // playback frames' ui_time_s_, in order
  int last_played_frame_ = -1;
  char open_path_[512] = "";
  char export_path_[512] = "";        // the export panel's path field
  std::unique_ptr<SweepView> sweep_;  // the open sweep folder (null: none)
  int sweep_set_ = 0;                 // its parameter set the encounter list shows
  SweepPanelReadout sweep_readout_;
  std::shared_ptr<const TrackExport> pinned_;  // A's pass (null: nothing pinned)
  Params pinned_params_;
  std::string pinned_hash_;       // ParamsHash(pinned_params_)
  std::string tab_request_;       // ShowTab: selected on the next frame, then cleared
  std::string ab_text_;           // FormatTrackDiff of A against B, for the Tracks tab
  const void* ab_for_ = nullptr;  // the B pass ab_text_ was made for
  mutable std::string hash_;      // ParamsHash(state_.params) at params_version hash_version_
  mutable std::uint64_t hash_version_ = 0;
};

}  // namespace aw::ui
