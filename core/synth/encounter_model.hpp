// A Monte Carlo encounter model: distributions (a JSON file, docs/encounters.md) over the
// geometry of an encounter between the camera's aircraft and one other object, the object's kind,
// size and look, and the scene and imaging chain. Sampling turns (model, seed, index) into a
// scenario (scenario.hpp, one object of trajectory kind "encounter") that the renderer draws, and
// a label: threat when the true miss distance is under threat.miss_m and the closest approach
// falls inside the clip.
//
// Frames: the camera's aircraft flies straight and level along +x at its sampled altitude;
// relative quantities are in its heading frame (forward, right, up), metres and seconds.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/synth/scenario.hpp"

namespace aw::synth {

// A scalar distribution: uniform on [min, max], log-uniform when log (min > 0), a constant when
// min == max. In the file: a number (constant) or {"min", "max", "log"}.
struct Dist {
  double min = 0, max = 0;
  bool log = false;
};

// Weighted named choices (weights > 0, normalised when drawn).
template <typename T>
struct Choices {
  std::vector<std::string> names;
  std::vector<double> weights;
  std::vector<T> items;
};

struct GeometrySpec {
  // Heading of the object relative to the camera aircraft's (deg, 0 = same direction, 180 =
  // head-on); with mirror, the sign is drawn at random (from the left or the right).
  Dist relative_heading_deg;
  bool mirror = false;
  Dist miss_m;  // miss distance at closest approach
  // The closest approach lies before the clip (the object moves away for the whole clip).
  bool receding = false;
  // Closing-speed bounds of this geometry (the model's closing_speed_mps when absent).
  Dist closing_speed_mps;
  bool has_closing_speed = false;
};

struct TargetKind {
  std::string model;  // silhouette (ObjectSpec::model)
  Dist span_m;
  Dist speed_mps;
  Dist first_visibility_range_m;  // range where it can first be seen (the clip starts there)
  Choices<Eigen::Vector3d> colors_rgb;
  double flap_hz = 0;  // birds: wing beat
};

struct GroundKind {
  double buildings = 0.5, trees = 0.5, roads = 0.5;
  double m_per_px = 0.5;
};

struct SkyKind {
  Eigen::Vector3d zenith_rgb{70, 120, 200};
  Eigen::Vector3d horizon_rgb{190, 205, 220};
  Dist clouds;
};

struct SunlitSide {
  double shade_below = 0.72, shade_above = 1.0;  // ObjectSpec::shade_below/above
  double gain = 1.0;                             // exposure gain (a low or bright sun)
};

struct EncounterModel {
  std::string source;  // the file (for messages)
  std::string name;
  double fps = 30;
  double max_duration_s = 10;  // clip length cap
  Dist after_cpa_s;            // the clip ends this long after the closest approach
  Dist receding_duration_s;    // clip length of receding encounters
  double threat_miss_m = 150;  // label: threat iff miss < this and the CPA is inside the clip
  Dist closing_speed_mps;      // bounds: draws outside are redrawn
  Dist relative_climb_mps;     // vertical relative speed (object minus own)
  Choices<GeometrySpec> geometries;
  Choices<TargetKind> targets;
  Choices<SunlitSide> sunlit;
  Dist own_altitude_m, own_speed_mps;
  Dist camera_pitch_deg, hfov_deg;
  Choices<GroundKind> grounds;
  Choices<SkyKind> skies;
  Dist visibility_m;
  Dist shake_deg;  // RMS roll, pitch, yaw jitter (each drawn)
  Dist flicker_amp, flicker_hz, random_gain_amp;
  Dist noise_sigma, crf;
  Dist blur_exposure;         // ImagingSpec::blur_exposure
  int blur_samples = 3;       // ImagingSpec::blur_samples
  int ground_size_px = 1024;  // GroundSpec::size_px (texture setup cost grows with its square)
  Choices<std::pair<int, int>> resolutions;  // width, height
};

// Parses and validates a model; errors throw aw::Error(kInputError) "SOURCE: key 'a.b': problem".
EncounterModel ParseEncounterModel(const nlohmann::json& j, const std::string& source);
EncounterModel LoadEncounterModel(const std::string& path);
// assets/encounters/default.json of the source tree this binary was built from.
std::string DefaultEncounterModelPath();

// One sampled encounter: the scenario to render and what it is.
struct Encounter {
  int index = 0;
  uint64_t seed = 0;  // the scenario's seed (noise, texture, shake), from (model seed, index)
  std::string geometry, target;
  double relative_heading_deg = 0;
  double miss_m = 0;      // true miss distance
  double cpa_time_s = 0;  // time of closest approach from the clip start (may be < 0)
  double closing_speed_mps = 0;
  double first_visibility_range_m = 0;
  double start_range_m = 0;  // range at the clip's first frame (nearer when the clip is capped)
  double duration_s = 0;
  bool threat = false;
  nlohmann::ordered_json scenario_json;  // the scenario file's content
  Scenario scenario;                     // parsed from scenario_json
};

// Deterministic in (model, seed, index): the same triple always gives the same encounter, and
// encounters of one seed do not depend on each other. Throws aw::Error(kInputError) when the
// model admits no valid encounter (every draw rejected).
Encounter SampleEncounter(const EncounterModel& model, uint64_t seed, int index);

// encounter.json: the label and the drawn values.
nlohmann::ordered_json EncounterJson(const Encounter& e);

// Per frame truth of the sampled object: range, range rate, tau = range / closing rate (time to
// collision at the current closing rate; empty while opening), time to closest approach. CSV
// text with header frame,time_s,range_m,range_rate_mps,tau_s,tca_s.
std::string EncounterTruthCsv(const Encounter& e);

// Renders the encounter into dir: the clip and truth files of WriteSyntheticClip, plus
// scenario.json (re-render with `aerowatch synth`), encounter.json and truth.csv. Returns the
// render's wall seconds.
double WriteEncounter(const Encounter& e, const std::string& dir);

}  // namespace aw::synth
