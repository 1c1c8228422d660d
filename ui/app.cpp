#include "ui/app.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/params/params_io.hpp"
#include "ui/key_bindings.hpp"

namespace aw::ui {
namespace {

constexpr ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                         ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoTitleBar |
                                         ImGuiWindowFlags_NoSavedSettings |
                                         ImGuiWindowFlags_NoBringToFrontOnFocus;

// Every field in the descriptor table equal.
bool ParamsEqual(const Params& a, const Params& b) {
  for (const ParamInfo& p : ParamTable())
    if (p.get(a) != p.get(b)) return false;
  return true;
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace

App::App(RenderTarget* target) : target_(target), state_(DefaultUiState()), textures_(target) {}

App::~App() = default;

bool App::Open(const std::string& path) {
  if (IsSweepFolder(path)) return OpenSweep(path);
  try {
    OpenProcessor(OpenClip(path, state_.params), path);
  } catch (const Error& e) {
    state_.status = e.what();
    return false;
  }
  // Ground truth beside the clip (gt.csv; with gt_frames.csv, each object's contrast).
  try {
    truth_ = LoadClipTruth(std::filesystem::path(path).parent_path().string());
    if (!truth_.empty() && static_cast<int>(truth_.size()) < state_.frame_count)
      truth_.resize(static_cast<size_t>(state_.frame_count));
  } catch (const Error& e) {
    truth_.clear();
    state_.status = e.what();
  }
  auto& recent = state_.recent_files;
  recent.erase(std::remove(recent.begin(), recent.end(), path), recent.end());
  recent.insert(recent.begin(), path);
  if (recent.size() > 8) recent.resize(8);
  return true;
}

void App::OpenProcessor(std::unique_ptr<FrameProcessor> processor, const std::string& label) {
  session_.reset();
  shown_.reset();
  truth_.clear();
  pinned_.reset();  // A belongs to the clip it was pinned on
  ab_for_ = nullptr;
  state_.split_ab = false;
  session_ = std::make_unique<Session>(std::move(processor));
  const ClipInfo& info = session_->info();
  state_.video_path = label;
  state_.frame_count = info.frame_count;
  state_.fps = info.fps;
  state_.width_px = info.width_px;
  state_.height_px = info.height_px;
  state_.current_frame = 0;
  state_.playing = false;
  state_.view.fit = true;
  state_.status = label + ": " + std::to_string(info.frame_count) + " frames, " +
                  std::to_string(info.width_px) + "x" + std::to_string(info.height_px);
  requested_frame_ = -1;
  RequestCurrent();
}

void App::RequestCurrent() {
  if (!session_) return;
  const bool heat = state_.layers[static_cast<size_t>(Layer::kDifference)].visible ||
                    (state_.side_by_side && state_.side_layer == Layer::kDifference);
  if (heat != want_heat_) {
    want_heat_ = heat;
    session_->SetWantHeat(heat);
    requested_frame_ = -1;  // ask again: the frame on screen may lack its heat map
  }
  if (state_.color != want_color_) {
    want_color_ = state_.color;
    session_->SetWantColor(want_color_);
    requested_frame_ = -1;  // ask again: the frame on screen may lack its colour picture
  }
  if (requested_frame_ == state_.current_frame && requested_version_ == params_version_) return;
  const int prefetch = state_.playing ? (state_.shuttle > 0 ? 1 : -1) : 0;
  session_->Request(state_.current_frame, state_.params, params_version_, prefetch);
  requested_frame_ = state_.current_frame;
  requested_version_ = params_version_;
}

bool App::WaitForCurrent(double timeout_s) {
  if (!session_) return false;
  RequestCurrent();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    ShownFramePtr f = session_->Latest();
    if (f && f->result && f->result->frame_index == state_.current_frame &&
        f->params_version == params_version_)
      return true;
    session_->WaitIdle(0.05);
  }
  return false;
}

bool App::Settled() const {
  if (state_.playing || !last_commands_.empty()) return false;
  if (!session_) return true;
  if (session_->Busy()) return false;
  const ShownFramePtr latest = session_->Latest();
  return latest == shown_ && (!shown_ || !shown_->approximate);
}

void App::Pace() {
  if (session_ && session_->Busy()) session_->WaitIdle(kPaceWait_s);
}

void App::ParamsChanged() {
  ++params_version_;
  RequestCurrent();
}

void App::Apply(const Command& c) {
  const int last = std::max(0, state_.frame_count - 1);
  std::visit(Overloaded{
                 [&](const cmd::Seek& s) { state_.current_frame = std::clamp(s.frame, 0, last); },
                 [&](const cmd::Step& s) {
                   state_.playing = false;
                   state_.current_frame = std::clamp(state_.current_frame + s.delta, 0, last);
                 },
                 [&](const cmd::JumpWarning& j) {
                   state_.playing = false;
                   const int k = WarningFrame(state_.current_frame, j.direction >= 0 ? 1 : -1);
                   if (k >= 0) {
                     state_.current_frame = k;
                     return;
                   }
                   state_.status = std::string("no warning ") +
                                   (j.direction >= 0 ? "after" : "before") + " frame " +
                                   std::to_string(state_.current_frame + 1);
                   if (history_incomplete()) state_.status += " yet (tracking pass running)";
                 },
                 [&](const cmd::TogglePlay&) {
                   state_.playing = !state_.playing;
                   state_.play_accumulator_frames = 0;
                   if (state_.playing) {
                     state_.shuttle = 1;
                     if (state_.current_frame >= last) state_.current_frame = 0;
                   }
                 },
                 [&](const cmd::Shuttle& s) {
                   const int dir = s.direction >= 0 ? 1 : -1;
                   if (!state_.playing || (state_.shuttle > 0) != (dir > 0)) {
                     state_.playing = true;
                     state_.shuttle = dir;
                     state_.play_accumulator_frames = 0;
                   } else {
                     state_.shuttle = std::clamp(state_.shuttle * 2, -8, 8);
                   }
                 },
                 [&](const cmd::SpeedStep& s) {
                   state_.speed = std::clamp(s.direction > 0 ? state_.speed * 2 : state_.speed / 2,
                                             0.125, 8.0);
                 },
                 [&](const cmd::ToggleHelp&) { state_.show_help = !state_.show_help; },
                 [&](const cmd::CloseHelp&) { state_.show_help = false; },
                 [&](const cmd::SetLayer& s) {
                   LayerState& l = state_.layers[static_cast<size_t>(s.layer)];
                   l.visible = s.visible;
                   l.opacity = std::clamp(s.opacity, 0.0f, 1.0f);
                 },
                 [&](const cmd::SetView& s) { state_.view = s.view; },
                 [&](const cmd::SetSideBySide& s) {
                   state_.side_by_side = s.on;
                   state_.side_layer = s.layer;
                   if (s.on) state_.split_ab = false;
                 },
                 [&](const cmd::SetSplitAB& s) { SetSplitAB(s.on); },
                 [&](const cmd::SetParam& s) {
                   const ParamInfo* info = FindParam(s.key);
                   if (info == nullptr) {
                     state_.status = "unknown parameter " + s.key;
                     return;
                   }
                   Params next = state_.params;
                   info->set(next, std::clamp(s.value, info->min, info->max));
                   const auto errors = next.Check();
                   if (!errors.empty()) {
                     state_.status = errors.front();
                     return;
                   }
                   if (info->get(next) == info->get(state_.params)) return;
                   undo_.Record(state_.params, s.key, s.continues);
                   state_.params = next;
                   ParamsChanged();
                 },
                 [&](const cmd::Undo&) {
                   Params prev;
                   if (!undo_.Undo(state_.params, &prev)) {
                     state_.status = "nothing to undo";
                     return;
                   }
                   state_.params = prev;
                   state_.status = "undid a parameter change";
                   ParamsChanged();
                 },
                 [&](const cmd::Redo&) {
                   Params next;
                   if (!undo_.Redo(state_.params, &next)) {
                     state_.status = "nothing to redo";
                     return;
                   }
                   state_.params = next;
                   state_.status = "redid a parameter change";
                   ParamsChanged();
                 },
                 [&](const cmd::ResetParams& s) {
                   const Params defaults;
                   Params next = state_.params;
                   for (const ParamInfo& p : ParamTable()) {
                     if (!s.key.empty() ? p.key == s.key : (s.stage.empty() || p.stage == s.stage))
                       p.set(next, p.get(defaults));
                   }
                   if (!next.Check().empty() || ParamsEqual(next, state_.params)) return;
                   undo_.Record(state_.params);
                   state_.params = next;
                   ParamsChanged();
                 },
                 [&](const cmd::LoadParams& s) {
                   try {
                     Params loaded = LoadParamsFile(s.path);
                     undo_.Record(state_.params);
                     state_.params = loaded;
                     state_.params_path = s.path;
                     state_.status = "loaded parameters from " + s.path;
                     ParamsChanged();
                   } catch (const Error& e) {
                     state_.status = e.what();
                   }
                 },
                 [&](const cmd::SaveParams& s) {
                   try {
                     SaveParamsFile(state_.params, s.path);
                     state_.params_path = s.path;
                     state_.status = "saved parameters to " + s.path;
                   } catch (const Error& e) {
                     state_.status = e.what();
                   }
                 },
                 [&](const cmd::RerunFrom&) { ParamsChanged(); },
                 [&](const cmd::OpenFile& s) { Open(s.path); },
                 [&](const cmd::ExportPng& s) {
                   pending_export_ = s.path.empty() ? DefaultExportPath(".png") : s.path;
                 },
                 [&](const cmd::SelectTrack& s) { state_.selected_track = s.id; },
                 [&](const cmd::SetColor& s) { state_.color = s.on; },
                 [&](const cmd::PinA&) { PinA(); },
                 [&](const cmd::ExportTracks& s) {
                   ExportTracks(s.dir.empty() ? DefaultExportPath("-tracks") : s.dir);
                 },
                 [&](const cmd::OpenSweep& s) { OpenSweep(s.dir); },
                 [&](const cmd::SelectSweepSet& s) { SelectSweepSet(s.param_set); },
                 [&](const cmd::ApplySweepSet& s) { ApplySweepSet(s.param_set); },
                 [&](const cmd::OpenSweepClip& s) { OpenSweepClip(s.clip, s.param_set); },
             },
             c);
  RequestCurrent();
}

double App::playback_fps() const {
  if (!state_.playing || shown_times_s_.size() < 3) return 0;
  // Frames shown in the window ending at the newest, as intervals over their span.
  const double newest = shown_times_s_.back();
  size_t first = shown_times_s_.size() - 1;
  while (first > 0 && newest - shown_times_s_[first - 1] <= kFpsWindow_s) --first;
  const double span = newest - shown_times_s_[first];
  const size_t intervals = shown_times_s_.size() - 1 - first;
  return intervals >= 2 && span > 0 ? static_cast<double>(intervals) / span : 0;
}

bool App::history_incomplete() const {
  const std::shared_ptr<const ClipHistory> h = session_ ? session_->History() : nullptr;
  return !h || h->params_version != params_version_ || h->frames_done < h->frame_count;
}

int App::WarningFrame(int from, int direction) const {
  if (!session_) return -1;
  const std::shared_ptr<const ClipHistory> h = session_->History();
  const std::vector<FrameSummary> sum = session_->Summaries();
  // The whole-clip pass under the current parameters where it has the frame, the worker's own
  // result under them otherwise (the marks the timeline strip draws).
  const bool h_current = h && h->params_version == params_version_;
  const auto warns = [&](int k) {
    const size_t i = static_cast<size_t>(k);
    if (h_current && k < h->frames_done && i < h->frames.size()) return h->frames[i].warning;
    return i < sum.size() && sum[i].computed && !sum[i].stale && sum[i].warning;
  };
  for (int k = from + direction; k >= 0 && k < state_.frame_count; k += direction)
    if (warns(k)) return k;
  return -1;
}

void App::AdvancePlayback(double dt_s) {
  if (!state_.playing || state_.frame_count <= 0) return;
  // Playback waits for the frame on screen: never run ahead of the worker.
  const bool caught_up =
      shown_ && shown_->result && shown_->result->frame_index == state_.current_frame;
  if (!caught_up) return;
  const double rate = state_.fps * state_.speed * std::abs(state_.shuttle);
  state_.play_accumulator_frames =
      std::min(state_.play_accumulator_frames + dt_s * rate,
               2.0 * std::max(1.0, state_.speed * std::abs(state_.shuttle)));
  // When drawing or computing cannot keep up, slow down rather than skip frames: at most the
  // shuttle/speed multiple per UI frame.
  const int max_step =
      std::max(1, static_cast<int>(std::ceil(state_.speed * std::abs(state_.shuttle))));
  const int whole =
      std::min(max_step, static_cast<int>(std::floor(state_.play_accumulator_frames)));
  if (whole <= 0) return;
  state_.play_accumulator_frames -= whole;
  const int dir = state_.shuttle > 0 ? 1 : -1;
  const int next = state_.current_frame + dir * whole;
  const int last = state_.frame_count - 1;
  state_.current_frame = std::clamp(next, 0, last);
  if (next <= 0 || next >= last) state_.playing = false;
  RequestCurrent();
}

std::string ParamsHash(const Params& params) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bits
  for (const ParamInfo& info : ParamTable()) {
    if (info.stage == "video") continue;  // changes no result
    for (const char c : info.key + "=" + FormatParamValue(info, info.get(params)) + ";") {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ull;
    }
  }
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(h ^ (h >> 32)));
  return buf;
}

std::string App::DefaultExportPath(const std::string& suffix) const {
  std::string stem = std::filesystem::path(state_.video_path).stem().string();
  if (stem.empty()) stem = "aerowatch";
  char frame[16];
  std::snprintf(frame, sizeof frame, "-f%04d", state_.current_frame + 1);
  const std::string base = stem + (suffix == ".png" ? frame : "") + "-p" + CurrentHash();
  const std::string tail = suffix == ".png" ? ".png" : suffix;
  std::string path = base + tail;
  for (int n = 2; std::filesystem::exists(path); ++n) path = base + "-" + std::to_string(n) + tail;
  return path;
}

const std::string& App::CurrentHash() const {
  if (hash_version_ != params_version_) {  // made once per parameter set
    hash_ = ParamsHash(state_.params);
    hash_version_ = params_version_;
  }
  return hash_;
}

const TrackFrame* App::PinnedTracks(int k) const {
  if (!pinned_ || k < 0 || k >= static_cast<int>(pinned_->track_frames.size())) return nullptr;
  return pinned_->track_frames[static_cast<size_t>(k)].get();
}

void App::SetSplitAB(bool on) {
  if (on && !pinned_) {
    state_.status = "split A/B view: pin parameters as A first (Tracks tab: Pin as A)";
    return;
  }
  state_.split_ab = on;
  if (on) state_.side_by_side = false;
}

bool App::OpenSweep(const std::string& dir) {
  try {
    auto view = std::make_unique<SweepView>(LoadSweepView(dir));
    const bool same = sweep_ && sweep_->dir == view->dir;
    sweep_ = std::move(view);
    if (!same || sweep_set_ >= static_cast<int>(sweep_->plan.param_sets.size())) sweep_set_ = 0;
  } catch (const Error& e) {
    state_.status = e.what();
    return false;
  }
  state_.status = "sweep " + sweep_->dir + ": " + std::to_string(sweep_->plan.clips.size()) +
                  " encounters, " + std::to_string(sweep_->plan.param_sets.size()) +
                  " parameter sets";
  tab_request_ = "Sweep";
  return true;
}

void App::SelectSweepSet(int param_set) {
  if (sweep_ && param_set >= 0 && param_set < static_cast<int>(sweep_->plan.param_sets.size()))
    sweep_set_ = param_set;
}

bool App::ApplySweepSet(int param_set) {
  if (!sweep_ || param_set < 0 || param_set >= static_cast<int>(sweep_->plan.param_sets.size()))
    return false;
  const sweep::ParamSetEntry& set = sweep_->plan.param_sets[static_cast<size_t>(param_set)];
  sweep_set_ = param_set;
  try {
    Params loaded = LoadParamsFile(set.file);
    if (!ParamsEqual(loaded, state_.params)) {
      undo_.Record(state_.params);
      state_.params = loaded;
      ParamsChanged();
    }
    state_.params_path = set.file;
    state_.status = "parameter set " + set.name + " of the sweep applied";
  } catch (const Error& e) {
    state_.status = e.what();
    return false;
  }
  return true;
}

void App::OpenSweepClip(int clip, int param_set) {
  if (!sweep_ || clip < 0 || clip >= static_cast<int>(sweep_->plan.clips.size())) return;
  const std::string video = sweep_->plan.clips[static_cast<size_t>(clip)].video;
  if (ApplySweepSet(param_set)) Open(video);
}

bool App::ShowTab(const std::string& tab, const std::string& search) {
  if (tab != "Layers" && tab != "Parameters" && tab != "Tracks" && tab != "Inspector" &&
      tab != "Sweep")
    return false;
  tab_request_ = tab;
  if (tab == "Parameters") {
    const size_t n = std::min(search.size(), sizeof params_mem_.search - 1);
    search.copy(params_mem_.search, n);
    params_mem_.search[n] = '\0';
  }
  return true;
}

bool App::PinA() {
  const std::shared_ptr<const ClipHistory> h = session_ ? session_->History() : nullptr;
  if (!h || !h->track_export || h->params_version != params_version_) {
    state_.status =
        "pin as A: the tracks are still being computed; pin when the timeline is "
        "complete";
    return false;
  }
  pinned_ = h->track_export;
  pinned_params_ = state_.params;
  pinned_hash_ = ParamsHash(state_.params);
  ab_for_ = nullptr;
  state_.status = "pinned the current parameters as A (" + pinned_hash_ + ")";
  return true;
}

bool App::CompareWithA(TrackDiff* out) const {
  const std::shared_ptr<const ClipHistory> h = session_ ? session_->History() : nullptr;
  if (!pinned_ || !h || !h->track_export || h->params_version != params_version_) return false;
  *out = CompareTrackRuns(pinned_->recorder.rows, pinned_->recorder.events,
                          h->track_export->recorder.rows, h->track_export->recorder.events);
  return true;
}

bool App::ExportTracks(const std::string& dir) {
  const std::shared_ptr<const ClipHistory> h = session_ ? session_->History() : nullptr;
  if (!h || !h->track_export || h->params_version != params_version_) {
    state_.status = "tracks are still being computed";
    if (h && h->frame_count > 0)
      state_.status += " (" + std::to_string(h->frames_done) + " of " +
                       std::to_string(h->frame_count) + " frames)";
    state_.status += "; export again when the timeline is complete";
    return false;
  }
  try {
    EnsureOutputDir(dir);
    WriteTrackOutputs(dir, h->track_export->frames, h->track_export->recorder);
    state_.status = "exported tracks.csv, events.json and frames.csv to " + dir;
    return true;
  } catch (const Error& e) {
    state_.status = e.what();
    return false;
  }
}

void App::ExportViewport(const std::string& path) {
  cv::Mat rgba = target_->ReadPixels();
  const cv::Rect r(
      cv::Point(static_cast<int>(readout_.canvas_min.x), static_cast<int>(readout_.canvas_min.y)),
      cv::Point(static_cast<int>(readout_.canvas_max.x), static_cast<int>(readout_.canvas_max.y)));
  const cv::Rect crop = r & cv::Rect(0, 0, rgba.cols, rgba.rows);
  cv::Mat bgra;
  cv::cvtColor(crop.area() > 0 ? rgba(crop) : rgba, bgra, cv::COLOR_RGBA2BGRA);
  std::vector<unsigned char> png;
  cv::imencode(".png", bgra, png);
  try {
    WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    state_.status = "exported the view to " + path;
  } catch (const Error& e) {
    state_.status = e.what();
  }
}

bool App::RunFrame(double dt_s) {
  if (session_) {
    ShownFramePtr latest = session_->Latest();
    if (latest) shown_ = latest;
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (!target_->BeginFrame(dt_s)) return false;
  // Files dropped onto the window open like the path field's Open.
  for (std::string& path : target_->TakeDroppedPaths()) queue_.push_back(cmd::OpenFile{path});
  HandleKeys(state_, &queue_);
  Draw();
  const auto t1 = std::chrono::steady_clock::now();
  target_->EndFrame();
  build_ms_ = std::chrono::duration<double, std::milli>(t1 - t0).count();
  render_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  if (!pending_export_.empty()) {
    ExportViewport(pending_export_);
    pending_export_.clear();
  }
  if (shown_ && shown_->serial != last_shown_serial_) {
    last_shown_serial_ = shown_->serial;
    ++frames_displayed_;
  }
  // Playback rate as shown: the UI time of each new frame index put on screen while playing.
  ui_time_s_ += dt_s;
  const int on_screen = shown_ && shown_->result ? shown_->result->frame_index : -1;
  if (!state_.playing) {
    shown_times_s_.clear();
  } else if (on_screen != last_played_frame_ && on_screen >= 0) {
    if (shown_times_s_.size() >= 256) shown_times_s_.erase(shown_times_s_.begin());
    shown_times_s_.push_back(ui_time_s_);
  }
  last_played_frame_ = on_screen;
  last_commands_.swap(queue_);
  queue_.clear();
  for (const Command& c : last_commands_) Apply(c);
  AdvancePlayback(dt_s);
  RequestCurrent();
  return true;
}

void App::Draw() {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const float side_w = display.x >= 1800 ? 440.0f : 372.0f;
  const float status_h = 22.0f;
  const float bottom_h = display.y >= 1000 ? 250.0f : 178.0f;
  const float main_w = display.x - side_w;
  const float view_h = display.y - bottom_h - status_h;

  ViewInput in;
  in.state = &state_;
  in.frame = shown_.get();
  in.stale = !shown_ || !shown_->result || shown_->result->frame_index != state_.current_frame ||
             shown_->params_version != params_version_;
  in.busy = session_ && session_->Busy();
  const std::vector<FrameSummary> summaries =
      session_ ? session_->Summaries() : std::vector<FrameSummary>{};
  in.summaries = &summaries;
  const std::shared_ptr<const ClipHistory> history = session_ ? session_->History() : nullptr;
  in.history = history.get();
  in.history_stale = history && (history->params_version != params_version_ ||
                                 history->frames_done < history->frame_count);
  if (shown_ && shown_->result && !truth_.empty() &&
      state_.layers[static_cast<size_t>(Layer::kTruth)].visible) {
    const int k = shown_->result->frame_index;
    if (k >= 0 && k < static_cast<int>(truth_.size())) in.truth = &truth_[static_cast<size_t>(k)];
  }
  if (session_) in.error = session_->LastError();
  in.playback_fps = playback_fps();
  if (pinned_) {
    TrackDiff diff;
    const void* b = history ? history->track_export.get() : nullptr;
    if (b != ab_for_ && CompareWithA(&diff)) {
      ab_text_ = FormatTrackDiff(diff);
      if (ab_text_.empty()) ab_text_ = "no change\n";
      ab_for_ = b;
    }
    in.ab_text = b != nullptr && b == ab_for_ ? &ab_text_ : nullptr;
  }
  in.ab_pinned = pinned_ != nullptr;
  if (pinned_ && state_.split_ab) {
    if (shown_ && shown_->result) in.ab_a_tracks = PinnedTracks(shown_->result->frame_index);
    in.ab_a_hash = pinned_hash_;
    in.ab_b_hash = CurrentHash();
  }
  in.export_path = export_path_;
  in.export_path_size = sizeof export_path_;
  in.export_png_default = DefaultExportPath(".png");
  in.export_tracks_default = DefaultExportPath("-tracks");
  in.sweep = sweep_.get();
  in.sweep_set = sweep_set_;

  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(main_w, view_h));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  if (ImGui::Begin("Viewport", nullptr,
                   kPanelFlags | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse))
    DrawViewport(in, &textures_, &queue_, &readout_);
  ImGui::End();
  ImGui::PopStyleVar();

  ImGui::SetNextWindowPos(ImVec2(0, view_h));
  ImGui::SetNextWindowSize(ImVec2(main_w, bottom_h));
  if (ImGui::Begin("Timeline", nullptr, kPanelFlags)) {
    DrawScrubber(in, &queue_);
    // Own child window = own draw list (ImGui 1.86 + opengl2 backend: 16-bit indices per list).
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    ImGui::BeginChild("plot", ImVec2(avail.x, std::max(40.0f, avail.y)), false,
                      ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    DrawProbabilityPlot(in, ImGui::GetContentRegionAvail(), &queue_);
    ImGui::EndChild();
  }
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(main_w, 0));
  ImGui::SetNextWindowSize(ImVec2(side_w, display.y - status_h));
  if (ImGui::Begin("Side", nullptr, kPanelFlags)) {
    // Open a clip: path field with recent files (also drag and drop onto the window).
    ImGui::SetNextItemWidth(side_w - 70);
    const bool enter =
        ImGui::InputTextWithHint("##open", "video or sweep folder (or drop one)", open_path_,
                                 sizeof open_path_, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if ((ImGui::Button("Open") || enter) && open_path_[0] != '\0')
      queue_.push_back(cmd::OpenFile{open_path_});
    if (!state_.recent_files.empty() && ImGui::BeginCombo("##recent", "recent files")) {
      for (const std::string& f : state_.recent_files)
        if (ImGui::Selectable(f.c_str())) queue_.push_back(cmd::OpenFile{f});
      ImGui::EndCombo();
    }
    params_mem_.rows_drawn.clear();
    if (ImGui::BeginTabBar("tabs")) {
      const auto flags = [&](const char* tab) {
        return tab_request_ == tab ? ImGuiTabItemFlags_SetSelected : ImGuiTabItemFlags_None;
      };
      if (ImGui::BeginTabItem("Layers", nullptr, flags("Layers"))) {
        DrawLayersPanel(in, &queue_);
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("Parameters", nullptr, flags("Parameters"))) {
        DrawParamsPanel(in, &params_mem_, &queue_);
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("Tracks", nullptr, flags("Tracks"))) {
        DrawTracksPanel(in, &queue_);
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("Inspector", nullptr, flags("Inspector"))) {
        DrawInspector(in);
        ImGui::EndTabItem();
      }
      sweep_readout_.points.clear();
      sweep_readout_.rows.clear();
      if (ImGui::BeginTabItem("Sweep", nullptr, flags("Sweep"))) {
        DrawSweepPanel(in, &queue_, &sweep_readout_);
        ImGui::EndTabItem();
      }
      ImGui::EndTabBar();
      tab_request_.clear();
    }
  }
  ImGui::End();

  // Status bar.
  ImGui::SetNextWindowPos(ImVec2(0, display.y - status_h));
  ImGui::SetNextWindowSize(ImVec2(display.x, status_h));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 3));
  if (ImGui::Begin("Status", nullptr, kPanelFlags | ImGuiWindowFlags_NoScrollbar)) {
    if (readout_.hovered && readout_.pixel_x >= 0) {
      ImGui::Text("x %4d  y %4d  gray %3d", readout_.pixel_x, readout_.pixel_y, readout_.gray);
      if (readout_.diff >= 0) {
        ImGui::SameLine();
        ImGui::Text(" diff %3d", readout_.diff);
      }
      if (readout_.mask >= 0) {
        ImGui::SameLine();
        ImGui::Text(" mask %s", readout_.mask > 0 ? "on" : "off");
      }
      if (std::isfinite(readout_.tbd_response_gl)) {
        ImGui::SameLine();
        ImGui::Text(" tbd response %.1f gl  S %.1f", readout_.tbd_response_gl,
                    readout_.tbd_statistic);
      }
      ImGui::SameLine();
      ImGui::TextUnformatted("  |  ");
      ImGui::SameLine();
    }
    if (in.busy) {
      ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1), "computing...");
      ImGui::SameLine();
    }
    const std::string& msg = !in.error.empty() ? in.error : state_.status;
    ImGui::TextUnformatted(msg.c_str());
    const char* hint = "? help";
    ImGui::SameLine(display.x - ImGui::CalcTextSize(hint).x - 12);
    ImGui::TextDisabled("%s", hint);
  }
  ImGui::End();
  ImGui::PopStyleVar();

  help_lines_.clear();
  if (state_.show_help) DrawHelpOverlay(in, &queue_, &help_lines_);
}

}  // namespace aw::ui
