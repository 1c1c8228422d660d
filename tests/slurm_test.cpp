// The smoke sweep on a one-node Slurm cluster stood up for the test (scripts/slurm-cluster.sh:
// munged, slurmctld, slurmd, all stopped again by their pid files) gives the same summary.json
// as the local run. Skipped only when the Slurm or munge binaries are not installed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Stops the cluster's daemons when the test ends, whatever happened.
class Cluster {
 public:
  explicit Cluster(std::string dir) : dir_(std::move(dir)) {}
  ~Cluster() { Stop(); }
  aw::test::CommandResult Start() {
    started_ = true;
    return aw::test::RunShell(Script() + " start " + aw::test::ShellQuote(dir_));
  }
  void Stop() {
    if (started_) aw::test::RunShell(Script() + " stop " + aw::test::ShellQuote(dir_));
    started_ = false;
  }

 private:
  static std::string Script() {
    return aw::test::ShellQuote(aw::test::SourceDir() + "/scripts/slurm-cluster.sh");
  }
  std::string dir_;
  bool started_ = false;
};

TEST(Slurm, SmokeSweepOnAOneNodeClusterMatchesTheLocalRun) {
  for (const char* b : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"})
    if (aw::test::RunShell(std::string("command -v ") + b).exit_code != 0)
      GTEST_SKIP() << b << " is not installed (slurm-wlm and munge: scripts/install-deps.sh)";

  aw::test::TempDir tmp("slurm");
  Cluster cluster(tmp / "cluster");
  const auto up = cluster.Start();
  ASSERT_EQ(up.exit_code, 0) << up.output << ReadText(tmp / "cluster/slurmctld.log")
                             << ReadText(tmp / "cluster/slurmd.log");

  const std::string spec = aw::test::SourceDir() + "/assets/sweeps/smoke.json";
  setenv("SLURM_CONF", (tmp / "cluster/slurm.conf").c_str(), 1);
  const auto slurm = aw::test::RunAerowatch("sweep " + spec + " --out " + tmp / "slurm" +
                                            " --slurm --max-parallel 2 --wait");
  unsetenv("SLURM_CONF");
  ASSERT_EQ(slurm.exit_code, 0) << slurm.output;
  EXPECT_NE(slurm.output.find("submitted Slurm job array"), std::string::npos) << slurm.output;
  EXPECT_TRUE(fs::exists(tmp / "slurm/sweep.sbatch"));
  // The array tasks ran as Slurm jobs (their logs are Slurm's --output files).
  int slurm_logs = 0;
  for (const auto& e : fs::directory_iterator(tmp / "slurm/logs"))
    slurm_logs += e.path().filename().string().rfind("slurm_", 0) == 0;
  EXPECT_GT(slurm_logs, 0);
  cluster.Stop();

  const auto local =
      aw::test::RunAerowatch("sweep " + spec + " --out " + tmp / "local" + " --jobs 2");
  ASSERT_EQ(local.exit_code, 0) << local.output;

  const std::string a = ReadText(tmp / "slurm/summary.json");
  const std::string b = ReadText(tmp / "local/summary.json");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);

  // --collect merges the same results again into the same summary.
  const auto again = aw::test::RunAerowatch("sweep --collect " + tmp / "slurm");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(ReadText(tmp / "slurm/summary.json"), b);
}

}  // namespace
