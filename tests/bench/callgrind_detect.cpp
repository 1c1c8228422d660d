// Runs the frame-local pipeline (features, flow, homography, detection stage) on raw gray frames
// read from a file written by `aerowatch dump-gray`, one OpenCV thread, for a load-independent
// figure:
//   valgrind --tool=callgrind --collect-atstart=no aw_callgrind_detect FRAMES.gray [PARAMS.json]
// (PARAMS.json: a parameter file as `aerowatch params --out` writes it; default: the defaults)
// Instructions are collected only inside Pipeline::Process for frames 1..n-1 (frame 0 only seeds
// features); divide the reported Ir by the printed frame count.
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/params/params_io.hpp"
#include "core/pipeline/pipeline.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define AW_TOGGLE() CALLGRIND_TOGGLE_COLLECT
#else
#define AW_TOGGLE() (void)0
#endif

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: aw_callgrind_detect FRAMES.gray [PARAMS.json]\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  std::string magic;
  int w = 0, h = 0, n = 0;
  in >> magic >> w >> h >> n;
  in.get();
  if (!in || magic != "AWGRAY1" || w <= 0 || h <= 0 || n <= 0) {
    std::fprintf(stderr, "%s: not an AWGRAY1 file\n", argv[1]);
    return 4;
  }
  cv::setNumThreads(1);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) {
    cv::Mat f(h, w, CV_8UC1);
    if (!in.read(reinterpret_cast<char*>(f.data), static_cast<std::streamsize>(w) * h)) break;
    frames.push_back(f);
  }
  aw::Params params;
  if (argc > 2) {
    try {
      params = aw::LoadParamsFile(argv[2]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 3;
    }
  }
  aw::Pipeline pipeline(params);
  int detections = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0) AW_TOGGLE();
    const aw::FrameResultPtr r =
        pipeline.Process(static_cast<int>(i), static_cast<double>(i) / 30.0, frames[i]);
    if (i > 0) AW_TOGGLE();
    detections += static_cast<int>(r->detection.detections.size());
  }
  std::printf("%dx%d, %zu frames, %zu measured, %d detections\n", w, h, frames.size(),
              frames.empty() ? 0 : frames.size() - 1, detections);
  return 0;
}
