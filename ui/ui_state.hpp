// Everything the analysis tool shows besides the pipeline's results: the current frame,
// playback, view transform, layers, selection. Plain data; changed only by App::Apply(Command).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/params/params.hpp"

namespace aw::ui {

// Viewport layers, drawn bottom to top in this order over the frame.
enum class Layer : int {
  kDifference = 0,  // warped |difference| as a heat map
  kMaskRaw,         // binary mask before morphology (orange)
  kMask,            // binary mask after morphology (magenta)
  kTbdResponse,     // track-before-detect: small-target filter response per cell (heat)
  kTbdStatistic,    // track-before-detect: integrated statistic S per cell (heat)
  kFlow,            // feature flow vectors, previous -> current position
  kFeatures,        // features: green new, red discarded, blue kept
  kDetections,      // detection boxes (cyan)
  kTracks,          // track boxes: yellow previous, red current, green Kalman; labels
  kTruth,           // ground-truth boxes from gt.csv beside the clip (white)
  kCount
};
inline constexpr int kLayerCount = static_cast<int>(Layer::kCount);
const char* LayerName(Layer layer);

struct LayerState {
  bool visible = true;
  float opacity = 1.0f;  // 0..1
};

// Image pixel `center_px` is drawn at the viewport's centre, `zoom` screen pixels per image
// pixel. With `fit` the whole frame fills the viewport (zoom and centre recomputed each frame).
struct ViewTransform {
  bool fit = true;
  float zoom = 1.0f;
  float center_x_px = 0;
  float center_y_px = 0;
};

struct UiState {
  // Clip.
  std::string video_path;
  int frame_count = 0;  // 0 = nothing open
  double fps = 30.0;
  int width_px = 0;
  int height_px = 0;

  // Position and playback. current_frame is 0-based (shown 1-based).
  int current_frame = 0;
  bool playing = false;
  int shuttle = 1;                     // signed rate multiplier while playing (J/L): -8..-1, 1..8
  double speed = 1.0;                  // playback speed factor ([ and ]): 1/8..8
  double play_accumulator_frames = 0;  // fractional frames owed to playback

  // View.
  ViewTransform view;
  std::array<LayerState, kLayerCount> layers{};
  bool side_by_side = false;
  Layer side_layer = Layer::kMask;  // what the right-hand linked view shows
  // Split A/B view (only with parameters pinned as A): two linked views of the frame, the left
  // with the tracks (and warnings) of A's pass, the right with those of the current parameters
  // (B). Never on together with side_by_side.
  bool split_ab = false;
  bool show_help = false;
  bool color = true;        // the frame in colour (when the source has it) or its gray (luma) plane
  int selected_track = -1;  // track id, -1 = none

  // Parameters being edited (the pipeline runs with these) and files.
  Params params;
  std::string params_path;
  std::vector<std::string> recent_files;  // most recent first
  std::string status;                     // one line shown in the status bar
};

// Layer defaults: everything on except the raw mask, the heat maps and the flow.
UiState DefaultUiState();

}  // namespace aw::ui
