// `aerowatch sweep SPEC.json --out DIR [--jobs N]`: every (clip, parameter set) pair of the spec
// is one task (core/sweep/sweep.hpp); N worker processes (this binary, `sweep --run-share K/N
// DIR`) take clips in turn; finished tasks are skipped on a rerun; DIR/summary.json and
// DIR/index.html at the end. `--slurm [--partition P] [--max-parallel N] [--wait]` submits the
// workers as a Slurm job array instead (DIR must be on a filesystem every node sees);
// `sweep --collect DIR` merges the results later. docs/encounters.md describes the spec.
#include <fcntl.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/sweep/sweep.hpp"
#include "src/command.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;

// Set in a local worker's environment to the coordinator's pid: the worker ends with it.
constexpr const char* kCoordinatorEnv = "AW_SWEEP_COORDINATOR";

struct Opts {
  std::string spec;
  std::string out;
  int jobs = 1;
  bool slurm = false;
  std::string partition;
  int max_parallel = 0;
  bool wait = false;
  bool dry_run = false;
  std::string collect;
  std::vector<std::string> share_args;
};

std::string SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw aw::Error(aw::ExitCode::kFailure, "sweep: cannot find this binary's path");
  return p.string();
}

pid_t SpawnWorker(const std::string& exe, const std::string& dir, int k, int m) {
  const std::string log = dir + "/logs/worker_" + std::to_string(k) + ".log";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  const std::string share = std::to_string(k) + "/" + std::to_string(m);
  std::vector<std::string> args = {exe, "sweep", "--run-share", share, dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind(std::string(kCoordinatorEnv) + "=", 0) != 0) env_text.push_back(*e);
  env_text.push_back(std::string(kCoordinatorEnv) + "=" + std::to_string(getpid()));
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw aw::Error(aw::ExitCode::kFailure, "sweep: cannot start a worker process");
  return pid;
}

long long PendingTasks(const aw::sweep::Plan& plan) {
  long long n = 0;
  for (size_t c = 0; c < plan.clips.size(); ++c)
    for (size_t p = 0; p < plan.param_sets.size(); ++p) n += !aw::sweep::TaskDone(plan, c, p);
  return n;
}

void PrintProgress(const std::string& dir, long long total, long long skipped,
                   std::chrono::steady_clock::time_point t0) {
  long long failed = 0;
  const long long done = aw::sweep::RunProgress(dir, &failed);
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = el > 0 ? done / el : 0;  // tasks per second
  const long long left = std::max(0LL, total - skipped - done);
  char eta[32] = "?";
  if (rate > 0) std::snprintf(eta, sizeof eta, "%.0f s", left / rate);
  std::fprintf(stderr,
               "sweep: %lld/%lld tasks done (%lld skipped, %lld failed), %.2f tasks/min, "
               "%s left\n",
               skipped + done, total, skipped, failed, rate * 60, eta);
}

void PrintSummary(const nlohmann::ordered_json& s, const std::string& dir) {
  std::printf("%-28s %6s %7s %9s %8s %9s %8s\n", "parameter set", "appr.", "warned", "lead med",
              "lead p10", "1st track", "FA/h");
  auto f = [](const nlohmann::ordered_json& v) {
    char b[32];
    if (v.is_number())
      std::snprintf(b, sizeof b, "%.2f", v.get<double>());
    else
      std::snprintf(b, sizeof b, "-");
    return std::string(b);
  };
  for (const auto& p : s["param_sets"])
    std::printf("%-28s %6d %7d %9s %8s %9s %8s\n", p["name"].get<std::string>().c_str(),
                p["approaches"].get<int>(), p["approaches_warned"].get<int>(),
                f(p["median_lead_s"]).c_str(), f(p["lead_p10_s"]).c_str(),
                f(p["first_track_s_before_cpa"]).c_str(), f(p["false_alerts_per_hour"]).c_str());
  for (const auto& e : s["failed"])
    std::printf("failed: %s x %s: %s\n", e["clip"].get<std::string>().c_str(),
                e["param_set"].get<std::string>().c_str(), e["error"].get<std::string>().c_str());
  if (s["builds"].size() > 1) {
    std::printf("note: the results come from %zu builds:", s["builds"].size());
    for (const auto& b : s["builds"])
      std::printf(" %s (%lld)", b["tool"].get<std::string>().c_str(),
                  b["results"].get<long long>());
    std::printf("\n");
  }
  std::printf("-> %s/summary.json, %s/index.html\n", dir.c_str(), dir.c_str());
}

int ExitFor(const nlohmann::ordered_json& s) {
  return (s["failed"].empty() && s["missing"].get<long long>() == 0)
             ? 0
             : aw::ToInt(aw::ExitCode::kPartial);
}

int RunLocal(const aw::sweep::Plan& plan, int jobs) {
  const std::string& dir = plan.dir;
  const long long total = static_cast<long long>(plan.clips.size() * plan.param_sets.size());
  const long long skipped = total - PendingTasks(plan);
  aw::sweep::BeginRun(dir);
  aw::EnsureOutputDir(dir + "/logs");
  const std::string exe = SelfExe();
  const int m = std::max(1, std::min<int>(jobs, static_cast<int>(plan.clips.size())));
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<pid_t> pids(static_cast<size_t>(m), 0);
  int restarts = 0;
  for (int k = 0; k < m; ++k) pids[static_cast<size_t>(k)] = SpawnWorker(exe, dir, k, m);
  auto last = t0;
  int running = m;
  while (running > 0) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (int k = 0; k < m; ++k) {
        if (pids[static_cast<size_t>(k)] != pid) continue;
        pids[static_cast<size_t>(k)] = 0;
        --running;
        // A worker killed by a signal or failing outside a task: the task it was running is
        // recorded as failed, its clips are released, and a new worker carries on.
        const bool crashed = !WIFEXITED(status) || WEXITSTATUS(status) > 100;
        if (crashed) {
          const std::string how = WIFSIGNALED(status)
                                      ? "signal " + std::to_string(WTERMSIG(status))
                                      : "exit " + std::to_string(WEXITSTATUS(status));
          const std::string task = aw::sweep::RecordDeadWorker(dir, pid, how);
          std::fprintf(stderr, "sweep: worker %d died (%s; see %s/logs/worker_%d.log)%s%s\n", k,
                       how.c_str(), dir.c_str(), k, task.empty() ? "" : "; failed task ",
                       task.c_str());
          if (restarts < static_cast<int>(plan.clips.size())) {
            ++restarts;
            pids[static_cast<size_t>(k)] = SpawnWorker(exe, dir, k, m);
            ++running;
          }
        }
      }
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (std::chrono::steady_clock::now() - last > std::chrono::seconds(10)) {
      last = std::chrono::steady_clock::now();
      PrintProgress(dir, total, skipped, t0);
    }
  }
  PrintProgress(dir, total, skipped, t0);
  const auto s = aw::sweep::Collect(dir);
  PrintSummary(s, dir);
  return ExitFor(s);
}

std::string Run(const std::string& cmd, int* rc) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw aw::Error(aw::ExitCode::kFailure, "sweep: cannot run " + cmd);
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  *rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  return out;
}

std::string Quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

int RunSlurm(const aw::sweep::Plan& plan, const Opts& o) {
  const std::string& dir = plan.dir;
  aw::sweep::BeginRun(dir);
  aw::EnsureOutputDir(dir + "/logs");
  const int m = std::max(1, std::min<int>(static_cast<int>(plan.clips.size()), 1000));
  std::string script =
      "#!/bin/sh\n#SBATCH --job-name=aerowatch-sweep\n#SBATCH --array=0-" + std::to_string(m - 1) +
      (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "") +
      "\n#SBATCH --cpus-per-task=1\n#SBATCH --output=" + dir + "/logs/slurm_%A_%a.log\n";
  if (!o.partition.empty()) script += "#SBATCH --partition=" + o.partition + "\n";
  script += "exec " + Quote(SelfExe()) + " sweep --run-share \"$SLURM_ARRAY_TASK_ID/" +
            std::to_string(m) + "\" " + Quote(dir) + "\n";
  aw::WriteFileAtomic(dir + "/sweep.sbatch", script);
  int rc = 0;
  std::string out = Run("sbatch --parsable " + Quote(dir + "/sweep.sbatch") + " 2>&1", &rc);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  if (rc != 0)
    throw aw::Error(aw::ExitCode::kFailure,
                    "sweep: sbatch failed (exit " + std::to_string(rc) + "): " + out);
  const std::string job = out.substr(0, out.find(';'));
  aw::WriteFileAtomic(dir + "/slurm_job", job + "\n");
  std::printf("submitted Slurm job array %s (%d tasks; script %s/sweep.sbatch)\n", job.c_str(), m,
              dir.c_str());
  if (!o.wait) {
    std::printf("when it ends: aerowatch sweep --collect %s\n", dir.c_str());
    return 0;
  }
  const long long total = static_cast<long long>(plan.clips.size() * plan.param_sets.size());
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  while (true) {
    const std::string q = Run("squeue -h -j " + job + " -o %i 2>&1", &rc);
    if (rc == 0 && q.find_first_not_of(" \n") == std::string::npos) break;
    if (rc != 0 && q.find("Invalid job id") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::seconds(1));
    if (std::chrono::steady_clock::now() - last > std::chrono::seconds(10)) {
      last = std::chrono::steady_clock::now();
      PrintProgress(dir, total, 0, t0);
    }
  }
  const auto s = aw::sweep::Collect(dir);
  PrintSummary(s, dir);
  return ExitFor(s);
}

int RunSweep(const Opts& o) {
  if (!o.share_args.empty()) {
    if (o.share_args.size() != 2)
      throw aw::Error(aw::ExitCode::kUsage, "sweep: --run-share takes K/M and DIR");
    int k = 0, m = 0;
    if (std::sscanf(o.share_args[0].c_str(), "%d/%d", &k, &m) != 2 || m < 1 || k < 0 || k >= m)
      throw aw::Error(aw::ExitCode::kUsage, "sweep: --run-share: K/M with 0 <= K < M");
    if (const char* coordinator = std::getenv(kCoordinatorEnv)) {
      // A local worker ends with its coordinator (killed, or stopped by a signal): a worker left
      // behind would go on writing into a folder that a new run may be using.
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != static_cast<pid_t>(std::atol(coordinator)))
        return aw::ToInt(aw::ExitCode::kFailure);  // it ended before this line
    }
    aw::sweep::RunShare(o.share_args[1], k, m);
    return 0;  // failed tasks are in their result files; the coordinator reports them
  }
  if (!o.collect.empty()) {
    const auto s = aw::sweep::Collect(o.collect);
    PrintSummary(s, o.collect);
    return ExitFor(s);
  }
  if (o.spec.empty() || o.out.empty())
    throw aw::Error(aw::ExitCode::kUsage, "sweep: SPEC.json and --out DIR are required");
  if (o.jobs < 1) throw aw::Error(aw::ExitCode::kUsage, "sweep: --jobs must be at least 1");
  const aw::sweep::Plan plan = aw::sweep::BuildPlan(o.spec, o.out);
  if (o.dry_run) {
    const long long total = static_cast<long long>(plan.clips.size() * plan.param_sets.size());
    std::printf("%zu clips x %zu parameter sets = %lld tasks, %lld to run\n", plan.clips.size(),
                plan.param_sets.size(), total, PendingTasks(plan));
    for (const auto& p : plan.param_sets) std::printf("  %s\n", p.name.c_str());
    return 0;
  }
  return o.slurm ? RunSlurm(plan, o) : RunLocal(plan, o.jobs);
}

}  // namespace

AW_REGISTER_COMMAND(75, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "sweep", "run parameter sets over encounter sets, score them (locally or on Slurm)");
  sub->add_option("spec", opts->spec, "sweep spec (assets/sweeps/*.json, docs/encounters.md)");
  sub->add_option("--out", opts->out, "output folder (results, summary.json, index.html)");
  sub->add_option("--jobs", opts->jobs, "worker processes (local run)");
  sub->add_flag("--slurm", opts->slurm, "submit the tasks as a Slurm job array (sbatch)");
  sub->add_option("--partition", opts->partition, "Slurm partition");
  sub->add_option("--max-parallel", opts->max_parallel, "Slurm: array tasks running at once")
      ->check(aw::cli::AtLeast(1));
  sub->add_flag("--wait", opts->wait, "Slurm: wait for the array to end, then collect");
  sub->add_flag("--dry-run", opts->dry_run,
                "check the spec, write DIR/plan.json, print the task count; run nothing");
  sub->add_option("--collect", opts->collect, "merge the results of sweep folder DIR");
  sub->add_option("--run-share", opts->share_args, "(internal) run worker K/M of folder DIR")
      ->expected(2)
      ->group("");
  return aw::cli::Runner{sub, [opts] { return RunSweep(*opts); }};
});
