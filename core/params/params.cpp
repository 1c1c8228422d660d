#include "core/params/params.hpp"

#include <charconv>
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
  visit(&Params::detect);
  visit(&Params::support);
  visit(&Params::track);
  visit(&Params::hypothesis);
  visit(&Params::kalman);
  visit(&Params::looming);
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

bool ParseParamValue(const ParamInfo& info, std::string_view text, double* value,
                     std::string* error) {
  switch (info.kind) {
    case ParamKind::kBool:
      if (text == "true" || text == "1") {
        *value = 1.0;
        return true;
      }
      if (text == "false" || text == "0") {
        *value = 0.0;
        return true;
      }
      *error = "expects true or false, got '" + std::string(text) + "'";
      return false;
    case ParamKind::kChoice: {
      for (size_t i = 0; i < info.choices.size(); ++i) {
        if (info.choices[i] == text) {
          *value = static_cast<double>(i);
          return true;
        }
      }
      std::string names;
      for (auto c : info.choices) {
        if (!names.empty()) names += '|';
        names += c;
      }
      *error = "expects one of " + names + ", got '" + std::string(text) + "'";
      return false;
    }
    case ParamKind::kInt: {
      long long v = 0;
      auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec != std::errc() || ptr != text.data() + text.size()) {
        *error = "expects an integer, got '" + std::string(text) + "'";
        return false;
      }
      *value = static_cast<double>(v);
      return true;
    }
    case ParamKind::kFloat: {
      const std::string s(text);
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size()) {
        *error = "expects a number, got '" + s + "'";
        return false;
      }
      if (!std::isfinite(v)) {
        *error = "expects a finite number, got '" + s + "'";
        return false;
      }
      *value = v;
      return true;
    }
  }
  *error = "unknown kind";
  return false;
}

bool ParamDiffers(const ParamInfo& info, const Params& a, const Params& b) {
  return info.get(a) != info.get(b);
}

}  // namespace aw
