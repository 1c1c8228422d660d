#include "core/io/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <string_view>

#include "core/common/error.hpp"
#include "core/common/read_file.hpp"

namespace aw {

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

CsvTable ParseCsvTable(const std::string& full_text, const std::string& source) {
  RejectNulBytes(full_text, source);
  const std::string_view text = StripUtf8Bom(full_text);
  CsvTable t;
  size_t pos = 0;
  int line_no = 0;
  std::vector<std::string_view> cells;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    cells.clear();
    for (size_t start = 0;;) {
      const size_t comma = line.find(',', start);
      if (comma == std::string_view::npos) {
        cells.push_back(line.substr(start));
        break;
      }
      cells.push_back(line.substr(start, comma - start));
      start = comma + 1;
    }
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    if (t.header.empty()) {
      for (std::string_view c : cells) {
        while (!c.empty() && c.front() == ' ') c.remove_prefix(1);
        while (!c.empty() && c.back() == ' ') c.remove_suffix(1);
        t.header.emplace_back(c);
      }
      continue;
    }
    if (cells.size() != t.header.size())
      throw Error(ExitCode::kInputError, where + "expected " + std::to_string(t.header.size()) +
                                             " fields, got " + std::to_string(cells.size()) +
                                             " in '" + QuoteInput(line) + "'");
    std::vector<double> row;
    row.reserve(cells.size());
    for (const std::string_view c : cells) {
      if (c.empty()) {
        row.push_back(std::nan(""));
        continue;
      }
      const std::string cell(c);
      char* stop = nullptr;
      const double v = std::strtod(cell.c_str(), &stop);
      if (stop == cell.c_str() || *stop != '\0')
        throw Error(ExitCode::kInputError, where + "not a number: '" + QuoteInput(c) + "'");
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
    t.line_numbers.push_back(line_no);
  }
  if (t.header.empty()) throw Error(ExitCode::kInputError, source + ": empty file (no header)");
  return t;
}

}  // namespace aw
