// Degenerate scenes (issue 8): featureless sky, black and saturated frames, heavy motion blur,
// an exposure jump, a camera looking straight down at water, a repeated frame, a dropped frame
// and rolling shake. None of these scenes holds an aircraft, so the bound is strict: not a
// single warning. The files `track` writes (tracks.csv, events.json, frames.csv) are written
// by the same code as the CLI and must hold no NaN or inf; frames whose homography is unusable
// are flagged in frames.csv (homography_ok = 0 with a status naming why).
//
// Scenes are rendered in the test by core/synth (bundled scenarios with their objects removed,
// shrunk to 240x180 and 40 frames) or drawn here, then manipulated frame by frame; they go
// through the real pipeline and tracker (RunTrackOnFrames), without encoding.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/common/fs_util.hpp"
#include "core/params/params.hpp"
#include "core/pipeline/detect_io.hpp"
#include "core/run/track_run.hpp"
#include "core/synth/renderer.hpp"
#include "core/synth/scenario.hpp"
#include "tests/test_support.hpp"

namespace aw {
namespace {

constexpr int kW = 240, kH = 180, kFrames = 40;
constexpr double kFps = 30.0;

// A bundled scenario without its objects, small and short; `edit` may change it further.
std::vector<cv::Mat> RenderScenario(const std::string& name,
                                    const std::function<void(synth::Scenario*)>& edit = {}) {
  synth::Scenario sc =
      synth::LoadScenario(test::SourceDir() + "/assets/scenarios/" + name + ".json");
  sc.objects.clear();
  sc.width_px = kW;
  sc.height_px = kH;
  sc.duration_s = kFrames / sc.fps;
  sc.ground.size_px = 512;
  if (edit) edit(&sc);
  synth::SceneRenderer renderer(sc);
  std::vector<cv::Mat> frames;
  cv::Mat bgr;
  synth::FrameTruth truth;
  for (int k = 0; k < renderer.frame_count(); ++k) {
    renderer.Render(k, &bgr, &truth);
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    frames.push_back(gray);
  }
  return frames;
}

// Water seen from straight above: low-contrast smooth ripples that drift on their own while
// the camera pans across them (nothing on the surface is fixed).
std::vector<cv::Mat> WaterFromAbove() {
  cv::RNG rng(33);
  auto layer = [&](double sigma) {
    cv::Mat noise(kH * 2, kW * 3, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma);
    cv::normalize(noise, noise, -1.0, 1.0, cv::NORM_MINMAX);
    return noise;
  };
  const cv::Mat swell = layer(9.0), ripples = layer(3.0);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < kFrames; ++k) {
    const cv::Mat a = swell(cv::Rect(2 * k, k / 2, kW, kH));
    const cv::Mat b = ripples(cv::Rect(kW * 2 - 3 * k, kH - k, kW, kH));
    cv::Mat f, out;
    cv::addWeighted(a, 7.0, b, 4.0, 90.0, f);
    f.convertTo(out, CV_8U);
    frames.push_back(out);
  }
  return frames;
}

struct RunFiles {
  std::vector<FrameRow> frames;
  int warnings = 0;
  int detections = 0;
  std::string tracks_csv, events_json, frames_csv;
};

// The real pipeline and tracker over `frames`, the outputs written as `track` writes them.
RunFiles Track(const std::vector<cv::Mat>& frames, const test::TempDir& dir) {
  TrackRun run;
  run.recorder.events.video = "degenerate";
  const Params params;
  RunTrackOnFrames(
      [&](int index, DecodedFrame* f) {
        if (index >= static_cast<int>(frames.size())) return false;
        f->gray = frames[static_cast<size_t>(index)];
        f->time_s = index / kFps;
        return true;
      },
      kFps, static_cast<long long>(frames.size()), params, &run);
  WriteTrackOutputs(dir.path(), run.batch.frames, run.recorder);
  RunFiles r;
  r.frames = run.batch.frames;
  r.warnings = static_cast<int>(run.recorder.events.warnings.size());
  r.detections = static_cast<int>(run.batch.detections.size());
  r.tracks_csv = ReadFileText(dir / "tracks.csv");
  r.events_json = ReadFileText(dir / "events.json");
  r.frames_csv = ReadFileText(dir / "frames.csv");
  return r;
}

// Whether `text` holds the word nan, inf or infinity (any case) as printf writes non-finite
// numbers: a maximal run of letters and underscores equal to one of them.
bool HasNonFiniteWord(const std::string& text) {
  std::string word;
  for (size_t i = 0; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : ' ';
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      continue;
    }
    if (word == "nan" || word == "inf" || word == "infinity") return true;
    word.clear();
  }
  return false;
}

// No warning at all, no NaN or inf in any file, every number in frames.csv finite, one row per
// frame. Returns the run for scene-specific checks.
RunFiles ExpectCalm(const std::string& scene, const std::vector<cv::Mat>& frames) {
  SCOPED_TRACE(scene);
  test::TempDir dir("degenerate");
  RunFiles r = Track(frames, dir);
  EXPECT_EQ(r.warnings, 0) << "false warnings on a scene without aircraft";
  EXPECT_EQ(r.frames.size(), frames.size());
  for (const std::string* text : {&r.tracks_csv, &r.events_json, &r.frames_csv})
    EXPECT_FALSE(HasNonFiniteWord(*text)) << text->substr(0, 400);
  const CsvTable t = ParseCsvTable(r.frames_csv, scene);
  EXPECT_EQ(t.rows.size(), frames.size());
  for (size_t i = 0; i < t.rows.size(); ++i)
    for (size_t c = 0; c < t.rows[i].size(); ++c)
      EXPECT_TRUE(std::isfinite(t.rows[i][c])) << "frame " << i + 1 << " column " << t.header[c];
  const int warn_col = t.Column("warnings");
  EXPECT_GE(warn_col, 0);
  int flagged = 0;
  for (const FrameRow& f : r.frames) flagged += f.homography_ok ? 0 : 1;
  std::printf("[ scene    ] %-22s %2zu frames, %2d flagged (no homography), %3d detections\n",
              scene.c_str(), r.frames.size(), flagged, r.detections);
  return r;
}

// Frames [first, last] are flagged in frames.csv: no usable homography, and a reason.
void ExpectFlagged(const RunFiles& r, int first, int last) {
  for (int k = first; k <= last; ++k) {
    const FrameRow& f = r.frames[static_cast<size_t>(k)];
    EXPECT_FALSE(f.homography_ok) << "frame " << k + 1;
    EXPECT_NE(f.status, HomographyStatus::kOk) << "frame " << k + 1;
  }
}

class DegenerateScenes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ground_ = new std::vector<cv::Mat>(RenderScenario("background_only_turn"));
  }
  static void TearDownTestSuite() {
    delete ground_;
    ground_ = nullptr;
  }
  static std::vector<cv::Mat> Ground() { return *ground_; }  // deep enough: edits replace Mats
  static std::vector<cv::Mat>* ground_;
};
std::vector<cv::Mat>* DegenerateScenes::ground_ = nullptr;

TEST_F(DegenerateScenes, PlainGroundIsTheBaseline) {
  const RunFiles r = ExpectCalm("ground (baseline)", Ground());
  int ok = 0;
  for (const FrameRow& f : r.frames) ok += f.homography_ok ? 1 : 0;
  EXPECT_GE(ok, kFrames - 2);  // the scenes below are degenerate, this one is not
}

TEST_F(DegenerateScenes, FeaturelessSkyFillingTheFrameIsFlaggedEveryFrame) {
  const RunFiles r = ExpectCalm("featureless sky", RenderScenario("sky_only"));
  int flagged = 0;
  for (size_t k = 1; k < r.frames.size(); ++k)
    if (!r.frames[k].homography_ok && r.frames[k].status != HomographyStatus::kOk) ++flagged;
  EXPECT_GE(flagged, 0.9 * static_cast<double>(r.frames.size() - 1));
}

TEST_F(DegenerateScenes, BlackAndSaturatedFramesAreFlagged) {
  for (const int value : {0, 255}) {
    std::vector<cv::Mat> frames = Ground();
    for (int k = 15; k < 20; ++k)
      frames[static_cast<size_t>(k)] = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(value));
    const RunFiles r =
        ExpectCalm(value == 0 ? "black frames 16-20" : "saturated frames 16-20", frames);
    ExpectFlagged(r, 15, 19);
    // Processing carries on: the ground is back a few frames later.
    int ok_after = 0;
    for (int k = 22; k < kFrames; ++k)
      ok_after += r.frames[static_cast<size_t>(k)].homography_ok ? 1 : 0;
    EXPECT_GE(ok_after, kFrames - 22 - 2);
  }
  // A whole clip of black frames.
  const RunFiles all_black = ExpectCalm(
      "all black", std::vector<cv::Mat>(kFrames, cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0))));
  ExpectFlagged(all_black, 1, static_cast<int>(all_black.frames.size()) - 1);
  EXPECT_EQ(all_black.detections, 0);
}

TEST_F(DegenerateScenes, HeavyMotionBlurExposureJumpAndWaterStayCalm) {
  std::vector<cv::Mat> blurred = Ground();
  cv::Mat kernel = cv::Mat::zeros(1, 21, CV_32F);
  kernel += 1.0f / 21.0f;
  for (cv::Mat& f : blurred) {
    cv::Mat b;
    cv::filter2D(f, b, -1, kernel);
    f = b;
  }
  ExpectCalm("heavy motion blur", blurred);

  std::vector<cv::Mat> jump = Ground();
  for (int k = 20; k < kFrames; ++k) {
    cv::Mat brighter;
    jump[static_cast<size_t>(k)].convertTo(brighter, CV_8U, 1.7, 25.0);
    jump[static_cast<size_t>(k)] = brighter;
  }
  ExpectCalm("exposure jump at 21", jump);

  ExpectCalm("straight down at water", WaterFromAbove());
}

TEST_F(DegenerateScenes, RepeatedAndDroppedFrames) {
  std::vector<cv::Mat> repeated = Ground();
  repeated[20] = repeated[19].clone();  // zero motion
  const RunFiles rep = ExpectCalm("repeated frame 21", repeated);
  const FrameRow& still = rep.frames[20];
  if (still.homography_ok) {  // zero motion: the estimate is the identity
    const cv::Matx33d d = still.curr_from_prev - cv::Matx33d::eye();
    EXPECT_LT(cv::norm(d.get_minor<2, 3>(0, 0)), 0.05);
  }
  std::vector<cv::Mat> dropped = Ground();
  dropped.erase(dropped.begin() + 20);  // double motion between frames 20 and 21
  ExpectCalm("dropped frame 21", dropped);
}

TEST_F(DegenerateScenes, RollingShakeStaysCalm) {
  ExpectCalm("rolling shake", RenderScenario("heavy_shake"));
  // Each frame also rolled by its own random angle about the centre (up to 3 degrees).
  std::vector<cv::Mat> rolled = Ground();
  cv::RNG rng(5);
  for (cv::Mat& f : rolled) {
    const cv::Mat rot =
        cv::getRotationMatrix2D(cv::Point2f(kW / 2.0f, kH / 2.0f), rng.uniform(-3.0, 3.0), 1.0);
    cv::Mat out;
    cv::warpAffine(f, out, rot, f.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    f = out;
  }
  ExpectCalm("random roll per frame", rolled);
}

}  // namespace
}  // namespace aw
