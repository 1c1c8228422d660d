// The analysis tool's real views and key handling, driven headless through OSMesa with scripted
// ImGui input.
#include <gtest/gtest.h>

#include <imgui_internal.h>
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "core/params/presets.hpp"
#include "tests/golden_support.hpp"
#include "tests/test_support.hpp"
#include "tests/ui_support.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/settings.hpp"

namespace {

using aw::ui::App;
using aw::ui::Key;
using aw::ui::Layer;

class UiApp : public ::testing::Test {
 protected:
  void SetUp() override {
    target_ = std::make_unique<aw::ui::OsmesaTarget>(cv::Size(1280, 800));
    app_ = std::make_unique<App>(target_.get());
    app_->OpenProcessor(std::make_unique<aw::test::SyntheticProcessor>(40), "synthetic");
    ASSERT_TRUE(app_->WaitForCurrent(10));
    app_->RunFrame(1.0 / 60);
  }
  void TearDown() override {
    app_.reset();
    target_.reset();
  }
  // Renders until the worker has the current frame on screen.
  void Settle() {
    ASSERT_TRUE(app_->WaitForCurrent(10));
    app_->RunFrame(1.0 / 60);
    app_->RunFrame(1.0 / 60);
  }
  cv::Mat ViewportPixels() {
    const cv::Mat all = target_->ReadPixels();
    const auto& v = app_->viewport();
    const cv::Rect r(cv::Point(static_cast<int>(v.canvas_min.x), static_cast<int>(v.canvas_min.y)),
                     cv::Point(static_cast<int>(v.canvas_max.x), static_cast<int>(v.canvas_max.y)));
    return all(r & cv::Rect(0, 0, all.cols, all.rows)).clone();
  }
  std::unique_ptr<aw::ui::OsmesaTarget> target_;
  std::unique_ptr<App> app_;
};

TEST(UiKeys, NoKeyIsBoundTwice) {
  const auto dups = aw::ui::DuplicateBindings(aw::ui::KeyBindings());
  std::string all;
  for (const auto& d : dups) all += d + "\n";
  EXPECT_TRUE(dups.empty()) << all;
}

TEST(UiKeys, DuplicateDetectorFindsACollision) {
  auto table = aw::ui::KeyBindings();
  table.push_back({Key::kRight, false, aw::ui::Action::kLastFrame, "Right", "clash", false});
  table.push_back({Key::kRight, true, aw::ui::Action::kFirstFrame, "Shift+Right", "clash", false});
  EXPECT_EQ(aw::ui::DuplicateBindings(table).size(), 2u);
}

TEST_F(UiApp, RightArrowAdvancesExactlyOneFrame) {
  ASSERT_EQ(app_->state().current_frame, 0);
  aw::test::PressKey(app_.get(), Key::kRight);
  EXPECT_EQ(app_->state().current_frame, 1);
  aw::test::PressKey(app_.get(), Key::kPeriod);
  EXPECT_EQ(app_->state().current_frame, 2);
  aw::test::PressKey(app_.get(), Key::kComma);
  EXPECT_EQ(app_->state().current_frame, 1);
  aw::test::PressKey(app_.get(), Key::kRight, /*shift=*/true);
  EXPECT_EQ(app_->state().current_frame, 11);
  aw::test::PressKey(app_.get(), Key::kLeft, /*shift=*/true);
  EXPECT_EQ(app_->state().current_frame, 1);
  aw::test::PressKey(app_.get(), Key::kLeft);
  EXPECT_EQ(app_->state().current_frame, 0);
  aw::test::PressKey(app_.get(), Key::kLeft);  // clamped at the first frame
  EXPECT_EQ(app_->state().current_frame, 0);
}

TEST_F(UiApp, HomeReturnsToFirstFrameAndEndGoesToLast) {
  aw::test::PressKey(app_.get(), Key::kEnd);
  EXPECT_EQ(app_->state().current_frame, 39);
  Settle();
  EXPECT_EQ(app_->shown()->result->frame_index, 39);
  aw::test::PressKey(app_.get(), Key::kHome);
  EXPECT_EQ(app_->state().current_frame, 0);
  Settle();
  EXPECT_EQ(app_->shown()->result->frame_index, 0);
}

TEST_F(UiApp, SpaceAndShuttleKeysDrivePlayback) {
  aw::test::PressKey(app_.get(), Key::kSpace);
  EXPECT_TRUE(app_->state().playing);
  aw::test::PressKey(app_.get(), Key::kK);
  EXPECT_FALSE(app_->state().playing);
  aw::test::PressKey(app_.get(), Key::kL);
  EXPECT_TRUE(app_->state().playing);
  EXPECT_EQ(app_->state().shuttle, 1);
  aw::test::PressKey(app_.get(), Key::kL);
  EXPECT_EQ(app_->state().shuttle, 2);
  aw::test::PressKey(app_.get(), Key::kJ);
  EXPECT_EQ(app_->state().shuttle, -1);
  aw::test::PressKey(app_.get(), Key::kRightBracket);
  EXPECT_DOUBLE_EQ(app_->state().speed, 2.0);
  aw::test::PressKey(app_.get(), Key::kLeftBracket);
  aw::test::PressKey(app_.get(), Key::kLeftBracket);
  EXPECT_DOUBLE_EQ(app_->state().speed, 0.5);
}

TEST_F(UiApp, PlaybackAdvancesWithTimeAndWaitsForTheWorker) {
  app_->Apply(aw::ui::cmd::TogglePlay{});
  // 25 fps: every 40 ms of UI time is one frame once the previous one is on screen.
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(app_->WaitForCurrent(10));
    app_->RunFrame(0.001);  // picks up the result
    app_->RunFrame(0.040);  // one frame of time
  }
  EXPECT_EQ(app_->state().current_frame, 5);
}

// The fps readout is the rate frames reach the screen while playing, not the rate asked for:
// UI frames 20 ms apart show the 25 fps clip at 25 fps; 50 ms apart (drawing too slow, at most
// one frame per UI frame) at 20 fps.
TEST_F(UiApp, PlaybackFpsReadoutMeasuresFramesShownNotTheRateAskedFor) {
  const auto play = [&](double dt_s, int ui_frames) {
    for (int i = 0; i < ui_frames; ++i) {
      ASSERT_TRUE(app_->WaitForCurrent(10));
      app_->RunFrame(dt_s);
    }
  };
  EXPECT_EQ(app_->playback_fps(), 0);
  app_->Apply(aw::ui::cmd::TogglePlay{});
  play(0.020, 20);
  EXPECT_NEAR(app_->playback_fps(), 25, 0.5);
  play(0.050, 22);
  EXPECT_NEAR(app_->playback_fps(), 20, 0.5);
  app_->Apply(aw::ui::cmd::TogglePlay{});
  app_->RunFrame(0.001);
  EXPECT_EQ(app_->playback_fps(), 0);
}

TEST_F(UiApp, KeysAreIgnoredWhileATextFieldHasFocus) {
  // The "open a video" path field at the top of the side panel (1280 wide: side x >= 908).
  aw::test::Click(app_.get(), ImVec2(1000, 15));
  app_->RunFrame(1.0 / 60);
  ASSERT_TRUE(ImGui::GetIO().WantTextInput) << "the click did not focus the text field";
  aw::test::PressKey(app_.get(), Key::kRight);
  aw::test::PressKey(app_.get(), Key::kEnd);
  EXPECT_EQ(app_->state().current_frame, 0);
}

TEST_F(UiApp, HelpOverlayListsEveryBinding) {
  EXPECT_TRUE(app_->help_lines().empty());
  const cv::Mat before = target_->ReadPixels();
  aw::test::PressKey(app_.get(), Key::kSlash, /*shift=*/true);  // '?'
  ASSERT_TRUE(app_->state().show_help);
  app_->RunFrame(1.0 /
                 60);  // an auto-sized window is measured on its first frame, drawn on the next
  const auto& lines = app_->help_lines();
  for (const auto& b : aw::ui::KeyBindings()) {
    const std::string want = std::string(b.keys) + "  " + b.what;
    EXPECT_NE(std::find(lines.begin(), lines.end(), want), lines.end()) << want;
  }
  EXPECT_EQ(lines.size(), aw::ui::KeyBindings().size());
  // And it is really on screen: the centre of the window changed.
  const cv::Mat after = target_->ReadPixels();
  if (const char* dir = std::getenv("AW_UI_SCREENSHOTS")) {
    cv::Mat bgr;
    cv::cvtColor(after, bgr, cv::COLOR_RGBA2BGR);
    cv::imwrite(std::string(dir) + "/help_overlay.png", bgr);
  }
  const cv::Rect centre(540, 300, 200, 200);
  EXPECT_GT(aw::test::MeanAbsDiff(before(centre), after(centre)), 5.0);
  aw::test::PressKey(app_.get(), Key::kEscape);
  EXPECT_FALSE(app_->state().show_help);
}

TEST_F(UiApp, TogglingTheMaskLayerChangesViewportPixels) {
  Settle();
  ASSERT_TRUE(app_->state().layers[static_cast<size_t>(Layer::kMask)].visible);
  const cv::Mat with_mask = ViewportPixels();
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kMask, false, 0.55f});
  app_->RunFrame(1.0 / 60);
  const cv::Mat without_mask = ViewportPixels();
  ASSERT_EQ(with_mask.size(), without_mask.size());
  cv::Mat diff;
  cv::absdiff(with_mask, without_mask, diff);
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_RGBA2GRAY);
  const int changed = cv::countNonZero(gray > 20);
  // The square (40x30 image px) at fit zoom ~1.41: about 2400 screen pixels, and nothing else.
  EXPECT_GT(changed, 1500);
  EXPECT_LT(changed, 4000);
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kMask, true, 0.55f});
  app_->RunFrame(1.0 / 60);
  EXPECT_LT(aw::test::MeanAbsDiff(ViewportPixels(), with_mask), 1e-9);
}

TEST_F(UiApp, WheelZoomsAroundTheCursor) {
  Settle();
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(300, 300);
  app_->RunFrame(1.0 / 60);
  const int x0 = app_->viewport().pixel_x;
  const int y0 = app_->viewport().pixel_y;
  ASSERT_GE(x0, 0);
  io.MouseWheel = 2;
  app_->RunFrame(1.0 / 60);
  io.MouseWheel = 0;
  app_->RunFrame(1.0 / 60);
  EXPECT_FALSE(app_->state().view.fit);
  EXPECT_GT(app_->state().view.zoom, 2.0f);
  // The image pixel under the cursor stays under the cursor.
  EXPECT_NEAR(app_->viewport().pixel_x, x0, 1);
  EXPECT_NEAR(app_->viewport().pixel_y, y0, 1);
}

TEST_F(UiApp, ParameterChangeReachesTheWorkerAndMarksFramesStale) {
  Settle();
  const auto v0 = app_->params_version();
  app_->Apply(aw::ui::cmd::SetParam{"detect.threshold", 40});
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, 40);
  EXPECT_GT(app_->params_version(), v0);
  ASSERT_TRUE(app_->WaitForCurrent(10));
  EXPECT_EQ(app_->session()->Latest()->params_version, app_->params_version());
  // Out of range is clamped to the descriptor's range; a rejected combination changes nothing.
  app_->Apply(aw::ui::cmd::SetParam{"detect.threshold", 1e9});
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, 255);
  app_->Apply(aw::ui::cmd::SetParam{"detect.min_area_px", 1e7});
  EXPECT_EQ(app_->state().params.detect.min_area_px, aw::Params{}.detect.min_area_px);
  EXPECT_NE(app_->state().status.find("min_area_px"), std::string::npos);
  app_->Apply(aw::ui::cmd::ResetParams{"detect", ""});
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, aw::Params{}.detect.threshold);
}

// The params panel's preset list: choosing a bundled preset loads it over the defaults (the
// worker reruns with it), and Reset all returns to the defaults.
TEST_F(UiApp, ABundledPresetLoadsOverTheDefaultsAndResetAllUndoesIt) {
  Settle();
  const std::string path = aw::PresetPath("plain_erosion");
  ASSERT_FALSE(path.empty());
  const auto v0 = app_->params_version();
  app_->Apply(aw::ui::cmd::LoadParams{path});
  EXPECT_FALSE(app_->state().params.detect.erode_reconstruct);
  EXPECT_EQ(app_->state().params.track.rebirth_frames, 0);
  EXPECT_EQ(app_->state().params.detect.threshold, aw::Params{}.detect.threshold);
  EXPECT_EQ(app_->state().params_path, path);
  EXPECT_GT(app_->params_version(), v0);
  ASSERT_TRUE(app_->WaitForCurrent(10));
  EXPECT_EQ(app_->session()->Latest()->params_version, app_->params_version());
  app_->RunFrame(1.0 / 60);  // the panel draws with the preset current
  app_->Apply(aw::ui::cmd::ResetParams{"", ""});
  EXPECT_TRUE(app_->state().params.detect.erode_reconstruct);
  EXPECT_EQ(app_->state().params.track.rebirth_frames, aw::Params{}.track.rebirth_frames);
}

// Undo/redo of parameter changes: every change (slider, reset, preset) is one step, one slider
// drag is one step, Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y walk the steps, and the history is bounded.
TEST_F(UiApp, CtrlZUndoesParameterChangesAndCtrlShiftZRedoesThem) {
  namespace cmd = aw::ui::cmd;
  const double k0 = app_->state().params.detect.adaptive_k;
  app_->Apply(cmd::SetParam{"detect.adaptive_k", 9});
  app_->Apply(cmd::SetParam{"detect.threshold", 40});
  // A drag of detect.adaptive_k over three frames: one step.
  app_->Apply(cmd::SetParam{"detect.adaptive_k", 10});
  app_->Apply(cmd::SetParam{"detect.adaptive_k", 11, /*continues=*/true});
  app_->Apply(cmd::SetParam{"detect.adaptive_k", 12, /*continues=*/true});
  EXPECT_EQ(app_->param_history().undo_depth(), 3u);
  const auto v = app_->params_version();
  ImGuiIO& io = ImGui::GetIO();
  io.KeyCtrl = true;
  aw::test::PressKey(app_.get(), Key::kZ);
  io.KeyCtrl = true;
  EXPECT_DOUBLE_EQ(app_->state().params.detect.adaptive_k, 9);  // the whole drag undone
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, 40);
  EXPECT_GT(app_->params_version(), v);  // the worker reruns with the restored set
  aw::test::PressKey(app_.get(), Key::kZ);
  io.KeyCtrl = true;
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, aw::Params{}.detect.threshold);
  aw::test::PressKey(app_.get(), Key::kZ);
  io.KeyCtrl = true;
  EXPECT_DOUBLE_EQ(app_->state().params.detect.adaptive_k, k0);
  aw::test::PressKey(app_.get(), Key::kZ);  // nothing left: no change
  io.KeyCtrl = true;
  EXPECT_DOUBLE_EQ(app_->state().params.detect.adaptive_k, k0);
  EXPECT_EQ(app_->state().status, "nothing to undo");
  aw::test::PressKey(app_.get(), Key::kZ, /*shift=*/true);
  io.KeyCtrl = true;
  EXPECT_DOUBLE_EQ(app_->state().params.detect.adaptive_k, 9);
  aw::test::PressKey(app_.get(), Key::kY);
  io.KeyCtrl = false;
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, 40);
  // Z without Ctrl is not undo.
  aw::test::PressKey(app_.get(), Key::kZ);
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, 40);
  // A new change clears what could be redone; a reset is a step of its own.
  app_->Apply(cmd::ResetParams{"", ""});
  EXPECT_EQ(app_->param_history().redo_depth(), 0u);
  app_->Apply(cmd::Undo{});
  EXPECT_DOUBLE_EQ(app_->state().params.detect.threshold, 40);
  EXPECT_DOUBLE_EQ(app_->state().params.detect.adaptive_k, 9);
  // Bounded: the oldest steps are dropped.
  for (int i = 0; i < 150; ++i) app_->Apply(cmd::SetParam{"detect.threshold", 20.0 + (i % 2)});
  EXPECT_EQ(app_->param_history().undo_depth(), aw::ui::ParamHistory::kMaxUndo);
}

// A synthetic clip whose whole-clip pass has a track warning at frames 5, 6 and 20 (0-based).
class WarningProcessor : public aw::test::SyntheticProcessor {
 public:
  WarningProcessor() : SyntheticProcessor(40) {
    auto h = std::make_shared<aw::ui::ClipHistory>();
    h->frame_count = h->frames_done = 40;
    h->frames.resize(40);
    for (auto& f : h->frames) f.computed = true;
    for (int k : {5, 6, 20}) h->frames[static_cast<size_t>(k)].warning = true;
    history_ = h;
  }
  std::shared_ptr<const aw::ui::ClipHistory> History() const override { return history_; }

 private:
  std::shared_ptr<const aw::ui::ClipHistory> history_;
};

// N / Shift+N jump to the next / previous frame where a track warns; with none left the frame
// stays and the status says so. The transport bar's go-to box seeks to a typed frame (1-based).
TEST_F(UiApp, NJumpsToTheNextWarningAndTheGoToBoxSeeks) {
  app_->OpenProcessor(std::make_unique<WarningProcessor>(), "warnings");
  for (int i = 0; i < 200 && !app_->session()->History(); ++i) Settle();
  ASSERT_TRUE(app_->session()->History()) << "the pass never reported";
  aw::test::PressKey(app_.get(), Key::kN);
  EXPECT_EQ(app_->state().current_frame, 5);
  aw::test::PressKey(app_.get(), Key::kN);
  EXPECT_EQ(app_->state().current_frame, 6);
  aw::test::PressKey(app_.get(), Key::kN);
  EXPECT_EQ(app_->state().current_frame, 20);
  aw::test::PressKey(app_.get(), Key::kN);
  EXPECT_EQ(app_->state().current_frame, 20);
  EXPECT_NE(app_->state().status.find("no warning after frame 21"), std::string::npos)
      << app_->state().status;
  aw::test::PressKey(app_.get(), Key::kN, /*shift=*/true);
  EXPECT_EQ(app_->state().current_frame, 6);
  app_->Apply(aw::ui::cmd::Seek{30});
  aw::test::PressKey(app_.get(), Key::kN, /*shift=*/true);
  EXPECT_EQ(app_->state().current_frame, 20);

  // The go-to box: the InputInt "##goto" in the Timeline window's transport row.
  ImGuiWindow* timeline = ImGui::FindWindowByName("Timeline");
  ASSERT_NE(timeline, nullptr);
  const ImGuiID id = timeline->GetID("##goto");
  app_->RunFrame(1.0 / 60);
  // Find its rectangle: ImGui keeps the last item data per window only, so click along the row.
  bool focused = false;
  for (float x = 200; x < 480 && !focused; x += 6) {
    aw::test::Click(app_.get(), ImVec2(x, timeline->Pos.y + 16));
    focused = ImGui::GetActiveID() == id;
    if (app_->state().playing) app_->Apply(aw::ui::cmd::TogglePlay{});
    if (!focused && app_->state().current_frame != 20) app_->Apply(aw::ui::cmd::Seek{20});
  }
  ASSERT_TRUE(focused) << "no click reached the go-to box";
  ImGuiIO& io = ImGui::GetIO();
  io.KeyCtrl = true;
  io.KeysDown['A'] = true;  // select all
  app_->RunFrame(1.0 / 60);
  io.KeysDown['A'] = false;
  io.KeyCtrl = false;
  io.AddInputCharactersUTF8("33");
  app_->RunFrame(1.0 / 60);
  EXPECT_EQ(app_->state().current_frame, 20);  // nothing before Enter
  io.KeysDown[io.KeyMap[ImGuiKey_Enter]] = true;
  app_->RunFrame(1.0 / 60);
  io.KeysDown[io.KeyMap[ImGuiKey_Enter]] = false;
  app_->RunFrame(1.0 / 60);
  EXPECT_EQ(app_->state().current_frame, 32);
}

// Number keys toggle the layers (opacity kept), and the help lists them: 1..8 the layers of the
// paper's pipeline, 9 and 0 the track-before-detect heat maps (listed, in Layer order, after the
// masks they are drawn over).
TEST_F(UiApp, NumberKeysToggleTheLayers) {
  const Key keys[] = {Key::k1, Key::k2, Key::k3, Key::k9, Key::k0,
                      Key::k4, Key::k5, Key::k6, Key::k7, Key::k8};
  static_assert(sizeof keys / sizeof keys[0] == aw::ui::kLayerCount);
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kTracks, true, 0.4f});
  for (int i = 0; i < aw::ui::kLayerCount; ++i) {
    SCOPED_TRACE(aw::ui::LayerName(static_cast<Layer>(i)));
    const auto before = app_->state().layers;
    aw::test::PressKey(app_.get(), keys[i]);
    for (int j = 0; j < aw::ui::kLayerCount; ++j) {
      const auto& now = app_->state().layers[static_cast<size_t>(j)];
      const auto& was = before[static_cast<size_t>(j)];
      EXPECT_EQ(now.visible, i == j ? !was.visible : was.visible) << "layer " << j;
      EXPECT_FLOAT_EQ(now.opacity, was.opacity);
    }
    aw::test::PressKey(app_.get(), keys[i]);
    EXPECT_EQ(app_->state().layers[static_cast<size_t>(i)].visible,
              before[static_cast<size_t>(i)].visible);
  }
  // Hiding the detections layer by key changes what the viewport draws.
  Settle();
  const cv::Mat with_tracks = ViewportPixels();
  aw::test::PressKey(app_.get(), Key::k6);  // detections (the synthetic clip's box)
  Settle();
  EXPECT_GT(aw::test::MeanAbsDiff(with_tracks, ViewportPixels()), 0.0);
}

// The Parameters tab's search box: typed text keeps only the rows whose key contains it (any
// case), with their stages opened; cleared, every row shows again (the stages the search opened
// stay open).
TEST_F(UiApp, ParameterSearchShowsOnlyTheMatchingRows) {
  aw::test::Click(app_.get(), ImVec2(1015, 38));  // the "Parameters" tab (1280 wide)
  app_->RunFrame(1.0 / 60);
  const std::vector<std::string> before = app_->param_rows_drawn();
  ASSERT_FALSE(before.empty()) << "the Parameters tab is not showing";
  aw::test::Click(app_.get(), ImVec2(1000, 126));  // the search box, under Load/Save and presets
  ASSERT_TRUE(ImGui::GetIO().WantTextInput) << "the click did not focus the search box";
  ImGui::GetIO().AddInputCharactersUTF8("GATE");  // keys of two stages, track and collision
  app_->RunFrame(1.0 / 60);
  app_->RunFrame(1.0 / 60);
  const std::vector<std::string> found = app_->param_rows_drawn();
  ASSERT_FALSE(found.empty());
  int all_gate = 0;
  for (const aw::ParamInfo& p : aw::ParamTable())
    all_gate += p.key.find("gate") != std::string::npos ? 1 : 0;
  EXPECT_EQ(static_cast<int>(found.size()), all_gate);  // every stage opened, every match shown
  for (const std::string& k : found) EXPECT_NE(k.find("gate"), std::string::npos) << k;
  EXPECT_LT(found.size(), aw::ParamTable().size());
  ImGuiIO& io = ImGui::GetIO();
  for (int i = 0; i < 4; ++i) {  // one backspace per letter of "GATE"
    io.KeysDown[io.KeyMap[ImGuiKey_Backspace]] = true;
    app_->RunFrame(1.0 / 60);
    io.KeysDown[io.KeyMap[ImGuiKey_Backspace]] = false;
    app_->RunFrame(1.0 / 60);
  }
  const std::vector<std::string> after = app_->param_rows_drawn();
  for (const std::string& k : before)
    EXPECT_NE(std::find(after.begin(), after.end(), k), after.end()) << k;
  EXPECT_GT(after.size(), found.size());
}

// Golden image: a fixed synthetic frame through the viewport, headless. Tolerance: mean
// absolute difference <= 0.5 grey levels per channel and < 0.2 % of pixels off by more than 24
// (llvmpipe versions may differ in rasterisation of anti-aliased edges). Regenerate with
// AW_UPDATE_GOLDEN=1 after an intended change to the views.
TEST_F(UiApp, ViewportMatchesGoldenImage) {
  app_->Apply(aw::ui::cmd::Seek{10});
  app_->Apply(aw::ui::cmd::SetLayer{Layer::kFlow, true, 0.9f});
  Settle();
  cv::Mat rgba = ViewportPixels();
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  aw::test::ExpectMatchesGolden(bgr, "viewport_synthetic.png");
}

TEST(UiOsmesa, TextureRoundTripThroughTheFramebuffer) {
  aw::ui::OsmesaTarget target(cv::Size(64, 48));
  cv::Mat img(16, 16, CV_8UC3, cv::Scalar(10, 20, 200));  // BGR: red-ish
  aw::ui::Texture tex;
  target.UploadTexture(img, &tex, aw::ui::TextureFormat::kAuto);
  ASSERT_NE(tex.id, nullptr);
  target.BeginFrame(1.0 / 60);
  ImGui::GetForegroundDrawList()->AddImage(tex.id, ImVec2(8, 8), ImVec2(24, 24));
  target.EndFrame();
  const cv::Mat px = target.ReadPixels();
  ASSERT_EQ(px.type(), CV_8UC4);
  const cv::Vec4b c = px.at<cv::Vec4b>(16, 16);  // RGBA, top row first
  EXPECT_EQ(c[0], 200);
  EXPECT_EQ(c[1], 20);
  EXPECT_EQ(c[2], 10);
  const cv::Vec4b bg = px.at<cv::Vec4b>(40, 40);
  EXPECT_LT(bg[0], 40);
  target.ReleaseTexture(&tex);
  EXPECT_EQ(tex.handle, 0u);
}

}  // namespace

namespace {

TEST(UiSettings, RoundTripAndToleratesJunk) {
  aw::ui::UiState s = aw::ui::DefaultUiState();
  s.layers[static_cast<size_t>(aw::ui::Layer::kDifference)] = {true, 0.25f};
  s.layers[static_cast<size_t>(aw::ui::Layer::kFeatures)] = {false, 0.5f};
  s.speed = 2.0;
  s.side_by_side = true;
  s.side_layer = aw::ui::Layer::kMaskRaw;
  s.recent_files = {"/a/b.mp4", "/c.mkv"};
  s.params_path = "p.json";
  aw::test::TempDir dir("settings");
  ASSERT_TRUE(aw::ui::SaveSettingsFile(dir / "settings.json", s));
  aw::ui::UiState back = aw::ui::DefaultUiState();
  aw::ui::LoadSettingsFile(dir / "settings.json", &back);
  for (int i = 0; i < aw::ui::kLayerCount; ++i) {
    EXPECT_EQ(back.layers[static_cast<size_t>(i)].visible,
              s.layers[static_cast<size_t>(i)].visible);
    EXPECT_FLOAT_EQ(back.layers[static_cast<size_t>(i)].opacity,
                    s.layers[static_cast<size_t>(i)].opacity);
  }
  EXPECT_DOUBLE_EQ(back.speed, 2.0);
  EXPECT_TRUE(back.side_by_side);
  EXPECT_EQ(back.side_layer, aw::ui::Layer::kMaskRaw);
  EXPECT_EQ(back.recent_files, s.recent_files);
  EXPECT_EQ(back.params_path, "p.json");
  // Junk: wrong types and unknown layers are ignored, values clamped; a broken file is ignored.
  aw::ui::UiState junk = aw::ui::DefaultUiState();
  aw::ui::ApplySettingsJson(nlohmann::json::parse(R"({"speed": 1000, "side_by_side": "yes",
      "layers": {"nope": {"visible": true}, "features": {"opacity": 7}}})"),
                            &junk);
  EXPECT_DOUBLE_EQ(junk.speed, 8.0);
  EXPECT_FALSE(junk.side_by_side);
  EXPECT_FLOAT_EQ(junk.layers[static_cast<size_t>(aw::ui::Layer::kFeatures)].opacity, 1.0f);
  std::ofstream(dir / "broken.json") << "{not json";
  aw::ui::UiState keep = aw::ui::DefaultUiState();
  aw::ui::LoadSettingsFile(dir / "broken.json", &keep);
  aw::ui::LoadSettingsFile(dir / "missing.json", &keep);
  EXPECT_DOUBLE_EQ(keep.speed, 1.0);
}

}  // namespace

namespace {

// libGL and libOSMesa must never share a process (their gl* names collide silently): this
// headless test binary has OSMesa mapped and no libGL/libOpenGL (the providers of gl* names);
// the window binary the other way. (libGLX/libGLdispatch do come in with Debian's
// libopencv_core, built with OpenGL interop; they define glX* and dispatch symbols, no gl*.)
TEST(UiLinking, HeadlessBinaryMapsOsmesaAndNoLibGl) {
  aw::ui::OsmesaTarget target(cv::Size(32, 32));  // make sure the library is loaded
  std::ifstream maps("/proc/self/maps");
  std::string line, all;
  while (std::getline(maps, line)) all += line + "\n";
  EXPECT_NE(all.find("libOSMesa"), std::string::npos);
  EXPECT_EQ(all.find("/libGL.so"), std::string::npos);
  EXPECT_EQ(all.find("/libOpenGL.so"), std::string::npos);
}

TEST(UiLinking, WindowBinaryLinksNoOsmesaAndCliNoLibGl) {
  const std::string gui = std::filesystem::path(AW_BINARY).parent_path() / "aerowatch-gui";
  if (!std::filesystem::exists(gui)) GTEST_SKIP() << "built without the window (AW_BUILD_GUI=OFF)";
  auto ldd = [](const std::string& bin) {
    std::string out;
    FILE* p = ::popen(("ldd " + aw::test::ShellQuote(bin) + " 2>&1").c_str(), "r");
    char buf[512];
    while (p != nullptr && fgets(buf, sizeof buf, p) != nullptr) out += buf;
    if (p != nullptr) ::pclose(p);
    return out;
  };
  const std::string g = ldd(gui);
  EXPECT_NE(g.find("libglfw"), std::string::npos) << g;
  EXPECT_EQ(g.find("libOSMesa"), std::string::npos) << g;
  const std::string c = ldd(AW_BINARY);
  EXPECT_EQ(c.find("libGL.so"), std::string::npos) << c;
  EXPECT_EQ(c.find("libOpenGL"), std::string::npos) << c;
  EXPECT_EQ(c.find("libglfw"), std::string::npos) << c;
}

}  // namespace
