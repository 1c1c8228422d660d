// Fuzzes the MOTChallenge csv reader: any bytes either parse or throw aw::Error(kInputError);
// what parses is finite and re-reads from the writer's text to the same frames and ids.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/common/error.hpp"
#include "core/io/mot_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto rows = aw::ParseMotCsv(text, "fuzz.csv");
    for (const aw::MotRow& r : rows) {
      if (r.frame < 1 || !std::isfinite(r.x_px) || !std::isfinite(r.w_px) || r.w_px < 0)
        std::abort();
    }
    const auto again = aw::ParseMotCsv(aw::FormatTracksCsv(rows), "again.csv");
    if (again.size() != rows.size()) std::abort();
    for (size_t i = 0; i < rows.size(); ++i)
      if (again[i].frame != rows[i].frame || again[i].id != rows[i].id) std::abort();
  } catch (const aw::Error& e) {
    if (e.code() != aw::ExitCode::kInputError) std::abort();
  }
  return 0;
}
