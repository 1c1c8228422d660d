#include "ui/key_bindings.hpp"

#include <imgui.h>

#include <map>
#include <tuple>

namespace aw::ui {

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
      {Key::kLeftBracket, false, Action::kSlower, "[", "playback speed / 2", false},
      {Key::kRightBracket, false, Action::kFaster, "]", "playback speed x 2", false},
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
