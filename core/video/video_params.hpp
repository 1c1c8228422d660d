// Parameters of video input (not a processing stage: they change speed and memory, never
// results). They map onto VideoSourceOptions; the GUI's decoded-frame cache is bounded by them.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"
#include "core/video/video_source.hpp"

namespace aw {

struct VideoParams {
  // LRU cache of decoded frames for random access (scrubbing), bound in frames ...
  int cache_frames = 64;
  // ... and in MiB of pixel data; whichever bound is hit first evicts.
  int cache_mb = 256;
  // FFmpeg frame threads: 2 decodes ahead on the second core while the pipeline works.
  int decode_threads = 2;
  // The GUI keeps the features-stage state of every Nth frame of its background pass (~2.4 KB
  // each) and replays at most N-1 frames of the pipeline on a far seek to be exact (frames).
  int checkpoint_every_frames = 10;

  static constexpr const char* kStage = "video";
  static const std::vector<FieldDesc<VideoParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

VideoSourceOptions ToSourceOptions(const VideoParams& p);

}  // namespace aw
