// `aerowatch synth SCENARIO.json --out DIR [--seed N] [--frames N] [--png-every N]`: renders a
// synthetic encounter with its ground truth (core/synth/synth_clip.hpp lists the files).
#include <cstdio>
#include <opencv2/core/utility.hpp>
#include <optional>

#include "core/synth/synth_clip.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string scenario;
  std::string out;
  std::optional<unsigned long long> seed;
  int frames = 0;
  int png_every = 0;
  int threads = -1;
};

int Run(const Opts& o) {
  aw::synth::Scenario sc = aw::synth::LoadScenario(o.scenario);
  if (o.threads >= 0) cv::setNumThreads(o.threads);
  if (o.seed) sc.seed = *o.seed;
  aw::synth::SynthOptions so;
  so.out_dir = o.out;
  so.max_frames = o.frames;
  so.png_every = o.png_every;
  auto progress = std::make_shared<aw::cli::Progress>(
      "synth " + sc.name, o.frames > 0 ? std::min(o.frames, sc.frame_count()) : sc.frame_count());
  so.progress = [progress](int done, int) { progress->Update(done); };
  const aw::synth::SynthStats st = aw::synth::WriteSyntheticClip(sc, so);
  progress->Finish();
  std::printf(
      "wrote %s/clip.mp4 (%d frames %dx%d, seed %llu): render %.1f fps, encode %.1f fps, "
      "setup %.2f s\n",
      o.out.c_str(), st.frames, sc.width_px, sc.height_px, static_cast<unsigned long long>(sc.seed),
      st.frames / std::max(st.render_s, 1e-9), st.frames / std::max(st.encode_s, 1e-9), st.setup_s);
  const double ms = 1000.0 / std::max(st.frames, 1);
  std::printf("render CPU time %.1f ms/frame (%.1f fps on one core of the rendering thread)\n",
              1000.0 * st.render_cpu_s / std::max(st.frames, 1),
              st.frames / std::max(st.render_cpu_s, 1e-9));
  std::printf("render ms/frame: ground+sky %.2f, objects %.2f, blur %.2f, exposure+noise %.2f\n",
              st.background_s * ms, st.objects_s * ms, st.blur_s * ms, st.expose_s * ms);
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(15, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("synth", "render a synthetic encounter clip with ground truth");
  sub->add_option("scenario", opts->scenario, "scenario file (assets/scenarios/*.json)")
      ->required();
  sub->add_option("--out", opts->out,
                  "output folder (clip.mp4, gt.csv, gt_objects.json, "
                  "gt_frames.csv, info.json)")
      ->required();
  sub->add_option("--seed", opts->seed, "override the scenario's seed");
  sub->add_option("--frames", opts->frames, "render only the first N frames")
      ->check(CLI::PositiveNumber);
  sub->add_option("--threads", opts->threads,
                  "OpenCV worker threads for rendering (1 = single-threaded, for measuring)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--png-every", opts->png_every, "also write every Nth frame as PNG to OUT/frames")
      ->check(CLI::PositiveNumber);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
