// `aerowatch dump-gray VIDEO --out FILE [--frames N]`: writes the decoded luma frames of a video
// as one raw file for tools that must not link the video reader (tests/bench/callgrind_detect):
//   "AWGRAY1 <width> <height> <frames>\n" then frames x height x width bytes, row-major.
#include <cstdio>
#include <memory>
#include <string>

#include "core/common/fs_util.hpp"
#include "core/video/video_source.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string video, out;
  int frames = 30;
};

int Run(const Opts& o) {
  aw::VideoSource src(o.video);
  const aw::VideoInfo& info = src.info();
  std::string data;
  aw::Frame f;
  int n = 0;
  std::string body;
  while (n < o.frames && src.Next(&f)) {
    for (int y = 0; y < f.gray.rows; ++y)
      body.append(reinterpret_cast<const char*>(f.gray.ptr(y)), static_cast<size_t>(f.gray.cols));
    ++n;
  }
  data = "AWGRAY1 " + std::to_string(info.width_px) + " " + std::to_string(info.height_px) + " " +
         std::to_string(n) + "\n" + body;
  aw::WriteFileAtomic(o.out, data);
  std::printf("%d frames %dx%d -> %s\n", n, info.width_px, info.height_px, o.out.c_str());
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(91, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("dump-gray", "write decoded gray frames as one raw file");
  sub->add_option("video", opts->video, "input video")->required();
  sub->add_option("--out", opts->out, "output file (AWGRAY1 header + raw bytes)")->required();
  sub->add_option("--frames", opts->frames, "frames to write from the start")
      ->check(CLI::Range(1, 100000));
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
