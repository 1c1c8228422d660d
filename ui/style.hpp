// ImGui look shared by the window and the headless target (fonts, colours, sizes are fixed so
// headless pixels are reproducible).
#pragma once

#include <imgui.h>

namespace aw::ui {

// Dark theme tuned for looking at video: neutral greys, one accent colour, built-in font.
// Call once after ImGui::CreateContext().
void ApplyStyle();

// Fills io->KeyMap with GLFW key codes, as the GLFW backend does, so the headless target and the
// window interpret io.KeysDown identically.
void MapKeysLikeGlfw(ImGuiIO* io);

// Accent colours used across panels (RGBA packed as ImU32).
namespace colors {
inline constexpr ImU32 kFeatureNew = IM_COL32(60, 230, 80, 255);        // green
inline constexpr ImU32 kFeatureDiscarded = IM_COL32(240, 60, 60, 255);  // red
inline constexpr ImU32 kFeatureKept = IM_COL32(80, 180, 255, 255);      // blue
inline constexpr ImU32 kFlow = IM_COL32(255, 210, 80, 255);             // amber
inline constexpr ImU32 kDetection = IM_COL32(0, 230, 230, 255);         // cyan
inline constexpr ImU32 kTrackPrevious = IM_COL32(255, 230, 0, 255);     // yellow
inline constexpr ImU32 kTrackCurrent = IM_COL32(255, 40, 40, 255);      // red
inline constexpr ImU32 kTrackKalman = IM_COL32(40, 235, 80, 255);       // green
inline constexpr ImU32 kTruth = IM_COL32(255, 255, 255, 255);           // white
inline constexpr ImU32 kWarning = IM_COL32(235, 30, 30, 255);
// Warning red for text on the dark panels (kWarning there is too dark to read: contrast ~4:1).
inline constexpr ImU32 kWarningText = IM_COL32(255, 105, 105, 255);
inline constexpr ImU32 kMaskRaw = IM_COL32(255, 120, 0, 255);       // orange
inline constexpr ImU32 kMask = IM_COL32(230, 60, 255, 255);         // magenta
inline constexpr ImU32 kTbdCandidate = IM_COL32(255, 0, 255, 255);  // magenta (corners)
inline constexpr ImU32 kNoHomography = IM_COL32(150, 150, 150, 255);
inline constexpr ImU32 kCursor = IM_COL32(255, 255, 255, 255);
}  // namespace colors

}  // namespace aw::ui
