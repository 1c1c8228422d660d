// The bundled scenario suite: which scenarios there are, their rendered clips, and the one-line
// score of a tracking run on a synthetic clip. Shared by `aerowatch eval-suite` and
// `aerowatch report-suite` so both compute the same numbers the same way.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/eval/track_eval.hpp"

namespace aw {

// The scenarios folder of the assets (core/common/assets.hpp); Error when there are no assets.
std::string BundledScenarioDir();

// The *.json scenario files in `dir`, sorted by name; only those whose stem is in `only` when
// `only` is not empty. Empty when the folder does not exist.
std::vector<std::string> ListScenarioFiles(const std::string& dir,
                                           const std::vector<std::string>& only = {});

// Renders the scenario into `dir` (core/synth: clip.mp4, gt.csv, gt_objects.json, ...) unless
// dir already holds clip.mp4 and gt_objects.json; with `seed`, in place of the scenario's own
// (noise, texture, shake: another render of the same encounter). Returns true when it rendered.
// Throws aw::Error naming the scenario file (bad scenario) or the folder (not writable).
bool EnsureScenarioClip(const std::string& scenario_file, const std::string& dir,
                        std::optional<std::uint64_t> seed = std::nullopt);

// The seed a scenario file renders with when none is given.
std::uint64_t ScenarioSeed(const std::string& scenario_file);

// The suite's per-run numbers for a synthetic clip (its gt_objects.json gives approach labels).
struct SuiteScore {
  int approaching = 0;         // approaching objects in the ground truth
  int approaching_warned = 0;  // of them, warned at least once
  // Of the warned approaching objects, the shortest lead (the worst case): time from the first
  // warning to the closest approach (s), and the range then (m). NaN when none was warned.
  double lead_time_s = 0;
  double range_at_warning_m = 0;
  int false_warnings = 0;
  double false_warnings_per_min = 0;
  double mota = 0;
  double idf1 = 0;
  long long id_switches = 0;
  // "warned/approaching", or "n/a" when the clip has no approaching object.
  std::string WarnedText() const;
};
SuiteScore ScoreSyntheticRun(const RunEvaluation& e);

// One scenario's scores over several renders (its own seed and others): how robust a lead is.
struct SeedSummary {
  int renders = 0;
  int approaching = 0, approaching_warned = 0;  // summed over the renders
  // Over the renders that warned an approaching object, of their shortest leads (s); NaN when
  // none did.
  double lead_min_s = 0, lead_median_s = 0, lead_max_s = 0;
  int false_warnings = 0;  // summed over the renders
  std::string WarnedText() const;
};
SeedSummary SummarizeRenders(const std::vector<SuiteScore>& renders);

}  // namespace aw
