// What panels ask for. Views never change state: they emit commands into a queue, and
// App::Apply() carries them out after the frame is drawn. Tests can assert on the queue.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "ui/ui_state.hpp"

namespace aw::ui {

namespace cmd {
struct Seek {
  int frame;  // 0-based, clamped to the clip
};
struct Step {
  int delta;  // frames, negative = back; pauses playback
};
struct TogglePlay {};
struct JumpWarning {
  int direction;  // +1 the next, -1 the previous frame where a track warns; pauses playback
};
struct Shuttle {
  int direction;  // +1 (L) or -1 (J): starts or speeds up playback that way
};
struct SpeedStep {
  int direction;  // +1 faster (]), -1 slower ([)
};
struct ToggleHelp {};
struct CloseHelp {};
struct SetLayer {
  Layer layer;
  bool visible;
  float opacity;
};
struct SetView {
  ViewTransform view;
};
struct SetSideBySide {
  bool on;
  Layer layer;
};
struct SetParam {
  std::string key;  // "detect.threshold"
  double value;
  bool continues = false;  // the same slider drag as the previous SetParam (one undo step)
};
struct Undo {};  // back to the parameter set before the last change
struct Redo {};  // forward to the set undone last
struct ResetParams {
  std::string stage;  // "" = all stages
  std::string key;    // one field ("detect.threshold"); overrides stage when set
};
struct LoadParams {
  std::string path;
};
struct SaveParams {
  std::string path;
};
struct RerunFrom {
  int frame;  // recompute results from this frame on
};
struct OpenFile {
  std::string path;
};
struct ExportPng {
  std::string path;  // "" = App::DefaultExportPath(".png")
};
struct SelectTrack {
  int id;  // -1 = none
};
struct SetColor {
  bool on;  // colour frame (true) or the gray plane the pipeline sees
};
// Pins the finished whole-clip pass under the current parameters as A of an A/B comparison.
struct PinA {};
// The split A/B view on or off (UiState::split_ab); on needs parameters pinned as A.
struct SetSplitAB {
  bool on;
};
struct ExportTracks {
  // tracks.csv, events.json, frames.csv as `aerowatch track --out DIR` writes them;
  // "" = App::DefaultExportPath("-tracks")
  std::string dir;
};
// Opens a sweep folder (`aerowatch sweep --out DIR`) in the Sweep tab.
struct OpenSweep {
  std::string dir;
};
// The parameter set of the open sweep (index in its plan) whose results the encounter list shows.
struct SelectSweepSet {
  int param_set;
};
// Applies a parameter set of the open sweep (its params/NAME.json; one undo step) and lists its
// encounter results.
struct ApplySweepSet {
  int param_set;
};
// Opens an encounter of the open sweep (index in its plan) under one of its parameter sets.
struct OpenSweepClip {
  int clip;
  int param_set;
};
}  // namespace cmd

using Command =
    std::variant<cmd::Seek, cmd::Step, cmd::TogglePlay, cmd::JumpWarning, cmd::Shuttle,
                 cmd::SpeedStep, cmd::ToggleHelp, cmd::CloseHelp, cmd::SetLayer, cmd::SetView,
                 cmd::SetSideBySide, cmd::SetParam, cmd::Undo, cmd::Redo, cmd::ResetParams,
                 cmd::LoadParams, cmd::SaveParams, cmd::RerunFrom, cmd::OpenFile, cmd::ExportPng,
                 cmd::SelectTrack, cmd::SetColor, cmd::ExportTracks, cmd::PinA, cmd::SetSplitAB,
                 cmd::OpenSweep, cmd::SelectSweepSet, cmd::ApplySweepSet, cmd::OpenSweepClip>;

using CommandQueue = std::vector<Command>;

}  // namespace aw::ui
