#include "core/params/params.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace aw {
namespace {

template <class S>
void AddStage(S Params::*member, int stage_index, std::vector<ParamInfo>* table) {
  for (const FieldDesc<S>& f : S::Fields()) {
    ParamInfo info;
    info.stage = S::kStage;
    info.key = info.stage + "." + std::string(f.key);
    info.field = f.key;
    info.stage_index = stage_index;
    info.kind = f.kind;
    info.min = f.min;
    info.max = f.max;
    info.step = f.step;
    info.help = f.help;
    info.choices = f.choices;
    auto get = f.get;
    auto set = f.set;
    info.get = [member, get](const Params& p) { return get(p.*member); };
    info.set = [member, set](Params& p, double v) { set(p.*member, v); };
    table->push_back(std::move(info));
  }
}

// The one list of stages, in pipeline order. Adding a stage struct to Params means adding it
// here; the table, Check() and everything built on them follow.
template <class V>
void VisitStages(V&& visit) {
  visit(&Params::features);
  visit(&Params::homography);
  visit(&Params::baseline);
  visit(&Params::tbd);
  visit(&Params::detect);
  visit(&Params::track);
  visit(&Params::hypothesis);
  visit(&Params::kalman);
  visit(&Params::warning);
  visit(&Params::collision);
  visit(&Params::video);
}

std::vector<ParamInfo> BuildTable() {
  std::vector<ParamInfo> table;
  int index = 0;
  VisitStages([&](auto member) { AddStage(member, index++, &table); });
  return table;
}

}  // namespace

std::vector<std::string> Params::Check() const {
  std::vector<std::string> errors;
  VisitStages([&](auto member) { (this->*member).Check(&errors); });
  return errors;
}

const std::vector<ParamInfo>& ParamTable() {
  static const std::vector<ParamInfo> table = BuildTable();
  return table;
}

const std::vector<std::string>& ParamStages() {
  static const std::vector<std::string> stages = [] {
    std::vector<std::string> s;
    for (const ParamInfo& p : ParamTable())
      if (s.empty() || s.back() != p.stage) s.push_back(p.stage);
    return s;
  }();
  return stages;
}

const ParamInfo* FindParam(std::string_view key) {
  for (const ParamInfo& p : ParamTable())
    if (p.key == key) return &p;
  return nullptr;
}

std::string FormatParamValue(const ParamInfo& info, double value) {
  switch (info.kind) {
    case ParamKind::kBool:
      return value != 0.0 ? "true" : "false";
    case ParamKind::kChoice: {
      const long long i = std::llround(value);
      if (i >= 0 && i < static_cast<long long>(info.choices.size()))
        return std::string(info.choices[static_cast<size_t>(i)]);
      return std::to_string(i);
    }
    case ParamKind::kInt:
      return std::to_string(std::llround(value));
    case ParamKind::kFloat:
      break;
  }
  // Shortest text that reads back to the same double.
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

bool ParamDiffers(const ParamInfo& info, const Params& a, const Params& b) {
  return info.get(a) != info.get(b);
}

}  // namespace aw
