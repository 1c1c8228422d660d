#include "core/params/params_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/common/read_file.hpp"

namespace aw {
namespace {

constexpr const char* kVersionKey = "aerowatch_params";

std::string JoinMessages(const std::vector<std::string>& errors) {
  std::string out;
  for (const std::string& e : errors) {
    if (!out.empty()) out += "; ";
    out += e;
  }
  return out;
}

// Reads one JSON value for a row; false and *error set on a type mismatch.
bool JsonToValue(const ParamInfo& info, const nlohmann::json& v, double* out, std::string* error) {
  switch (info.kind) {
    case ParamKind::kBool:
      if (!v.is_boolean()) {
        *error = "expects true or false";
        return false;
      }
      *out = v.get<bool>() ? 1.0 : 0.0;
      return true;
    case ParamKind::kChoice:
      if (!v.is_string()) {
        *error = "expects a string naming a choice";
        return false;
      }
      return ParseParamValue(info, v.get<std::string>(), out, error);
    case ParamKind::kInt:
      if (v.is_number_integer()) {
        *out = static_cast<double>(v.get<long long>());
        return true;
      }
      if (v.is_number_float() && std::isfinite(v.get<double>()) &&
          v.get<double>() == std::floor(v.get<double>())) {
        *out = v.get<double>();
        return true;
      }
      *error = "expects an integer";
      return false;
    case ParamKind::kFloat:
      if (!v.is_number()) {
        *error = "expects a number";
        return false;
      }
      *out = v.get<double>();
      if (!std::isfinite(*out)) {
        *error = "expects a finite number";
        return false;
      }
      return true;
  }
  *error = "unknown kind";
  return false;
}

// A value for an out-of-range message: the table's format, or %g where that format cannot show
// it (an integer field given 1e30 would read as -9223372036854775808).
std::string ShownValue(const ParamInfo& info, double v) {
  if (std::fabs(v) < 1e15) return FormatParamValue(info, v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

nlohmann::json ParamsToJson(const Params& params) {
  nlohmann::json j = nlohmann::json::object();
  j[kVersionKey] = 1;
  for (const ParamInfo& info : ParamTable()) {
    const double v = info.get(params);
    nlohmann::json& slot = j[info.stage][std::string(info.field)];
    switch (info.kind) {
      case ParamKind::kBool:
        slot = v != 0.0;
        break;
      case ParamKind::kChoice:
        slot = FormatParamValue(info, v);
        break;
      case ParamKind::kInt:
        slot = std::llround(v);
        break;
      case ParamKind::kFloat:
        slot = v;
        break;
    }
  }
  return j;
}

void ApplyParamsJson(const nlohmann::json& j, Params* params, std::vector<std::string>* errors) {
  if (!j.is_object()) {
    errors->push_back("expected a JSON object at the top level");
    return;
  }
  const auto& stages = ParamStages();
  for (const auto& [stage, body] : j.items()) {
    if (stage == kVersionKey) {
      if (!body.is_number_integer() || body.get<long long>() != 1)
        errors->push_back(std::string(kVersionKey) + ": unsupported version (expected 1)");
      continue;
    }
    if (std::find(stages.begin(), stages.end(), stage) == stages.end()) {
      errors->push_back(stage + ": unknown stage");
      continue;
    }
    if (!body.is_object()) {
      errors->push_back(stage + ": expected an object of fields");
      continue;
    }
    for (const auto& [field, value] : body.items()) {
      const std::string key = stage + "." + field;
      const ParamInfo* info = FindParam(key);
      if (info == nullptr) {
        errors->push_back(key + ": unknown key");
        continue;
      }
      double v = 0;
      std::string why;
      if (!JsonToValue(*info, value, &v, &why)) {
        errors->push_back(key + ": " + why + ", got " + value.dump());
        continue;
      }
      if (v < info->min || v > info->max) {
        errors->push_back(key + "=" + ShownValue(*info, v) + " is out of range (allowed " +
                          FormatParamValue(*info, info->min) + ".." +
                          FormatParamValue(*info, info->max) + ")");
        continue;
      }
      info->set(*params, v);
    }
  }
}

nlohmann::json ParseJsonStrict(std::string_view text, const std::string& source,
                               std::vector<std::string>* errors) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    errors->push_back(source + ": empty file, expected a JSON object");
    return nullptr;
  }
  if (const size_t nul = text.find('\0'); nul != std::string_view::npos) {
    // nlohmann's parser would stop there and accept what came before.
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n');
    errors->push_back(source + ":" + std::to_string(line) + ": NUL byte (text files hold none)");
    return nullptr;
  }
  // Keys seen per open object; a key seen twice in one object is an error.
  std::vector<std::set<std::string>> open_objects;
  std::vector<std::string> duplicates;
  auto callback = [&](int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) {
      open_objects.emplace_back();
    } else if (event == E::object_end) {
      if (!open_objects.empty()) open_objects.pop_back();
    } else if (event == E::key && !open_objects.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!open_objects.back().insert(key).second) duplicates.push_back(key);
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), callback);
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 2: ..." -> keep the tail;
    // out_of_range.406 "number overflow parsing '1e999'" stays whole.
    const auto pos = what.find("parse error");
    errors->push_back(source + ": not valid JSON (" +
                      (pos == std::string::npos ? what : what.substr(pos)) + ")");
    return nullptr;
  }
  for (const std::string& d : duplicates) errors->push_back(source + ": duplicate key '" + d + "'");
  if (!duplicates.empty()) return nullptr;
  return j;
}

void ApplyParamsText(std::string_view text, const std::string& source, Params* params) {
  std::vector<std::string> errors;
  nlohmann::json j = ParseJsonStrict(text, source, &errors);
  Params applied = *params;
  if (errors.empty()) {
    std::vector<std::string> field_errors;
    ApplyParamsJson(j, &applied, &field_errors);
    for (const std::string& e : field_errors) errors.push_back(e);
  }
  if (!errors.empty()) {
    // Source-level messages already carry the source; field messages get it prefixed once.
    const bool prefixed = errors.front().rfind(source + ":", 0) == 0;
    throw Error(ExitCode::kBadParams,
                prefixed ? JoinMessages(errors) : source + ": " + JoinMessages(errors));
  }
  RequireValid(applied, source);
  *params = applied;
}

Params LoadParamsText(std::string_view text, const std::string& source) {
  Params params;
  ApplyParamsText(text, source, &params);
  return params;
}

void ApplyParamsFile(const std::string& path, Params* params) {
  std::string text;
  try {
    text = ReadInputFile(path, kParamsFileMaxBytes);
  } catch (const Error& e) {
    throw Error(ExitCode::kBadParams, std::string("params file ") + e.what());
  }
  ApplyParamsText(text, path, params);
}

Params LoadParamsFile(const std::string& path) {
  Params params;
  ApplyParamsFile(path, &params);
  return params;
}

void SaveParamsFile(const Params& params, const std::string& path) {
  WriteFileAtomic(path, ParamsToJson(params).dump(2) + "\n");
}

void ApplyOverrides(const std::vector<std::string>& overrides, Params* params) {
  std::vector<std::string> errors;
  for (const std::string& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      errors.push_back("'" + kv + "': expected stage.field=value");
      continue;
    }
    const std::string key = kv.substr(0, eq);
    const ParamInfo* info = FindParam(key);
    if (info == nullptr) {
      errors.push_back(key + ": unknown key");
      continue;
    }
    double v = 0;
    std::string why;
    if (!ParseParamValue(*info, std::string_view(kv).substr(eq + 1), &v, &why)) {
      errors.push_back(key + ": " + why);
      continue;
    }
    if (v < info->min || v > info->max) {
      errors.push_back(key + "=" + ShownValue(*info, v) + " is out of range (allowed " +
                       FormatParamValue(*info, info->min) + ".." +
                       FormatParamValue(*info, info->max) + ")");
      continue;
    }
    info->set(*params, v);
  }
  if (!errors.empty()) throw Error(ExitCode::kBadParams, "--set: " + JoinMessages(errors));
  RequireValid(*params, "--set");
}

void RequireValid(const Params& params, const std::string& source) {
  const std::vector<std::string> errors = params.Check();
  if (!errors.empty()) throw Error(ExitCode::kBadParams, source + ": " + JoinMessages(errors));
}

}  // namespace aw
