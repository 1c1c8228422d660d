#include "core/params/params_io.hpp"

#include <algorithm>
#include <cctype>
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

// A value for an out-of-range message: the table's format, or %g where that format cannot show
// it (an integer field given 1e30 would read as -9223372036854775808).
std::string ShownValue(const ParamInfo& info, double v) {
  if (std::fabs(v) < 1e15) return FormatParamValue(info, v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A value as an error message quotes it: its JSON text (strings in double quotes), at most ~200
// bytes, non-printable bytes escaped.
std::string Shown(const nlohmann::json& v) {
  return QuoteInput(v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

bool NamesNonFinite(const nlohmann::json& v) {
  if (!v.is_string()) return false;
  std::string s = v.get<std::string>();
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.erase(0, 1);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s == "nan" || s == "inf" || s == "infinity";
}

std::string NonFiniteMessage(const std::string& key, std::string_view literal) {
  return key + ": expects a finite number, got " + QuoteInput(literal);
}

// The literal of nlohmann's out_of_range.406 "number overflow parsing '1e999'", or empty.
std::string OverflowLiteral(const nlohmann::json::exception& e) {
  if (e.id != 406) return {};
  const std::string what = e.what();
  const auto open = what.find('\'');
  const auto close = what.rfind('\'');
  if (open == std::string::npos || close <= open) return {};
  return what.substr(open + 1, close - open - 1);
}

// The value of one row from a JSON value (the kind's type), without the range check. False and
// *why set ("expects ..., got X") otherwise.
bool ValueOfKind(const ParamInfo& info, const nlohmann::json& v, double* out, std::string* why) {
  switch (info.kind) {
    case ParamKind::kBool:
      if (v.is_boolean()) {
        *out = v.get<bool>() ? 1.0 : 0.0;
        return true;
      }
      *why = "expects true or false, got " + Shown(v);
      return false;
    case ParamKind::kChoice: {
      if (v.is_string()) {
        const std::string name = v.get<std::string>();
        for (size_t i = 0; i < info.choices.size(); ++i) {
          if (info.choices[i] == name) {
            *out = static_cast<double>(i);
            return true;
          }
        }
      }
      std::string names;
      for (auto c : info.choices) {
        if (!names.empty()) names += '|';
        names += c;
      }
      *why = "expects one of " + names + ", got " + Shown(v);
      return false;
    }
    case ParamKind::kInt:
      // An integer, or a real with an integral value (3.0, 1e3): the same number.
      if (v.is_number_unsigned()) {
        *out = static_cast<double>(v.get<unsigned long long>());
        return true;
      }
      if (v.is_number_integer()) {
        *out = static_cast<double>(v.get<long long>());
        return true;
      }
      if (v.is_number_float() && std::isfinite(v.get<double>()) &&
          v.get<double>() == std::floor(v.get<double>())) {
        *out = v.get<double>();
        return true;
      }
      *why = "expects an integer, got " + Shown(v);
      return false;
    case ParamKind::kFloat:
      if (v.is_number()) {
        *out = v.get<double>();
        return true;
      }
      *why = std::string(NamesNonFinite(v) ? "expects a finite number" : "expects a number") +
             ", got " + Shown(v);
      return false;
  }
  *why = "unknown kind";
  return false;
}

// The one check of a value for row `info`, from a params file or from --set text (read as a
// JSON scalar, ParamTextToJson): its kind, then its range. *message: one line naming the key.
bool ReadParamValue(const ParamInfo& info, const nlohmann::json& v, double* out,
                    std::string* message) {
  std::string why;
  if (!ValueOfKind(info, v, out, &why)) {
    *message = info.key + ": " + why;
    return false;
  }
  if (*out < info.min || *out > info.max) {
    *message = info.key + "=" + ShownValue(info, *out) + " is out of range (allowed " +
               FormatParamValue(info, info.min) + ".." + FormatParamValue(info, info.max) + ")";
    return false;
  }
  return true;
}

// --set text as the JSON value it spells: a JSON scalar (33, 1.5e-3, true, "fixed"), else the
// text as a string (a bare choice name: fixed). A number too large for a double sets
// *overflow (the JSON reader rejects it the same way, see ParseJsonStrict).
nlohmann::json ParamTextToJson(std::string_view text, bool* overflow) {
  *overflow = false;
  try {
    nlohmann::json v = nlohmann::json::parse(text.begin(), text.end());
    if (!v.is_structured()) return v;
  } catch (const nlohmann::json::exception& e) {
    if (!OverflowLiteral(e).empty()) *overflow = true;
  }
  return std::string(text);
}

}  // namespace

bool ParseParamValue(const ParamInfo& info, std::string_view text, double* value,
                     std::string* error) {
  bool overflow = false;
  const nlohmann::json v = ParamTextToJson(text, &overflow);
  if (overflow) {
    *error = "expects a finite number, got " + QuoteInput(text);
    return false;
  }
  return ValueOfKind(info, v, value, error);
}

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
      std::string message;
      if (!ReadParamValue(*info, value, &v, &message)) {
        errors->push_back(message);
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
  // Keys seen per open object; a key seen twice in one object is an error. `path`: the key
  // being read in each open object ("detect", "threshold"), for a value the lexer rejects.
  std::vector<std::set<std::string>> open_objects;
  std::vector<std::string> path;
  std::vector<std::string> duplicates;
  auto callback = [&](int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) {
      open_objects.emplace_back();
      path.emplace_back();
    } else if (event == E::object_end) {
      if (!open_objects.empty()) open_objects.pop_back();
      if (!path.empty()) path.pop_back();
    } else if (event == E::key && !open_objects.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!open_objects.back().insert(key).second) duplicates.push_back(key);
      path.back() = key;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), callback);
  } catch (const nlohmann::json::exception& e) {
    // A number beyond a double (1e999) in a field: named as --set names it.
    if (const std::string literal = OverflowLiteral(e); !literal.empty() && !path.empty()) {
      std::string key;
      for (const std::string& k : path) key += (key.empty() ? "" : ".") + k;
      errors->push_back(source + ": " + NonFiniteMessage(key, literal));
      return nullptr;
    }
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
    const std::string_view text = std::string_view(kv).substr(eq + 1);
    bool overflow = false;
    const nlohmann::json value = ParamTextToJson(text, &overflow);
    double v = 0;
    std::string message;
    if (overflow) {
      errors.push_back(NonFiniteMessage(key, text));
      continue;
    }
    if (!ReadParamValue(*info, value, &v, &message)) {
      errors.push_back(message);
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
