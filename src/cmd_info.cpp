// `aerowatch info VIDEO [--json]`: what a video file or image folder is (kind, codec, size,
// frames, fps, duration, variable frame rate, assumed fps).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/video/video_source.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string video;
  bool json = false;
};

int Run(const Opts& o) {
  aw::VideoSource source(o.video);
  const aw::VideoInfo& v = source.info();
  const bool images = v.kind == aw::SourceKind::kImages;
  if (o.json) {
    nlohmann::json j = {{"path", v.path},
                        {"kind", images ? "images" : "video"},
                        {"codec", v.codec},
                        {"width", v.width_px},
                        {"height", v.height_px},
                        {"frames", v.frame_count},
                        {"fps", v.fps},
                        {"duration_s", v.duration_s},
                        {"variable_frame_rate", v.variable_frame_rate},
                        {"fps_assumed", v.fps_assumed},
                        {"bit_depth", v.bit_depth},
                        {"pixel_format", v.pixel_format},
                        {"truncated", v.truncated},
                        {"lost_frames", v.lost_frames}};
    if (images) {
      j["first_number"] = v.first_number;
      j["missing_numbers"] = v.missing_numbers;
      j["gaps"] = v.gaps;
      j["ignored_files"] = v.ignored_files;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s\n", v.path.c_str());
    std::printf("  kind      %s\n", images ? "image folder" : "video");
    std::printf("  codec     %s (%s, %d-bit)\n", v.codec.c_str(), v.pixel_format.c_str(),
                v.bit_depth);
    std::printf("  size      %dx%d px\n", v.width_px, v.height_px);
    std::printf("  frames    %lld\n", static_cast<long long>(v.frame_count));
    std::printf("  fps       %.3f%s\n", v.fps, v.fps_assumed ? " (assumed: not in the file)" : "");
    std::printf("  duration  %.3f s\n", v.duration_s);
    std::printf("  VFR       %s\n", v.variable_frame_rate ? "yes" : "no");
    if (v.truncated)
      std::printf("  truncated yes (the container declares %lld frames)\n",
                  static_cast<long long>(v.declared_frames));
    if (v.lost_frames > 0)
      std::printf("  lost      %lld frames inside the file (damaged; kept as flagged gaps)\n",
                  static_cast<long long>(v.lost_frames));
    if (images && v.missing_numbers > 0)
      std::printf("  gaps      %lld missing numbers: %s\n",
                  static_cast<long long>(v.missing_numbers), v.gaps.c_str());
    if (images && v.ignored_files > 0)
      std::printf("  ignored   %lld files that are not numbered images\n",
                  static_cast<long long>(v.ignored_files));
  }
  return aw::ToInt(v.truncated ? aw::ExitCode::kPartial : aw::ExitCode::kOk);
}

}  // namespace

AW_REGISTER_COMMAND(10, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("info", "print what a video file or image folder is");
  sub->add_option("VIDEO", opts->video, "video file or folder of numbered images")->required();
  sub->add_flag("--json", opts->json, "print JSON instead of text");
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
