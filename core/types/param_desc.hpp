// Descriptor tables: one per parameter struct. A row says everything the GUI slider, the CLI
// `--set`, the params file and the report's parameter table need to know about one field, so
// those four can never drift apart.
#pragma once

#include <cmath>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace aw {

enum class ParamKind {
  kInt,     // integer slider, step >= 1
  kFloat,   // real slider
  kBool,    // checkbox; stored as 0/1 in the generic accessors
  kChoice,  // an enum; `choices` names the values 0..n-1 (names are used in JSON and --set)
};

template <class S>
struct FieldDesc {
  std::string_view key;   // field name within its stage, e.g. "threshold" (snake_case, unit suffix)
  ParamKind kind;         //
  double min;             // smallest allowed value (inclusive)
  double max;             // largest allowed value (inclusive)
  double step;            // slider step; also the granularity shown in the report
  std::string_view help;  // one line: meaning and unit
  double (*get)(const S&);
  void (*set)(S&, double);
  std::vector<std::string_view> choices = {};  // kChoice only
};

// Converts the generic double representation back into a field's own type.
template <class T>
T FromParamValue(double v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v != 0.0;
  } else if constexpr (std::is_enum_v<T>) {
    return static_cast<T>(static_cast<std::underlying_type_t<T>>(std::llround(v)));
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(std::llround(v));
  } else {
    return static_cast<T>(v);
  }
}

template <class T>
double ToParamValue(T v) {
  if constexpr (std::is_enum_v<T>) {
    return static_cast<double>(static_cast<std::underlying_type_t<T>>(v));
  } else {
    return static_cast<double>(v);
  }
}

// Appends "stage.key=value (allowed min..max)" for every field outside its range or not finite.
template <class S>
void CheckFieldRanges(const S& s, std::string_view stage, std::vector<std::string>* errors) {
  for (const auto& f : S::Fields()) {
    const double v = f.get(s);
    if (!std::isfinite(v) || v < f.min || v > f.max) {
      errors->push_back(std::string(stage) + "." + std::string(f.key) + "=" + std::to_string(v) +
                        " is out of range (allowed " + std::to_string(f.min) + ".." +
                        std::to_string(f.max) + ")");
    }
  }
}

}  // namespace aw

// One descriptor row for field `name` of struct `S`. Used inside S::Fields().
#define AW_PARAM(S, name, kind, lo, hi, step, help)                                      \
  ::aw::FieldDesc<S> {                                                                   \
#name, kind, lo, hi, step, help,                                                       \
        [](const S& s) { return ::aw::ToParamValue(s.name); },                             \
        [](S& s, double v) { s.name = ::aw::FromParamValue<decltype(S::name)>(v); }, {} \
  }

// A row for an enum field whose values 0..n-1 are named by the string list that follows.
#define AW_PARAM_CHOICE(S, name, help, ...)                                                 \
  ::aw::FieldDesc<S> {                                                                      \
#name, ::aw::ParamKind::kChoice, 0, static_cast<double>(std::vector<std::string_view>{    \
                                                                __VA_ARGS__}.size() - 1),     \
        1, help, [](const S& s) { return ::aw::ToParamValue(s.name); },                       \
        [](S& s, double v) { s.name = ::aw::FromParamValue<decltype(S::name)>(v); },          \
        std::vector<std::string_view>{ \
      __VA_ARGS__                                                                           \
    }                                                                                       \
  }
