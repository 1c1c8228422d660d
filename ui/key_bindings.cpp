#include "ui/key_bindings.hpp"

#include <imgui.h>

#include <map>
#include <tuple>

namespace aw::ui {

namespace {

Action LayerAction(Layer layer) {
  return static_cast<Action>(static_cast<int>(Action::kToggleLayer0) + static_cast<int>(layer));
}

}  // namespace

const std::vector<KeyBinding>& KeyBindings() {
  static const std::vector<KeyBinding> table = {
      {Key::kSpace, false, Action::kPlayPause, "Space", "play / pause", false},
      {Key::kK, false, Action::kPlayPause, "K", "play / pause (stop shuttle)", false},
      {Key::kRight, false, Action::kStepForward, "Right", "next frame", true},
      {Key::kPeriod, false, Action::kStepForward, ".", "next frame", true},
      {Key::kLeft, false, Action::kStepBack, "Left", "previous frame", true},
      {Key::kComma, false, Action::kStepBack, ",", "previous frame", true},
      {Key::kRight, true, Action::kStepForward10, "Shift+Right", "10 frames forward", true},
      {Key::kLeft, true, Action::kStepBack10, "Shift+Left", "10 frames back", true},
      {Key::kHome, false, Action::kFirstFrame, "Home", "first frame", false},
      {Key::kEnd, false, Action::kLastFrame, "End", "last frame", false},
      {Key::kJ, false, Action::kShuttleBack, "J", "shuttle backwards (again: faster)", false},
      {Key::kL, false, Action::kShuttleForward, "L", "shuttle forwards (again: faster)", false},
      {Key::kN, false, Action::kNextWarning, "N", "next frame where a track warns", true},
      {Key::kN, true, Action::kPrevWarning, "Shift+N", "previous frame where a track warns", true},
      {Key::k1, false, LayerAction(Layer::kDifference), "1", "layer: difference heat map", false},
      {Key::k2, false, LayerAction(Layer::kMaskRaw), "2", "layer: mask before morphology", false},
      {Key::k3, false, LayerAction(Layer::kMask), "3", "layer: mask after morphology", false},
      {Key::k4, false, LayerAction(Layer::kFlow), "4", "layer: flow vectors", false},
      {Key::k5, false, LayerAction(Layer::kFeatures), "5", "layer: features", false},
      {Key::k6, false, LayerAction(Layer::kDetections), "6", "layer: detection boxes", false},
      {Key::k7, false, LayerAction(Layer::kTracks), "7", "layer: tracks", false},
      {Key::k8, false, LayerAction(Layer::kTruth), "8", "layer: ground truth", false},
      {Key::k9, false, LayerAction(Layer::kTbdResponse), "9",
       "layer: track-before-detect filter response (tbd.enabled)", false},
      {Key::k0, false, LayerAction(Layer::kTbdStatistic), "0",
       "layer: track-before-detect statistic (tbd.enabled)", false},
      {Key::kLeftBracket, false, Action::kSlower, "[", "playback speed / 2", false},
      {Key::kRightBracket, false, Action::kFaster, "]", "playback speed x 2", false},
      {Key::kA, false, Action::kToggleSplitAB, "A",
       "split A/B view: pinned A's tracks beside the current B's", false},
      {Key::kC, false, Action::kToggleColor, "C", "colour frame / gray (what the pipeline sees)",
       false},
      {Key::kSlash, true, Action::kToggleHelp, "?", "this help", false},
      {Key::kF1, false, Action::kToggleHelp, "F1", "this help", false},
      {Key::kEscape, false, Action::kCloseHelp, "Esc", "close the help", false},
      {Key::kZ, false, Action::kUndo, "Ctrl+Z", "undo the last parameter change", true, true},
      {Key::kZ, true, Action::kRedo, "Ctrl+Shift+Z", "redo a parameter change", true, true},
      {Key::kY, false, Action::kRedo, "Ctrl+Y", "redo a parameter change", true, true},
  };
  return table;
}

Command CommandFor(Action action, const UiState& state) {
  const int layer = static_cast<int>(action) - static_cast<int>(Action::kToggleLayer0);
  if (layer >= 0 && layer < kLayerCount) {
    const LayerState& l = state.layers[static_cast<size_t>(layer)];
    return cmd::SetLayer{static_cast<Layer>(layer), !l.visible, l.opacity};
  }
  switch (action) {
    case Action::kPlayPause:
      return cmd::TogglePlay{};
    case Action::kStepForward:
      return cmd::Step{1};
    case Action::kStepBack:
      return cmd::Step{-1};
    case Action::kStepForward10:
      return cmd::Step{10};
    case Action::kStepBack10:
      return cmd::Step{-10};
    case Action::kFirstFrame:
      return cmd::Seek{0};
    case Action::kLastFrame:
      return cmd::Seek{state.frame_count > 0 ? state.frame_count - 1 : 0};
    case Action::kShuttleBack:
      return cmd::Shuttle{-1};
    case Action::kShuttleForward:
      return cmd::Shuttle{1};
    case Action::kSlower:
      return cmd::SpeedStep{-1};
    case Action::kFaster:
      return cmd::SpeedStep{1};
    case Action::kToggleHelp:
      return cmd::ToggleHelp{};
    case Action::kCloseHelp:
      return cmd::CloseHelp{};
    case Action::kToggleColor:
      return cmd::SetColor{!state.color};
    case Action::kNextWarning:
      return cmd::JumpWarning{1};
    case Action::kPrevWarning:
      return cmd::JumpWarning{-1};
    case Action::kToggleSplitAB:
      return cmd::SetSplitAB{!state.split_ab};
    case Action::kToggleLayer0:  // handled above with the other layers
      break;
    case Action::kUndo:
      return cmd::Undo{};
    case Action::kRedo:
      return cmd::Redo{};
  }
  return cmd::ToggleHelp{};
}

void HandleKeys(const UiState& state, CommandQueue* out) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || io.KeyAlt || io.KeySuper) return;
  for (const KeyBinding& b : KeyBindings()) {
    if (b.shift != io.KeyShift || b.ctrl != io.KeyCtrl) continue;
    if (ImGui::IsKeyPressed(static_cast<int>(b.key), b.repeat))
      out->push_back(CommandFor(b.action, state));
  }
}

std::vector<std::string> DuplicateBindings(const std::vector<KeyBinding>& table) {
  std::map<std::tuple<int, bool, bool>, const KeyBinding*> seen;
  std::vector<std::string> dups;
  for (const KeyBinding& b : table) {
    auto [it, fresh] = seen.emplace(std::make_tuple(static_cast<int>(b.key), b.shift, b.ctrl), &b);
    if (!fresh)
      dups.push_back(std::string(b.keys) + " is bound twice: '" + it->second->what + "' and '" +
                     b.what + "'");
  }
  return dups;
}

}  // namespace aw::ui
