// `aerowatch synth SCENARIO.json --out DIR [--seed N] [--frames N] [--png-every N]`: renders a
// synthetic encounter with its ground truth (core/synth/synth_clip.hpp lists the files).
// `aerowatch synth --sample N --seed S --out DIR [--model FILE]`: draws N encounters from an
// encounter model (core/synth/encounter_model.hpp; assets/encounters/default.json by default)
// and renders each into DIR/enc_0000, DIR/enc_0001, ... (the files above plus scenario.json,
// encounter.json with the threat label, truth.csv with range and tau per frame). A folder that
// already holds encounter.json is kept.
#include <cstdio>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <optional>

#include "core/common/error.hpp"
#include "core/synth/encounter_model.hpp"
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
  int sample = 0;
  bool list = false;
  std::string model;
};

int RunSample(const Opts& o) {
  const std::string model_path = o.model.empty() ? aw::synth::DefaultEncounterModelPath() : o.model;
  const aw::synth::EncounterModel model = aw::synth::LoadEncounterModel(model_path);
  if (o.threads >= 0) cv::setNumThreads(o.threads);
  const uint64_t seed = o.seed ? *o.seed : 1;
  int threats = 0, rendered = 0;
  for (int i = 0; i < o.sample; ++i) {
    const aw::synth::Encounter e = aw::synth::SampleEncounter(model, seed, i);
    char name[32];
    std::snprintf(name, sizeof name, "/enc_%04d", i);
    const std::string dir = o.out + name;
    threats += e.threat;
    if (o.list) {
      std::printf("enc_%04d %s\n", i, e.scenario.description.c_str());
      continue;
    }
    if (std::filesystem::exists(dir + "/encounter.json")) continue;
    const double s = aw::synth::WriteEncounter(e, dir);
    ++rendered;
    std::printf("%s: %s (%d frames %dx%d, %.1f s)\n", dir.c_str(), e.scenario.description.c_str(),
                e.scenario.frame_count(), e.scenario.width_px, e.scenario.height_px, s);
    std::fflush(stdout);
  }
  if (o.list) {
    std::printf("%d encounters (%d threats)\n", o.sample, threats);
    return 0;
  }
  std::printf("%d encounters (%d threats) from %s seed %llu in %s (%d rendered, %d kept)\n",
              o.sample, threats, model_path.c_str(), static_cast<unsigned long long>(seed),
              o.out.c_str(), rendered, o.sample - rendered);
  return 0;
}

int Run(const Opts& o) {
  if (o.sample > 0) {
    if (!o.scenario.empty())
      throw aw::Error(aw::ExitCode::kUsage, "synth: give a scenario file or --sample N, not both");
    return RunSample(o);
  }
  if (o.scenario.empty())
    throw aw::Error(aw::ExitCode::kUsage, "synth: a scenario file (or --sample N) is required");
  if (!o.model.empty()) throw aw::Error(aw::ExitCode::kUsage, "synth: --model goes with --sample");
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
  sub->add_option("scenario", opts->scenario, "scenario file (assets/scenarios/*.json)");
  sub->add_option("--out", opts->out,
                  "output folder (clip.mp4, gt.csv, gt_objects.json, "
                  "gt_frames.csv, info.json)")
      ->required();
  sub->add_option("--seed", opts->seed,
                  "override the scenario's seed (with --sample: the sampling seed, default 1)");
  sub->add_option("--sample", opts->sample,
                  "draw N encounters from the encounter model into OUT/enc_NNNN")
      ->check(aw::cli::AtLeast(1));
  sub->add_flag("--list", opts->list, "with --sample: print the encounters, render nothing");
  sub->add_option("--model", opts->model,
                  "encounter model for --sample (default assets/encounters/default.json)");
  sub->add_option("--frames", opts->frames, "render only the first N frames")
      ->check(aw::cli::AtLeast(1));
  sub->add_option("--threads", opts->threads,
                  "OpenCV worker threads for rendering (1 = single-threaded, for measuring)")
      ->check(aw::cli::AtLeast(0));
  sub->add_option("--png-every", opts->png_every, "also write every Nth frame as PNG to OUT/frames")
      ->check(aw::cli::AtLeast(1));
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
