// The generic CSV table: a header row, then numeric cells (the detect folders' frames.csv and
// detections.csv, eval's tables, gt_frames.csv). No quoting; a leading UTF-8 byte order mark is
// skipped; a NUL byte anywhere is an error (never an early end).
#pragma once

#include <string>
#include <vector>

namespace aw {

// A small CSV table with a header row: column lookup by name, numeric cells.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> line_numbers;              // rows[i] came from line line_numbers[i] (1-based)
  int Column(const std::string& name) const;  // -1 when absent
};

// Parses text with a header line; every other cell must be numeric (empty = NaN). Throws
// aw::Error(kInputError) "SOURCE:LINE: problem", quoting at most ~200 bytes of the input.
CsvTable ParseCsvTable(const std::string& text, const std::string& source);

}  // namespace aw
