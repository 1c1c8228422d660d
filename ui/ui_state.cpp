#include "ui/ui_state.hpp"

namespace aw::ui {

const char* LayerName(Layer layer) {
  switch (layer) {
    case Layer::kDifference:
      return "difference (heat)";
    case Layer::kMaskRaw:
      return "mask before morphology";
    case Layer::kMask:
      return "mask after morphology";
    case Layer::kTbdResponse:
      return "tbd filter response (heat)";
    case Layer::kTbdStatistic:
      return "tbd statistic (heat)";
    case Layer::kFlow:
      return "flow vectors";
    case Layer::kFeatures:
      return "features";
    case Layer::kDetections:
      return "detections";
    case Layer::kTracks:
      return "tracks";
    case Layer::kTruth:
      return "ground truth";
    case Layer::kCount:
      break;
  }
  return "?";
}

UiState DefaultUiState() {
  UiState s;
  for (LayerState& l : s.layers) l = LayerState{true, 1.0f};
  s.layers[static_cast<size_t>(Layer::kDifference)] = {false, 0.6f};
  s.layers[static_cast<size_t>(Layer::kMaskRaw)] = {false, 0.5f};
  s.layers[static_cast<size_t>(Layer::kMask)] = {true, 0.55f};
  s.layers[static_cast<size_t>(Layer::kTbdResponse)] = {false, 0.7f};
  s.layers[static_cast<size_t>(Layer::kTbdStatistic)] = {false, 0.7f};
  s.layers[static_cast<size_t>(Layer::kFlow)] = {false, 0.9f};
  s.layers[static_cast<size_t>(Layer::kFeatures)] = {true, 0.8f};
  s.layers[static_cast<size_t>(Layer::kTruth)] = {false, 0.8f};
  return s;
}

}  // namespace aw::ui
