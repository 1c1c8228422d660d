// Parameter sweeps over encounter sets: every (clip, parameter set) pair is one deterministic task
// that writes one result file; a summary per parameter set scores them (docs/encounters.md).
//
// Output folder layout (DIR):
//   plan.json                 the clips and parameter sets of the sweep (from the spec)
//   params/NAME.json          every parameter set, all fields (ParamsToJson)
//   clips/SET/enc_NNNN/       sampled encounters (rendered by the task that first needs them)
//   results/SET/CLIP/NAME.json one task's result ({"status": "ok" | "failed", ...}), atomic
//   claims/RUN/               which worker took which task (CLIP#K) and which renders a clip
//                             (CLIP.render) in the current run
//   logs/                     worker logs and progress counters
//   summary.json, index.html  written by Collect
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/eval/track_eval.hpp"
#include "core/io/mot_io.hpp"
#include "core/params/params.hpp"

namespace aw::sweep {

struct ClipEntry {
  std::string key;    // "SET/NAME": unique, also the results sub-folder
  std::string dir;    // folder holding the clip and its truth
  std::string video;  // the video file
  bool sampled = false;
  std::string model;  // sampled: encounter model file
  uint64_t seed = 0;  // sampled: the set's seed
  int index = 0;      // sampled: the encounter's index
  // Expected work (frames x pixels; 0 when unknown): workers take the costliest clips first so
  // that the last clips, running while other workers idle, are the short ones.
  double cost = 0;
};

struct ParamSetEntry {
  std::string name;  // file-name safe
  std::string file;  // DIR/params/NAME.json
  std::string hash;  // of the full parameter set (a changed set reruns its tasks)
};

struct Plan {
  std::string dir;
  std::vector<ClipEntry> clips;
  std::vector<ParamSetEntry> param_sets;
  std::string ResultPath(size_t clip, size_t pset) const;
};

// Reads SPEC (docs/encounters.md, "Sweep spec"), expands its parameter sets (files, presets,
// grids, random draws), writes DIR/plan.json and DIR/params/. Every problem (unknown key,
// missing file, bad parameter, duplicate name) throws aw::Error before any task runs.
Plan BuildPlan(const std::string& spec_path, const std::string& out_dir);
// Reads DIR/plan.json as BuildPlan wrote it.
Plan LoadPlan(const std::string& out_dir);

// The running binary as result files name it ("tool"): "aerowatch VERSION exe H", H the first
// 16 hex digits of the SHA-256 of /proc/self/exe (or "exe unknown" when it cannot be read). Two
// results carry the same text exactly when the same executable made them.
const std::string& ToolBuild();

// True when the task's result file exists with status "ok" and the parameter set's hash.
bool TaskDone(const Plan& plan, size_t clip, size_t pset);

// Renders a sampled clip unless its folder is complete (encounter.json present).
void EnsureClip(const ClipEntry& clip);

// Runs one task and writes its result file (atomically). A task error (bad clip, failing
// pipeline) becomes a result with status "failed" and the error text; it does not throw.
// Returns true when the task succeeded. run_id (the current run) goes into the result as "run".
bool RunTask(const Plan& plan, size_t clip, size_t pset, const std::string& run_id = "");

// The task a worker process (pid, on this host) is running, as it recorded it before starting
// (DIR/logs/progress/HOST-PID.current): after the worker died, RecordDeadWorker writes that task a
// failed result naming the signal or exit code (the worker's in-run retries skip it) and
// releases the worker's claims so another worker finishes its other tasks and renders. Returns the
// task's result path, "" when the worker was between tasks.
std::string RecordDeadWorker(const std::string& dir, int pid, const std::string& how);

// The scored part of a task's result from the tracker's output (tracks.csv rows, events) on a
// clip of `frames` frames at `fps`; split out so tests can score hand-made cases. gt_dir holds
// gt.csv (optional: no boxes, no MOTA) and, on synthetic clips, gt_objects.json and
// gt_frames.csv (approaching objects = threats). Fields: frames, fps, threat_clip,
// approaches [{id, warned, lead_s, range_at_warning_m, first_track_s_before_cpa}],
// false_alerts, warnings, mot {...} (when gt.csv has boxes).
nlohmann::ordered_json ScoreTracks(const std::string& gt_dir, const std::vector<MotRow>& tracks,
                                   const EventsFile& events, long long frames, double fps);

// Worker `share` of `shares` (0-based, for its log): takes unfinished tasks not yet claimed in
// the current run (claim files under DIR/claims/RUN, RUN from DIR/run_id) one at a time, clips
// costliest first; a sampled clip is rendered by the one worker that claims its render, the
// others take other tasks meanwhile. Returns the number of failed tasks.
int RunShare(const std::string& dir, int share, int shares);

// Starts a new run: a fresh run id (DIR/run_id), no claims, zeroed progress counters.
void BeginRun(const std::string& dir);
// Tasks finished (ok or failed) in the current run, summed over the workers' counters.
long long RunProgress(const std::string& dir, long long* failed = nullptr);

// Scores every result of the plan: DIR/summary.json and DIR/index.html. Returns the summary.
// Its "builds" lists each binary that made some of the results ("tool"; "unrecorded" for results
// written before results named it) with their count, most first: a rerun keeps finished tasks
// whatever binary made them, so more than one entry means the numbers mix builds (index.html
// says so).
nlohmann::ordered_json Collect(const std::string& dir);
// The result JSON of every task of the plan, results[clip][pset]: null where the file is missing,
// unreadable, or was made with another version of the parameter set (another hash).
std::vector<std::vector<nlohmann::json>> LoadResults(const Plan& plan);
// Which of the points (false alerts per hour, median lead s) are on the Pareto front: no other
// point has at least as long a lead with at most as many false alerts, and is better in one.
std::vector<bool> ParetoFront(const std::vector<std::pair<double, double>>& fa_per_h_lead_s);
// One line on a sampled encounter as its encounter.json describes it ("head_on light_aircraft,
// miss 12 m"); "" for a clip from a folder or an encounter not rendered yet.
std::string EncounterDescription(const ClipEntry& clip);
// The summary from the result JSONs of the plan's tasks (results[clip][pset], null when
// missing), without writing anything.
nlohmann::ordered_json Summarize(const Plan& plan,
                                 const std::vector<std::vector<nlohmann::json>>& results);
std::string IndexHtml(const Plan& plan, const nlohmann::ordered_json& summary);

// p-quantile (0..1) with linear interpolation between order statistics; NaN when empty.
double Quantile(std::vector<double> v, double p);

}  // namespace aw::sweep
