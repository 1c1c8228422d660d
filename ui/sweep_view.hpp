// A sweep folder (`aerowatch sweep --out DIR`) as the Sweep tab shows it: the parameter sets on
// lead time against false alerts, and every encounter's result under one set. Plain data read
// once when the folder is opened; no ImGui here (ui/panel_sweep.cpp draws it).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/sweep/sweep.hpp"

namespace aw::ui {

// One parameter set on the lead-against-false-alerts plot: sets whose median lead is known.
struct SweepPoint {
  size_t param_set = 0;
  double false_alerts_per_h = 0;  // 0 when the sweep has no non-threat flight time
  double median_lead_s = 0;
  bool pareto = false;  // sweep::ParetoFront over the plotted sets
};

// One encounter's result under one parameter set, as the encounter list shows it.
struct SweepEncounterRow {
  size_t clip = 0;
  std::string key;          // "SET/NAME"
  std::string description;  // geometry and target of a sampled encounter ("" for a folder clip)
  bool threat = false;      // the clip has an approaching object
  std::string result;       // "missed", "warned 2.31 s ahead", "2 false alerts", "quiet",
                            // "failed: ERROR", "not run"
  // Worse first: missed threats (0), warned threats by lead (0 + lead s), non-threats with false
  // alerts (1e6 - count), quiet non-threats (2e6), failed (3e6), not run (4e6).
  double badness = 0;
};

struct SweepView {
  std::string dir;
  sweep::Plan plan;
  std::vector<std::vector<nlohmann::json>> results;  // [clip][param set]; null: not run
  nlohmann::ordered_json summary;                    // sweep::Summarize of `results`
  std::vector<std::string> descriptions;             // sweep::EncounterDescription per clip
  // Derived once by LoadSweepView (the tab draws them every frame): SweepPoints, and
  // SweepEncounterRows of every parameter set.
  std::vector<SweepPoint> points;
  std::vector<std::vector<SweepEncounterRow>> rows;  // [param set]
};

// True when `path` is a folder holding a sweep's plan.json.
bool IsSweepFolder(const std::string& path);
// Reads the plan, every task's result and scores them (nothing is written), and fills the points
// and rows. Throws aw::Error naming the folder when it is not a sweep folder or its plan is
// malformed.
SweepView LoadSweepView(const std::string& dir);

// The plotted sets of `view` (its plan and summary), with their Pareto flags.
std::vector<SweepPoint> SweepPoints(const SweepView& view);

// Every clip of the plan under parameter set `pset`, worst first (ties in plan order).
std::vector<SweepEncounterRow> SweepEncounterRows(const SweepView& view, size_t pset);

}  // namespace aw::ui
