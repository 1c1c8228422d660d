#include "core/io/mot_io.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/common/read_file.hpp"

namespace aw {

const char* ObjectClassName(ObjectClass c) {
  switch (c) {
    case ObjectClass::kAirplane:
      return "airplane";
    case ObjectClass::kHelicopter:
      return "helicopter";
    case ObjectClass::kDrone:
      return "drone";
    case ObjectClass::kBird:
      return "bird";
    case ObjectClass::kGroundVehicle:
      return "ground_vehicle";
    case ObjectClass::kUnknown:
      break;
  }
  return "unknown";
}

std::vector<MotRow> ParseMotCsv(std::string_view text, const std::string& source) {
  RejectNulBytes(text, source);
  text = StripUtf8Bom(text);
  std::vector<MotRow> rows;
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;

    std::vector<double> f;
    size_t start = 0;
    bool bad = false;
    while (start <= line.size()) {
      size_t comma = line.find(',', start);
      if (comma == std::string::npos) comma = line.size();
      const std::string field = line.substr(start, comma - start);
      char* stop = nullptr;
      const double v = std::strtod(field.c_str(), &stop);
      const bool trailing_ok =
          stop != field.c_str() && std::string(stop).find_first_not_of(" \t") == std::string::npos;
      if (!trailing_ok || !std::isfinite(v)) {
        bad = true;
        break;
      }
      f.push_back(v);
      start = comma + 1;
      if (comma == line.size()) break;
    }
    auto fail = [&](const std::string& why) {
      throw Error(ExitCode::kInputError, source + ":" + std::to_string(line_no) + ": " + why +
                                             " in '" + QuoteInput(line) + "'");
    };
    if (bad) fail("not a number");
    if (f.size() < 6 || f.size() > 10) fail("expected 6 to 10 comma-separated fields");
    MotRow r;
    if (f[0] < 1 || f[0] != std::floor(f[0]) || f[0] > 1e9) fail("frame must be an integer >= 1");
    if (f[1] != std::floor(f[1]) || std::fabs(f[1]) > 1e9) fail("id must be an integer");
    r.frame = static_cast<int>(f[0]);
    r.id = static_cast<int>(f[1]);
    r.x_px = f[2];
    r.y_px = f[3];
    r.w_px = f[4];
    r.h_px = f[5];
    if (r.w_px < 0 || r.h_px < 0) fail("negative box size");
    if (f.size() > 6) r.conf = f[6];
    if (f.size() > 7) {
      if (std::fabs(f[7]) > 1e9) fail("class out of range");
      r.cls = static_cast<int>(f[7]);
    }
    if (f.size() > 8) r.visibility = f[8];
    rows.push_back(r);
  }
  return rows;
}

std::vector<MotRow> ReadMotCsv(const std::string& path) {
  return ParseMotCsv(ReadInputFile(path, kTableFileMaxBytes), path);
}

namespace {
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}
}  // namespace

std::string FormatGtCsv(const std::vector<MotRow>& rows) {
  std::string out;
  for (const MotRow& r : rows) {
    out += std::to_string(r.frame) + "," + std::to_string(r.id) + "," + Num(r.x_px) + "," +
           Num(r.y_px) + "," + Num(r.w_px) + "," + Num(r.h_px) + "," +
           std::to_string(static_cast<int>(std::lround(r.conf))) + "," + std::to_string(r.cls) +
           "," + Num(r.visibility) + "\n";
  }
  return out;
}

std::string FormatTracksCsv(const std::vector<MotRow>& rows) {
  std::string out;
  for (const MotRow& r : rows) {
    char conf[32];
    std::snprintf(conf, sizeof conf, "%.4f", r.conf);
    out += std::to_string(r.frame) + "," + std::to_string(r.id) + "," + Num(r.x_px) + "," +
           Num(r.y_px) + "," + Num(r.w_px) + "," + Num(r.h_px) + "," + conf + ",-1,-1,-1\n";
  }
  return out;
}

}  // namespace aw
