// Fuzzes the scenario parser: any bytes either parse into a valid scenario or throw
// aw::Error(kInputError); nothing else escapes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"
#include "core/params/params_io.hpp"
#include "core/synth/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> errors;
  const nlohmann::json j = aw::ParseJsonStrict(text, "fuzz.json", &errors);
  if (!errors.empty()) return 0;
  try {
    const aw::synth::Scenario s = aw::synth::ParseScenario(j, "fuzz.json");
    if (s.width_px <= 0 || s.height_px <= 0 || s.frame_count() <= 0) std::abort();
  } catch (const aw::Error& e) {
    if (e.code() != aw::ExitCode::kInputError) std::abort();
  }
  return 0;
}
