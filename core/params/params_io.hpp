// Parameter files (JSON) and `--set stage.field=value` overrides.
//
// File layout: {"aerowatch_params": 1, "features": {"target_total": 300, ...}, "detect": {...}}.
// Every stage object and every field is optional (absent = default). Choices are written by
// name ("adaptive"), booleans as true/false. Unknown stages or keys, wrong types, non-finite or
// out-of-range values and duplicate keys are rejected; every bad key is named in one message.
//
// A file's value and a `--set` value go through one reader: `--set` text is read as the JSON
// scalar it spells (a bare word as a string, so choice names need no quotes), so both accept
// the same spellings (JSON numbers, true/false, integers also as integral reals such as 3.0 or
// 1e3) and reject the rest with the same message, "stage.field: expects ..., got X",
// "stage.field: expects a finite number, got 1e999" or "stage.field=V is out of range (allowed
// a..b)", after the source ("--set: ", "FILE: ").
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/params.hpp"

namespace aw {

// The full parameter set as JSON, every field present.
nlohmann::json ParamsToJson(const Params& params);

// Applies the fields present in `j` on top of `*params`. Appends one message per bad key.
void ApplyParamsJson(const nlohmann::json& j, Params* params, std::vector<std::string>* errors);

// Parses JSON text, rejecting duplicate keys at any depth. Appends messages and returns a null
// json on failure. `source` names the input in the messages (a file path, "--set").
nlohmann::json ParseJsonStrict(std::string_view text, const std::string& source,
                               std::vector<std::string>* errors);

// Reads a params file over the defaults. Throws aw::Error(kBadParams) naming the file and every
// bad key (including values that fail Params::Check()).
Params LoadParamsFile(const std::string& path);
Params LoadParamsText(std::string_view text, const std::string& source);
// The same over *params instead of the defaults (the fields the file holds replace those of
// *params, the rest stay); *params is unchanged when it throws.
void ApplyParamsFile(const std::string& path, Params* params);
void ApplyParamsText(std::string_view text, const std::string& source, Params* params);

// Writes every field, atomically (temporary file, then rename). Throws aw::Error(kOutputError).
void SaveParamsFile(const Params& params, const std::string& path);

// Applies "stage.field=value" overrides in order. Throws aw::Error(kBadParams) naming every bad
// override, or any field then failing Params::Check().
void ApplyOverrides(const std::vector<std::string>& overrides, Params* params);

// Throws aw::Error(kBadParams) when params.Check() reports anything; `source` prefixes it.
void RequireValid(const Params& params, const std::string& source);

}  // namespace aw
