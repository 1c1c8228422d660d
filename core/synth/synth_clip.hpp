// Renders a scenario into a clip folder with its ground truth:
//   clip.mp4        H.264 (libx264, the scenario's crf), the scenario's fps
//   gt.csv          MOTChallenge ground truth frame,id,x,y,w,h,consider,class,visibility
//                   (frames 1-based; one row per object per frame where it is visible)
//   gt_objects.json {"scenario", "seed", "objects": [{"id", "class", "class_name", "model",
//                   "span_m", "approaching", "closest_approach": {"time_s", "frame", "range_m"},
//                   "first_frame", "last_frame", "visible_frames"}]}  (frames 1-based, null
//                   when never visible; closest approach may lie outside the clip)
//   gt_frames.csv   header row; per frame: frame (1-based), time_s, h00..h22 = the true
//                   curr_from_prev ground homography (previous-frame pixels -> current-frame
//                   pixels, row-major, H(2,2) = 1, identity for frame 1), then per object
//                   range_m_<id> (camera to object, metres) and tca_s_<id> (time to closest
//                   approach, seconds, negative after it), then where the ground is in this
//                   frame's image (renderer.hpp, FrameTruth): horizon_left_y_px,
//                   horizon_right_y_px (the horizon's row at x = 0 and x = width - 1, empty
//                   when undefined), ground_fraction and textured_fraction (shares of the
//                   image showing ground / textured ground, haze contrast >=
//                   kTexturedMinContrast), textured_top_y_px_0..8 (top row of the textured
//                   ground region at column x_k = k (width - 1) / 8; height when none), and
//                   per object ground_share_<id> (share of its box seen against textured
//                   ground, 0..1; empty when not visible), then per object contrast_gl_<id>
//                   (grey levels the object stands out from what it hides, ObjectTruth::
//                   contrast_gl; empty when not visible or unknown)
//   info.json       {"clip", "width", "height", "fps", "frames", "objects", "scenario", "seed",
//                   "source", "note"}
// Every file is written under a temporary name and renamed when complete.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/synth/scenario.hpp"

namespace aw::synth {

struct SynthOptions {
  std::string out_dir;
  int max_frames = 0;  // > 0: render only the first max_frames frames
  int png_every = 0;   // > 0: also write every Nth frame as out_dir/frames/NNNNNN.png (1-based)
  std::function<void(int done, int total)> progress;
};

struct SynthStats {
  int frames = 0;
  double setup_s = 0;       // ground texture, pyramid, closest approaches
  double render_s = 0;      // rendering frames (no encoding), wall clock
  double render_cpu_s = 0;  // the same, CPU time of the rendering thread (with cv::setNumThreads(1)
                            // this is the whole rendering cost, independent of machine load)
  double encode_s = 0;      // libx264 and file writing
  // Parts of render_cpu_s: CPU seconds of the rendering thread per stage (SceneRenderer::timings).
  double background_s = 0, objects_s = 0, blur_s = 0, expose_s = 0;
};

SynthStats WriteSyntheticClip(const Scenario& scenario, const SynthOptions& opts);

}  // namespace aw::synth
