#include "core/video/video_params.hpp"

namespace aw {

const std::vector<FieldDesc<VideoParams>>& VideoParams::Fields() {
  using S = VideoParams;
  using K = ParamKind;
  static const std::vector<FieldDesc<S>> fields = {
      AW_PARAM(S, cache_frames, K::kInt, 1, 100000, 1,
               "decoded frames kept for random access (frames)"),
      AW_PARAM(S, cache_mb, K::kInt, 1, 65536, 16, "decoded-frame cache bound (MiB)"),
      AW_PARAM(S, decode_threads, K::kInt, 1, 16, 1,
               "FFmpeg decode threads; 2 decodes ahead on a second core (threads)"),
      AW_PARAM(S, checkpoint_every_frames, K::kInt, 1, 1000, 1,
               "GUI: features state kept every N frames; a far seek replays up to N-1 (frames)"),
  };
  return fields;
}

bool VideoParams::Check(std::vector<std::string>* errors) const {
  const size_t before = errors->size();
  CheckFieldRanges(*this, kStage, errors);
  return errors->size() == before;
}

VideoSourceOptions ToSourceOptions(const VideoParams& p) {
  VideoSourceOptions o;
  o.cache_frames = p.cache_frames;
  o.cache_bytes = static_cast<int64_t>(p.cache_mb) << 20;
  o.decode_threads = p.decode_threads;
  return o;
}

}  // namespace aw
