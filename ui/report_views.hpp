// The GUI's own views (ui/panels.hpp) drawn one at a time into a render target and read back as
// images: what the headless report (ui/report.hpp) and the golden-image tests are made of.
// Nothing here draws on its own: each call lays out one full-size ImGui window and calls the
// same panel function the analysis tool calls.
//
// Deterministic for a given target, input and size: no mouse (the cursor is kept off screen),
// fixed dt, the target's built-in font. Images are CV_8UC3 BGR, `size` pixels, which must fit
// in the target's framebuffer.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "core/eval/clip_truth.hpp"
#include "ui/panels.hpp"
#include "ui/render_target.hpp"
#include "ui/session.hpp"
#include "ui/ui_state.hpp"

namespace aw::ui {

class ViewRenderer {
 public:
  explicit ViewRenderer(RenderTarget* target);
  ViewRenderer(const ViewRenderer&) = delete;
  ViewRenderer& operator=(const ViewRenderer&) = delete;

  // The viewport panel (toolbar with frame number and time, then the canvas) of `frame` with
  // the layers, view and side-by-side choice of `state`, in a window of `size`.
  cv::Mat Viewport(const UiState& state, const ShownFrame& frame, cv::Size size,
                   const std::vector<TruthObject>* truth = nullptr);

  // Only the canvas of the viewport, fitted: the frame (and layers) at `canvas_size`, no
  // toolbar. With state.side_by_side the canvas holds both linked views; Left/RightView crop
  // one of them (each `view_size`).
  cv::Mat Canvas(const UiState& state, const ShownFrame& frame, cv::Size canvas_size,
                 const std::vector<TruthObject>* truth = nullptr);
  // The two halves of a side-by-side canvas, each exactly `view_size` (the frame fitted).
  void SideBySide(const UiState& state, const ShownFrame& frame, cv::Size view_size, cv::Mat* left,
                  cv::Mat* right, const std::vector<TruthObject>* truth = nullptr);

  // The tracks panel's probability-against-frame plot (DrawProbabilityPlot) of `history` under
  // state.params' decision, with the cursor at state.current_frame.
  cv::Mat ProbabilityPlot(const UiState& state, const ClipHistory& history, cv::Size size);

  // The scrubber panel: transport, frame slider and the timeline strip of `history`.
  cv::Mat Scrubber(const UiState& state, const ClipHistory& history, cv::Size size);

  // Toolbar height of the viewport panel (canvas starts this many pixels below the top).
  static constexpr int kToolbarPx = 30;

 private:
  // One UI frame: a window at (0,0) of `size` with `padding`, `draw` inside; returns the
  // framebuffer's top-left `size` as BGR.
  template <class Draw>
  cv::Mat Render(cv::Size size, bool padding, const Draw& draw);

  RenderTarget* target_;
  TextureCache textures_;
  ViewportReadout readout_;
  bool warmed_ = false;
};

}  // namespace aw::ui
