#include "core/eval/clip_truth.hpp"

#include <filesystem>

#include "core/eval/detect_eval.hpp"

namespace aw {

std::vector<std::vector<TruthObject>> LoadClipTruth(const std::string& dir) {
  std::vector<std::vector<TruthObject>> frames;
  std::error_code ec;
  const std::string gt = dir + "/gt.csv", gt_frames = dir + "/gt_frames.csv";
  if (!std::filesystem::is_regular_file(gt, ec)) return frames;
  const std::vector<MotRow> rows = ReadMotCsv(gt);
  const GtFramesTruth extra = std::filesystem::is_regular_file(gt_frames, ec)
                                  ? ReadGtFramesTruth(gt_frames)
                                  : GtFramesTruth{};
  for (const MotRow& r : rows) {
    if (r.frame < 1) continue;
    if (static_cast<int>(frames.size()) < r.frame) frames.resize(static_cast<size_t>(r.frame));
    TruthObject t;
    t.box = r;
    const std::pair<int, int> key(r.frame - 1, r.id);
    if (const auto c = extra.contrast_gl.find(key); c != extra.contrast_gl.end())
      t.contrast_gl = c->second;
    if (const auto s = extra.ground_share.find(key); s != extra.ground_share.end())
      t.ground_share = s->second;
    frames[static_cast<size_t>(r.frame - 1)].push_back(t);
  }
  return frames;
}

}  // namespace aw
