// The installed tool stands alone: `cmake --install` into a fresh prefix gives an aerowatch that
// finds its assets under PREFIX/share/aerowatch/assets and reports a clip in an unrelated folder
// with a clean environment, and no installed executable names the source tree. Also the run-time
// asset lookup of core/common/assets.hpp (--assets, AEROWATCH_ASSETS, the executable's folder).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/common/assets.hpp"
#include "core/common/error.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
namespace test = aw::test;

namespace {

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// `env -i` with only a PATH for the system tools: no AEROWATCH_ASSETS, no HOME of the builder.
// A sanitizer build keeps the sanitizers' own settings (the leak suppressions of the test
// preset), which say nothing about where the tool finds its data.
std::string CleanEnv(const std::string& home) {
  std::string env = "env -i PATH=/usr/bin:/bin HOME=" + test::ShellQuote(home) + " ";
  for (const char* name : {"ASAN_OPTIONS", "UBSAN_OPTIONS", "LSAN_OPTIONS"})
    if (const char* value = std::getenv(name); value != nullptr)
      env += std::string(name) + "=" + test::ShellQuote(value) + " ";
  return env;
}

// Installs the build into a fresh prefix once for every test of this file.
class Installed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new test::TempDir("install");
    prefix_ = *tmp_ / "prefix";
    const test::CommandResult r =
        test::RunShell(CleanEnv(tmp_->path()) + test::ShellQuote(AW_CMAKE_COMMAND) + " --install " +
                       test::ShellQuote(AW_BUILD_DIR) + " --prefix " + test::ShellQuote(prefix_));
    install_exit_ = r.exit_code;
    install_output_ = r.output;
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(install_exit_, 0) << install_output_; }

  static test::TempDir* tmp_;
  static std::string prefix_, install_output_;
  static int install_exit_;
};
test::TempDir* Installed::tmp_ = nullptr;
std::string Installed::prefix_, Installed::install_output_;
int Installed::install_exit_ = -1;

TEST_F(Installed, PrefixHoldsTheExecutablesAndTheAssets) {
  EXPECT_TRUE(fs::is_regular_file(prefix_ + "/bin/aerowatch"));
  if (fs::exists(std::string(AW_BUILD_DIR) + "/aerowatch-gui")) {
    EXPECT_TRUE(fs::is_regular_file(prefix_ + "/bin/aerowatch-gui"));
  }
  const std::string assets = prefix_ + "/share/aerowatch/assets";
  for (const char* f : {"params/default.json", "scenarios/crossing_only.json",
                        "clips/default/clip.mp4", "clips/real/README.md",
                        "clips/real/V_AIRPLANE_049/clip.mp4", "clips/real/V_AIRPLANE_049/gt.csv"})
    EXPECT_TRUE(fs::is_regular_file(assets + "/" + f)) << f;
  // Real files, not links back into the source tree.
  EXPECT_FALSE(fs::is_symlink(assets));
}

TEST_F(Installed, ExecutablesNameNeitherTheSourceTreeNorSharedClips) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a sanitizer build records its source files' paths for its reports";
#endif
  for (const char* exe : {"aerowatch", "aerowatch-gui"}) {
    const std::string path = prefix_ + "/bin/" + exe;
    if (!fs::exists(path)) continue;
    const std::string bytes = FileBytes(path);
    ASSERT_GT(bytes.size(), 100000u) << path;
    EXPECT_EQ(bytes.find(test::SourceDir()), std::string::npos) << path << " names the source tree";
    EXPECT_EQ(bytes.find("shared/clips"), std::string::npos) << path << " names ../shared";
  }
}

TEST_F(Installed, ReportsACopiedClipFromAnUnrelatedFolderWithACleanEnvironment) {
  const std::string work = *tmp_ / "elsewhere";
  fs::create_directories(work);
  fs::copy_file(test::SourceDir() + "/assets/clips/default/clip.mp4", work + "/clip.mp4");
  const test::CommandResult r =
      test::RunShell("cd " + test::ShellQuote(work) + " && " + CleanEnv(work) +
                     test::ShellQuote(prefix_ + "/bin/aerowatch") + " report clip.mp4 --out out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(work + "/out/index.html"));
  EXPECT_TRUE(fs::is_regular_file(work + "/out/summary.json"));
}

// eval-detect --suite reads the scenarios: from the installed share folder, or from --assets.
TEST_F(Installed, FindsItsScenariosUnderThePrefixAndObeysAssetsOption) {
  const std::string work = *tmp_ / "suite";
  fs::create_directories(work);
  const std::string exe = test::ShellQuote(prefix_ + "/bin/aerowatch");
  const std::string suite =
      " eval-detect --suite --scenario crossing_only --no-real --frames 4 --out s";
  const test::CommandResult ok =
      test::RunShell("cd " + test::ShellQuote(work) + " && " + CleanEnv(work) + exe + suite);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("crossing_only"), std::string::npos) << ok.output;

  // An assets folder without scenarios: nothing to evaluate.
  fs::create_directories(work + "/empty_assets");
  const test::CommandResult empty =
      test::RunShell("cd " + test::ShellQuote(work) + " && " + CleanEnv(work) + exe +
                     " --assets empty_assets" + suite + "2");
  EXPECT_NE(empty.exit_code, 0) << empty.output;

  const test::CommandResult bad = test::RunShell(
      "cd " + test::ShellQuote(work) + " && " + CleanEnv(work) + exe + " --assets nowhere" + suite);
  EXPECT_EQ(bad.exit_code, aw::ToInt(aw::ExitCode::kUsage)) << bad.output;
  EXPECT_NE(bad.output.find("--assets: 'nowhere' is not a folder"), std::string::npos)
      << bad.output;
}

// An executable with no assets beside it and none named: a one-line error naming where it looked.
TEST_F(Installed, WithoutAssetsSaysWhereItLooked) {
  const std::string lone = *tmp_ / "lone/bin";
  fs::create_directories(lone);
  fs::copy_file(prefix_ + "/bin/aerowatch", lone + "/aerowatch");
  const test::CommandResult r = test::RunShell(
      "cd " + test::ShellQuote(*tmp_ / "lone") + " && " + CleanEnv(lone) +
      test::ShellQuote(lone + "/aerowatch") + " eval-detect --suite --no-real --frames 4 --out s");
  EXPECT_EQ(r.exit_code, aw::ToInt(aw::ExitCode::kInputError)) << r.output;
  const std::string looked = fs::canonical(*tmp_ / "lone").string() + "/share/aerowatch/assets";
  EXPECT_NE(r.output.find("no assets folder (looked in " + looked), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("AEROWATCH_ASSETS"), std::string::npos) << r.output;
}

// `cpack -G DEB` gives a package holding the tool and its assets whose Depends name the
// libraries it links (dpkg-shlibdeps).
TEST(Package, DebHoldsTheToolAndTheAssetsAndListsItsLibraries) {
  test::TempDir tmp("package");
  const test::CommandResult r = test::RunShell(
      "cd " + test::ShellQuote(AW_BUILD_DIR) + " && " + test::ShellQuote(AW_CPACK_COMMAND) +
      " -G DEB -B " + test::ShellQuote(tmp.path()) + " --config CPackConfig.cmake");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string deb;
  for (const auto& e : fs::directory_iterator(tmp.path()))
    if (e.path().extension() == ".deb") deb = e.path().string();
  ASSERT_FALSE(deb.empty()) << r.output;
  const test::CommandResult depends =
      test::RunShell("dpkg-deb -f " + test::ShellQuote(deb) + " Package Depends");
  ASSERT_EQ(depends.exit_code, 0) << depends.output;
  EXPECT_NE(depends.output.find("Package: aerowatch"), std::string::npos) << depends.output;
  for (const char* lib : {"libopencv-core", "libavcodec", "libosmesa6", "libc6"})
    EXPECT_NE(depends.output.find(lib), std::string::npos) << lib << " in " << depends.output;
  const test::CommandResult files = test::RunShell("dpkg-deb -c " + test::ShellQuote(deb));
  ASSERT_EQ(files.exit_code, 0) << files.output;
  for (const char* f : {"./usr/bin/aerowatch", "./usr/share/aerowatch/assets/params/default.json",
                        "./usr/share/aerowatch/assets/clips/real/README.md"})
    EXPECT_NE(files.output.find(f), std::string::npos) << f;
}

// In the build folder, the test executables (build/tests) find the link build/share/... through
// rule 3, as the build's own executables find it through rule 4.
TEST(Assets, BuildFolderLinkLeadsToTheSourceAssets) {
  ::unsetenv("AEROWATCH_ASSETS");
  const std::string dir = aw::FindAssetsDir();
  ASSERT_FALSE(dir.empty());
  EXPECT_EQ(fs::canonical(dir), fs::canonical(test::SourceDir() + "/assets"));
  EXPECT_TRUE(fs::is_directory(std::string(AW_BUILD_DIR) + "/share/aerowatch/assets"));
}

TEST(Assets, EnvironmentVariableComesBeforeTheExecutablesFolder) {
  test::TempDir tmp("assets_env");
  ::setenv("AEROWATCH_ASSETS", tmp.path().c_str(), 1);
  EXPECT_EQ(aw::FindAssetsDir(), tmp.path());
  ::setenv("AEROWATCH_ASSETS", (tmp / "missing").c_str(), 1);
  EXPECT_THROW(aw::FindAssetsDir(), aw::Error);
  ::unsetenv("AEROWATCH_ASSETS");
}

}  // namespace
