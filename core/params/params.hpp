// All pipeline parameters, one plain struct per stage, and the flattened descriptor table over
// them that the GUI sliders, the CLI `--set`, the params file and the report all read.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/detect/baseline_params.hpp"
#include "core/detect/detect_params.hpp"
#include "core/features/feature_params.hpp"
#include "core/homography/homography_params.hpp"
#include "core/params/track_params.hpp"
#include "core/tbd/tbd_params.hpp"
#include "core/types/param_desc.hpp"
#include "core/video/video_params.hpp"
#include "core/warning/collision_params.hpp"

namespace aw {

// Every stage's parameters. Order of members = pipeline order (a change to a stage invalidates
// the cached results of that stage and every stage after it).
struct Params {
  FeatureParams features;
  HomographyParams homography;
  BaselineParams baseline;
  // Track-before-detect channel: run after the detector, but carries image state from frame to
  // frame as the frame stage does, so a change reruns the frame-local stages from the start.
  TbdParams tbd;
  DetectParams detect;
  TrackParams track;
  HypothesisParams hypothesis;
  KalmanParams kalman;
  WarningParams warning;
  CollisionParams collision;  // warning.decision = collision
  // Video input: speed and memory only, never results, so it comes last (invalidates nothing).
  VideoParams video;

  // Every bad field of every stage, one message each naming "stage.field" and the allowed
  // range. Empty when the parameters are valid.
  std::vector<std::string> Check() const;
};

// One row of the flattened table: a stage field addressed as "stage.field".
struct ParamInfo {
  std::string key;         // "detect.threshold"
  std::string stage;       // "detect"
  std::string_view field;  // "threshold"
  int stage_index = 0;     // position of the stage in pipeline order (0 = features)
  ParamKind kind = ParamKind::kFloat;
  double min = 0, max = 0, step = 0;
  std::string_view help;
  std::vector<std::string_view> choices;
  std::function<double(const Params&)> get;
  std::function<void(Params&, double)> set;
};

// All rows, in pipeline order and in each struct's declaration order.
const std::vector<ParamInfo>& ParamTable();
// The row for "stage.field", or nullptr.
const ParamInfo* FindParam(std::string_view key);
// Stage names in pipeline order.
const std::vector<std::string>& ParamStages();

// A value as a person writes it: choice name, true/false, integer, or shortest real.
std::string FormatParamValue(const ParamInfo& info, double value);
// Parses a value as `--set` and GUI scripts give it, with the reader params files use
// (core/params/params_io.hpp): the text read as the JSON scalar it spells (a bare word as a
// string), then checked for the row's kind. FormatParamValue's text parses back. False (and
// *error set, "expects ..., got X") when it does not fit the kind; the range is not checked
// here. Defined in params_io.cpp.
bool ParseParamValue(const ParamInfo& info, std::string_view text, double* value,
                     std::string* error);

// True when a's and b's value of this row differ.
bool ParamDiffers(const ParamInfo& info, const Params& a, const Params& b);

}  // namespace aw
