#include "ui/sweep_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace aw::ui {

bool IsSweepFolder(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec) &&
         std::filesystem::is_regular_file(std::filesystem::path(path) / "plan.json", ec);
}

SweepView LoadSweepView(const std::string& dir) {
  SweepView v;
  v.plan = sweep::LoadPlan(dir);
  v.dir = v.plan.dir;
  v.results = sweep::LoadResults(v.plan);
  v.summary = sweep::Summarize(v.plan, v.results);
  for (const sweep::ClipEntry& c : v.plan.clips)
    v.descriptions.push_back(sweep::EncounterDescription(c));
  v.points = SweepPoints(v);
  for (size_t p = 0; p < v.plan.param_sets.size(); ++p) v.rows.push_back(SweepEncounterRows(v, p));
  return v;
}

std::vector<SweepPoint> SweepPoints(const SweepView& view) {
  std::vector<SweepPoint> points;
  const auto& sets = view.summary["param_sets"];
  for (size_t p = 0; p < sets.size(); ++p) {
    const auto& s = sets[p];
    if (!s["median_lead_s"].is_number()) continue;
    SweepPoint pt;
    pt.param_set = p;
    pt.median_lead_s = s["median_lead_s"].get<double>();
    pt.false_alerts_per_h =
        s["false_alerts_per_hour"].is_number() ? s["false_alerts_per_hour"].get<double>() : 0.0;
    points.push_back(pt);
  }
  std::vector<std::pair<double, double>> fa_lead;
  for (const SweepPoint& p : points) fa_lead.push_back({p.false_alerts_per_h, p.median_lead_s});
  const std::vector<bool> front = sweep::ParetoFront(fa_lead);
  for (size_t i = 0; i < points.size(); ++i) points[i].pareto = front[i];
  return points;
}

std::vector<SweepEncounterRow> SweepEncounterRows(const SweepView& view, size_t pset) {
  std::vector<SweepEncounterRow> rows;
  for (size_t c = 0; c < view.plan.clips.size(); ++c) {
    SweepEncounterRow row;
    row.clip = c;
    row.key = view.plan.clips[c].key;
    row.description = c < view.descriptions.size() ? view.descriptions[c] : "";
    const nlohmann::json* r = pset < view.results[c].size() ? &view.results[c][pset] : nullptr;
    if (r == nullptr || r->is_null()) {
      row.result = "not run";
      row.badness = 4e6;
    } else if (r->value("status", "") != "ok") {
      row.result = "failed: " + r->value("error", std::string("no reason given"));
      row.badness = 3e6;
    } else {
      const nlohmann::json& ap = (*r)["approaches"];
      row.threat = !ap.empty();
      if (row.threat) {
        // The clip is as bad as its worst approach: a miss, else the shortest lead.
        bool missed = false;
        double lead = std::numeric_limits<double>::infinity();
        for (const nlohmann::json& a : ap) {
          if (!a.value("warned", false))
            missed = true;
          else if (a["lead_s"].is_number())
            lead = std::min(lead, a["lead_s"].get<double>());
        }
        char buf[64];
        if (missed) {
          row.result = ap.size() > 1 ? "missed an approach" : "missed";
          row.badness = 0;
        } else {
          std::snprintf(buf, sizeof buf, "warned %.2f s ahead", std::isfinite(lead) ? lead : 0.0);
          row.result = buf;
          row.badness = std::isfinite(lead) ? lead : 0.0;
        }
      } else {
        const int fa = r->value("false_alerts", 0);
        if (fa > 0) {
          row.result = std::to_string(fa) + (fa == 1 ? " false alert" : " false alerts");
          row.badness = 1e6 - fa;
        } else {
          row.result = "quiet";
          row.badness = 2e6;
        }
      }
    }
    rows.push_back(std::move(row));
  }
  std::stable_sort(
      rows.begin(), rows.end(),
      [](const SweepEncounterRow& a, const SweepEncounterRow& b) { return a.badness < b.badness; });
  return rows;
}

}  // namespace aw::ui
