// The one table of keyboard bindings. It drives both the key handling and the help overlay, so
// the two cannot disagree.
#pragma once

#include <string>
#include <vector>

#include "ui/commands.hpp"

namespace aw::ui {

// Key codes as io.KeysDown indexes: GLFW's codes (the GLFW backend writes them; the headless
// target maps the same). ImGui 1.86 has no named letter keys.
enum class Key : int {
  kSpace = 32,
  kComma = 44,
  kPeriod = 46,
  kSlash = 47,
  k0 = 48,
  k1 = 49,
  k2 = 50,
  k3 = 51,
  k4 = 52,
  k5 = 53,
  k6 = 54,
  k7 = 55,
  k8 = 56,
  k9 = 57,
  kA = 65,
  kC = 67,
  kJ = 74,
  kK = 75,
  kL = 76,
  kN = 78,
  kY = 89,
  kZ = 90,
  kLeftBracket = 91,
  kRightBracket = 93,
  kEscape = 256,
  kRight = 262,
  kLeft = 263,
  kHome = 268,
  kEnd = 269,
  kF1 = 290,
};

enum class Action {
  kPlayPause,
  kStepForward,
  kStepBack,
  kStepForward10,
  kStepBack10,
  kFirstFrame,
  kLastFrame,
  kShuttleBack,
  kShuttleForward,
  kSlower,
  kFaster,
  kToggleHelp,
  kCloseHelp,
  kToggleColor,
  kUndo,
  kRedo,
  kNextWarning,
  kPrevWarning,
  kToggleSplitAB,
  // Show / hide one layer: kToggleLayer0 + static_cast<int>(Layer), all kLayerCount of them.
  kToggleLayer0,
};

struct KeyBinding {
  Key key;
  bool shift;  // Shift must be held (true) or must not be (false)
  Action action;
  const char* keys;   // as printed in the help, e.g. "Shift+Right"
  const char* what;   // one line for the help
  bool repeat;        // fires again while held
  bool ctrl = false;  // Ctrl must be held (true) or must not be (false)
};

const std::vector<KeyBinding>& KeyBindings();

// Commands for the bindings pressed this frame. Ignores everything while a text field has focus
// (io.WantTextInput) and while Alt/Super is held; Ctrl must match the binding's.
void HandleKeys(const UiState& state, CommandQueue* out);

// The command a binding stands for, given the state (e.g. End needs the frame count).
Command CommandFor(Action action, const UiState& state);

// "key+shift+ctrl" collisions in the table, as human-readable lines (empty = none).
std::vector<std::string> DuplicateBindings(const std::vector<KeyBinding>& table);

}  // namespace aw::ui
