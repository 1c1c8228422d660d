// Fuzzes the params file parser: any bytes either load or throw aw::Error(kBadParams).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/common/error.hpp"
#include "core/params/params_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const aw::Params p = aw::LoadParamsText(text, "fuzz.json");
    // Whatever loads must be valid and survive a round trip.
    if (!p.Check().empty()) std::abort();
    const aw::Params again = aw::LoadParamsText(aw::ParamsToJson(p).dump(), "again.json");
    for (const aw::ParamInfo& info : aw::ParamTable())
      if (info.get(again) != info.get(p)) std::abort();
  } catch (const aw::Error& e) {
    if (e.code() != aw::ExitCode::kBadParams) std::abort();
  }
  return 0;
}
