// `aerowatch eval --gt DIR --run DIR [--json F]`: scores a `track` run against ground truth
// (track level: MOTA, IDF1, ID switches; real-clip recall, false boxes, ids per object; with
// gt_objects.json the event level: warned approaching objects, time to closest approach and
// range at the first warning, false warnings).
#include <cmath>
#include <cstdio>

#include "core/common/fs_util.hpp"
#include "core/eval/track_eval.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string gt;
  std::string run;
  std::string json;
};

int Run(const Opts& o) {
  const aw::RunEvaluation e = aw::EvaluateRunDirs(o.gt, o.run);
  std::printf("MOTA %.3f  IDF1 %.3f  ID switches %lld  (matches %lld, misses %lld, false %lld)\n",
              e.mot.mota, e.mot.idf1, e.mot.id_switches, e.mot.matches, e.mot.misses,
              e.mot.false_positives);
  std::printf("recall %.3f  false boxes/frame %.2f  track ids per object %.2f\n", e.real.recall,
              e.real.false_boxes_per_frame, e.real.ids_per_object);
  std::printf("warned tracks on ground-truth objects %d, on clutter (no object) %d\n",
              e.real.warnings_on_objects, e.real.warnings_on_clutter);
  if (e.has_events) {
    std::printf("approaching objects warned %d/%d, false warnings %d (%.2f per min)\n",
                e.events.approaching_warned, e.events.approaching, e.events.false_warnings,
                e.events.false_warnings_per_min);
    for (const aw::ObjectEventResult& r : e.events.objects) {
      if (!r.approaching) continue;
      if (r.warned)
        std::printf(
            "  object %d: warned at frame %d, %.2f s before closest approach, range %.1f m\n",
            r.gt_id, r.first_warning_frame, r.time_to_closest_at_warning_s, r.range_at_warning_m);
      else
        std::printf("  object %d: not warned\n", r.gt_id);
    }
  }
  if (!o.json.empty()) aw::WriteFileAtomic(o.json, aw::RunEvaluationJson(e));
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(50, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("eval", "score a track run against ground truth");
  sub->add_option("--gt", opts->gt, "ground-truth folder (gt.csv [gt_objects.json gt_frames.csv])")
      ->required();
  sub->add_option("--run", opts->run, "output folder of `aerowatch track`")->required();
  sub->add_option("--json", opts->json, "also write the metrics as JSON here");
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
