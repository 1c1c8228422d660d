// `aerowatch info VIDEO [--json]`: what a video file or image folder is (kind, codec, size,
// frames, fps, duration, variable frame rate, assumed fps).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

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
                        {"lost_frames", v.lost_frames},
                        {"notes", aw::SourceNotes(v)}};
    if (!images) {
      j["streams"] = v.streams;
      j["stream_index"] = v.stream_index;
      j["rotation_deg"] = v.rotation_deg;
    }
    if (images) {
      j["first_number"] = v.first_number;
      j["missing_numbers"] = v.missing_numbers;
      j["gaps"] = v.gaps;
      j["ignored_files"] = v.ignored_files;
      j["unreadable_images"] = v.unreadable_images;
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
    for (size_t i = 0; i < v.streams.size(); ++i)
      std::printf("  stream %zu  %s%s\n", i, v.streams[i].c_str(),
                  static_cast<int>(i) == v.stream_index ? "  <- read" : "");
    if (v.rotation_deg != 0)
      std::printf("  rotation  %d deg in the display metadata (frames are analysed as stored)\n",
                  v.rotation_deg);
    if (v.lost_frames > 0)
      std::printf("  lost      %lld frames inside the file (damaged; kept as flagged gaps)\n",
                  static_cast<long long>(v.lost_frames));
    if (images && v.missing_numbers > 0)
      std::printf("  gaps      %lld missing numbers: %s\n",
                  static_cast<long long>(v.missing_numbers), v.gaps.c_str());
    if (images && v.ignored_files > 0)
      std::printf("  ignored   %lld files that are not numbered images\n",
                  static_cast<long long>(v.ignored_files));
    for (const std::string& note : aw::SourceNotes(v))
      std::printf("  note      %s\n", note.c_str());
  }
  if (v.truncated) {
    // Exit 6 says why on stderr, like every other non-zero exit.
    std::string msg =
        v.path + ": the file is truncated: it stops after frame " + std::to_string(v.frame_count);
    if (v.declared_frames > 0)
      msg += " of the " + std::to_string(v.declared_frames) + " it declares";
    throw aw::Error(aw::ExitCode::kPartial, msg);
  }
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(10, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("info", "print what a video file or image folder is");
  sub->add_option("VIDEO", opts->video, "video file or folder of numbered images")->required();
  sub->add_flag("--json", opts->json, "print JSON instead of text");
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
