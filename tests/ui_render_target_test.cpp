// The offscreen render target draws what the views put into ImGui, however large.
#include <gtest/gtest.h>
#include <imgui.h>

#include <opencv2/core.hpp>

#include "ui/frame_source.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/panels.hpp"
#include "ui/ui_state.hpp"

namespace {

// One window covering the framebuffer whose draw list holds `rects` filled 1x1 rectangles (4
// vertices each) in dark grey, then one 8x8 square in pure green at (x, y).
cv::Mat DrawRectsThenAGreenSquare(aw::ui::OsmesaTarget* target, int rects, int x, int y) {
  EXPECT_TRUE(target->BeginFrame(1.0 / 30));
  const cv::Size size = target->size();
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(size.width), static_cast<float>(size.height)));
  ImGui::Begin("mesh", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  for (int i = 0; i < rects; ++i) {
    const float px = static_cast<float>(i % 64), py = static_cast<float>((i / 64) % 16);
    dl->AddRectFilled(ImVec2(px, py), ImVec2(px + 1, py + 1), IM_COL32(60, 60, 60, 255));
  }
  dl->AddRectFilled(ImVec2(static_cast<float>(x), static_cast<float>(y)),
                    ImVec2(static_cast<float>(x + 8), static_cast<float>(y + 8)),
                    IM_COL32(0, 255, 0, 255));
  ImGui::End();
  target->EndFrame();
  return target->ReadPixels();
}

// Draws the probability plot of `in` (620 x 180 px) in a window over a 640 x 200 target and reads
// the pixels back; ImGui::GetDrawData() holds its draw lists until the next frame.
cv::Mat DrawPlot(aw::ui::OsmesaTarget* target, const aw::ui::ViewInput& in) {
  EXPECT_TRUE(target->BeginFrame(1.0 / 30));
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(640, 200));
  ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration);
  aw::ui::CommandQueue cmds;
  aw::ui::DrawProbabilityPlot(in, ImVec2(620, 180), &cmds);
  ImGui::End();
  target->EndFrame();
  return target->ReadPixels();
}

}  // namespace

TEST(OsmesaTarget, DrawsADrawListOfMoreThan65536VerticesUpToItsLastShape) {
  aw::ui::OsmesaTarget target(cv::Size(160, 120));
  // 40000 rectangles: 160000 vertices, beyond what 16-bit indices address from one base.
  const cv::Mat rgba = DrawRectsThenAGreenSquare(&target, 40000, 100, 80);
  ASSERT_EQ(rgba.type(), CV_8UC4);
  const cv::Vec4b green = rgba.at<cv::Vec4b>(84, 104);
  EXPECT_EQ(green[0], 0);
  EXPECT_EQ(green[1], 255);
  EXPECT_EQ(green[2], 0);
  const cv::Vec4b grey = rgba.at<cv::Vec4b>(5, 5);  // a rectangle from the first vertices
  EXPECT_EQ(grey[0], 60);
  EXPECT_EQ(grey[1], 60);
}

TEST(OsmesaTarget, ASmallDrawListDrawsTheSameAfterALargeOne) {
  aw::ui::OsmesaTarget target(cv::Size(160, 120));
  const cv::Mat before = DrawRectsThenAGreenSquare(&target, 100, 20, 40).clone();
  DrawRectsThenAGreenSquare(&target, 40000, 100, 80);
  const cv::Mat after = DrawRectsThenAGreenSquare(&target, 100, 20, 40);
  EXPECT_EQ(cv::norm(before, after, cv::NORM_INF), 0.0);
  EXPECT_EQ(after.at<cv::Vec4b>(44, 24)[1], 255);
}

// The probability plot of a long clip draws a bounded mesh: a track's points are kept at most
// four per pixel column, so 20 tracks over 36000 frames (720000 points) stay under 400000
// vertices in a 600-px plot, and the tracks are still drawn.
TEST(ProbabilityPlot, ALongClipsTracksDrawABoundedMeshAndStillShow) {
  aw::ui::OsmesaTarget target(cv::Size(640, 200));
  aw::ui::UiState s = aw::ui::DefaultUiState();
  s.frame_count = 36000;
  s.current_frame = 0;
  aw::ui::ClipHistory h;
  h.frame_count = h.frames_done = s.frame_count;
  for (int id = 1; id <= 20; ++id) {
    aw::ui::TrackSummary t;
    t.id = id;
    t.first_frame = 0;
    t.last_frame = s.frame_count - 1;
    for (int k = 0; k < s.frame_count; ++k)
      t.probability.emplace_back(
          k, 0.2f + 0.02f * static_cast<float>(id) + 0.1f * static_cast<float>((k / 7) % 2));
    t.p_warn = t.probability;  // the default decision's series
    h.tracks.push_back(std::move(t));
  }
  aw::ui::ViewInput in;
  in.state = &s;
  in.history = &h;
  const cv::Mat rgba = DrawPlot(&target, in);
  const ImDrawData* dd = ImGui::GetDrawData();
  ASSERT_NE(dd, nullptr);
  EXPECT_LT(dd->TotalVtxCount, 400000);
  int blue = 0;  // the unwarned tracks' colour (110, 170, 230), blended
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      if (p[2] > 150 && p[2] > p[0] + 60) ++blue;
    }
  EXPECT_GT(blue, 2000);
}

namespace {

// The row (of the rendered plot) holding the most pure-white pixels: the selected track's line
// where it is flat.
int WhitestRow(aw::ui::OsmesaTarget* target, const aw::ui::ViewInput& in) {
  const cv::Mat rgba = DrawPlot(target, in);
  int best_row = -1, best = 0;
  for (int y = 0; y < rgba.rows; ++y) {
    int n = 0;
    for (int x = 0; x < rgba.cols; ++x) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      n += p[0] > 240 && p[1] > 240 && p[2] > 240;
    }
    if (n > best) best = n, best_row = y;
  }
  return best_row;
}

}  // namespace

// The plot shows the probability the warning decision thresholds: under the collision decision a
// track's p_warn (here 0.95, over p*), under the paper's decision its approach probability (0.3).
TEST(ProbabilityPlot, PlotsTheProbabilityTheWarningDecisionThresholds) {
  aw::ui::OsmesaTarget target(cv::Size(640, 200));
  aw::ui::UiState s = aw::ui::DefaultUiState();
  s.frame_count = 100;
  s.current_frame = 0;
  s.selected_track = 7;  // drawn in white
  aw::ui::ClipHistory h;
  h.frame_count = h.frames_done = s.frame_count;
  aw::ui::TrackSummary t;
  t.id = 7;
  t.first_frame = 5;
  t.last_frame = 95;
  for (int k = 5; k <= 95; ++k) t.probability.emplace_back(k, 0.3f);
  for (int k = 30; k <= 95; ++k) t.p_warn.emplace_back(k, 0.95f);
  h.tracks.push_back(t);
  aw::ui::ViewInput in;
  in.state = &s;
  in.history = &h;
  s.params.warning.decision = aw::WarningDecision::kCollision;
  const int collision_row = WhitestRow(&target, in);
  s.params.warning.decision = aw::WarningDecision::kPaper;
  const int paper_row = WhitestRow(&target, in);
  ASSERT_GE(collision_row, 0);
  ASSERT_GE(paper_row, 0);
  // The plot area is 180 - 6 - 14 = 160 px high: 0.95 and 0.3 are 104 px apart.
  EXPECT_NEAR(paper_row - collision_row, 104, 3);
}
