#include "core/eval/suite.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/common/assets.hpp"
#include "core/synth/scenario.hpp"
#include "core/synth/synth_clip.hpp"

namespace aw {

namespace fs = std::filesystem;

std::string BundledScenarioDir() {
  return AssetsDir() + "/scenarios";
}

std::vector<std::string> ListScenarioFiles(const std::string& dir,
                                           const std::vector<std::string>& only) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".json") continue;
    const std::string name = e.path().stem().string();
    if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
    out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool EnsureScenarioClip(const std::string& scenario_file, const std::string& dir,
                        std::optional<std::uint64_t> seed) {
  if (fs::exists(dir + "/clip.mp4") && fs::exists(dir + "/gt_objects.json")) return false;
  synth::Scenario sc = synth::LoadScenario(scenario_file);
  if (seed) sc.seed = *seed;
  synth::SynthOptions so;
  so.out_dir = dir;
  synth::WriteSyntheticClip(sc, so);
  return true;
}

std::uint64_t ScenarioSeed(const std::string& scenario_file) {
  return synth::LoadScenario(scenario_file).seed;
}

namespace {

// "warned/approaching", or "n/a" when there is no approaching object.
std::string WarnedOf(int warned, int approaching) {
  if (approaching == 0) return "n/a";
  return std::to_string(warned) + "/" + std::to_string(approaching);
}

}  // namespace

std::string SuiteScore::WarnedText() const {
  return WarnedOf(approaching_warned, approaching);
}

SuiteScore ScoreSyntheticRun(const RunEvaluation& e) {
  SuiteScore s;
  s.lead_time_s = NAN;
  s.range_at_warning_m = NAN;
  for (const ObjectEventResult& r : e.events.objects)
    if (r.approaching && r.warned && !(r.time_to_closest_at_warning_s >= s.lead_time_s)) {
      s.lead_time_s = r.time_to_closest_at_warning_s;
      s.range_at_warning_m = r.range_at_warning_m;
    }
  s.approaching = e.events.approaching;
  s.approaching_warned = e.events.approaching_warned;
  s.false_warnings = e.events.false_warnings;
  s.false_warnings_per_min = e.events.false_warnings_per_min;
  s.mota = e.mot.mota;
  s.idf1 = e.mot.idf1;
  s.id_switches = e.mot.id_switches;
  return s;
}

std::string SeedSummary::WarnedText() const {
  return WarnedOf(approaching_warned, approaching);
}

SeedSummary SummarizeRenders(const std::vector<SuiteScore>& renders) {
  SeedSummary s;
  std::vector<double> leads;
  for (const SuiteScore& r : renders) {
    ++s.renders;
    s.approaching += r.approaching;
    s.approaching_warned += r.approaching_warned;
    s.false_warnings += r.false_warnings;
    if (std::isfinite(r.lead_time_s)) leads.push_back(r.lead_time_s);
  }
  s.lead_min_s = s.lead_median_s = s.lead_max_s = NAN;
  if (!leads.empty()) {
    std::sort(leads.begin(), leads.end());
    const size_t n = leads.size();
    s.lead_min_s = leads.front();
    s.lead_max_s = leads.back();
    s.lead_median_s = n % 2 ? leads[n / 2] : 0.5 * (leads[n / 2 - 1] + leads[n / 2]);
  }
  return s;
}

}  // namespace aw
