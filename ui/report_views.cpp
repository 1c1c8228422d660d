#include "ui/report_views.hpp"

#include <cfloat>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace aw::ui {

ViewRenderer::ViewRenderer(RenderTarget* target) : target_(target), textures_(target) {}

template <class Draw>
cv::Mat ViewRenderer::Render(cv::Size size, bool padding, const Draw& draw) {
  const cv::Size fb = target_->size();
  if (size.width <= 0 || size.height <= 0 || size.width > fb.width || size.height > fb.height)
    throw std::invalid_argument("ViewRenderer: view " + std::to_string(size.width) + "x" +
                                std::to_string(size.height) + " does not fit the " +
                                std::to_string(fb.width) + "x" + std::to_string(fb.height) +
                                " framebuffer");
  // The first frame of a new ImGui context settles window state; draw it twice.
  for (int pass = warmed_ ? 1 : 0; pass < 2; ++pass) {
    ImGui::GetIO().MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
    target_->BeginFrame(1.0 / 60);
    ImGui::GetIO().MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(
        ImVec2(static_cast<float>(size.width), static_cast<float>(size.height)));
    if (!padding) ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    constexpr ImGuiWindowFlags kFlags =
        ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
        ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoBringToFrontOnFocus;
    if (ImGui::Begin("##report-view", nullptr, kFlags)) draw();
    ImGui::End();
    if (!padding) ImGui::PopStyleVar();
    target_->EndFrame();
  }
  warmed_ = true;
  const cv::Mat rgba = target_->ReadPixels();
  cv::Mat bgr;
  cv::cvtColor(rgba(cv::Rect(0, 0, size.width, size.height)), bgr, cv::COLOR_RGBA2BGR);
  return bgr;
}

namespace {

ViewInput InputFor(const UiState& state, const ShownFrame* frame, const ClipHistory* history,
                   const std::vector<TruthObject>* truth) {
  ViewInput in;
  in.state = &state;
  in.frame = frame;
  in.history = history;
  in.summaries = history != nullptr ? &history->frames : nullptr;
  in.truth = truth;
  return in;
}

}  // namespace

cv::Mat ViewRenderer::Viewport(const UiState& state, const ShownFrame& frame, cv::Size size,
                               const std::vector<TruthObject>* truth) {
  const ViewInput in = InputFor(state, &frame, nullptr, truth);
  CommandQueue cmds;
  return Render(size, false, [&] { DrawViewport(in, &textures_, &cmds, &readout_); });
}

cv::Mat ViewRenderer::Canvas(const UiState& state, const ShownFrame& frame, cv::Size canvas_size,
                             const std::vector<TruthObject>* truth) {
  const cv::Mat all =
      Viewport(state, frame, cv::Size(canvas_size.width, canvas_size.height + kToolbarPx), truth);
  return all(cv::Rect(0, kToolbarPx, canvas_size.width, canvas_size.height)).clone();
}

void ViewRenderer::SideBySide(const UiState& state, const ShownFrame& frame, cv::Size view_size,
                              cv::Mat* left, cv::Mat* right,
                              const std::vector<TruthObject>* truth) {
  constexpr int kGap = 4;  // the viewport's gap between linked views
  UiState s = state;
  s.side_by_side = true;
  const cv::Mat both =
      Canvas(s, frame, cv::Size(2 * view_size.width + kGap, view_size.height), truth);
  *left = both(cv::Rect(0, 0, view_size.width, view_size.height)).clone();
  *right = both(cv::Rect(view_size.width + kGap, 0, view_size.width, view_size.height)).clone();
}

cv::Mat ViewRenderer::ProbabilityPlot(const UiState& state, const ClipHistory& history,
                                      cv::Size size) {
  const ViewInput in = InputFor(state, nullptr, &history, nullptr);
  CommandQueue cmds;
  return Render(size, false, [&] {
    DrawProbabilityPlot(in, ImVec2(static_cast<float>(size.width), static_cast<float>(size.height)),
                        &cmds);
  });
}

cv::Mat ViewRenderer::Scrubber(const UiState& state, const ClipHistory& history, cv::Size size) {
  const ViewInput in = InputFor(state, nullptr, &history, nullptr);
  CommandQueue cmds;
  return Render(size, true, [&] { DrawScrubber(in, &cmds); });
}

}  // namespace aw::ui
