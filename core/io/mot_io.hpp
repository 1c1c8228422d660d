// MOTChallenge text files: ground truth (`gt.csv`) and tracker output (`tracks.csv`).
//
// Ground truth rows: frame,id,x,y,w,h,consider,class,visibility
// Tracker rows:      frame,id,x,y,w,h,conf,-1,-1,-1
// frame is 1-based; x, y the top-left corner in pixels (0-based image coordinates); w, h in
// pixels. Class ids (assets/clips/real/README.md): 1 airplane, 2 helicopter, 3 drone, 4 bird,
// 5 ground vehicle. The writer emits exactly the layout TrackEval's MOTChallenge reader takes.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace aw {

enum class ObjectClass : int {
  kUnknown = 0,
  kAirplane = 1,
  kHelicopter = 2,
  kDrone = 3,
  kBird = 4,
  kGroundVehicle = 5,
};
const char* ObjectClassName(ObjectClass c);

struct MotRow {
  int frame = 0;  // 1-based
  int id = 0;
  double x_px = 0, y_px = 0, w_px = 0, h_px = 0;
  double conf = 1.0;       // gt: "consider" flag (0/1); tracks: confidence
  int cls = -1;            // gt: class id; tracks: -1
  double visibility = -1;  // gt: visibility 0..1; tracks: -1
};

// Parses MOTChallenge rows (6 to 10 comma-separated fields; missing trailing fields take the
// defaults above). Blank lines are skipped. Throws aw::Error(kInputError) naming `source` and
// the 1-based line of the first malformed row (non-numeric, non-finite, frame < 1, w/h < 0).
std::vector<MotRow> ParseMotCsv(std::string_view text, const std::string& source);
// Reads a file; errors as ParseMotCsv, plus a missing/unreadable file.
std::vector<MotRow> ReadMotCsv(const std::string& path);

// Ground-truth layout (9 fields) and tracker layout (10 fields, conf then -1,-1,-1).
std::string FormatGtCsv(const std::vector<MotRow>& rows);
std::string FormatTracksCsv(const std::vector<MotRow>& rows);

}  // namespace aw
