// The window render target: a GLFW window with a GL compatibility context (libGL) and ImGui's
// glfw + opengl2 backends. Only `aerowatch-gui` links it.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ui/render_target.hpp"

namespace aw::ui {

class GlfwTarget : public RenderTarget {
 public:
  // Opens a window of `size` (screen coordinates) titled `title`. `ini_path` is where ImGui keeps
  // its window layout ("" = none). Throws aw::Error(ExitCode::kNoDisplay) with one line when
  // there is no display or no GL context.
  GlfwTarget(cv::Size size, const std::string& title, const std::string& ini_path);
  ~GlfwTarget() override;
  GlfwTarget(const GlfwTarget&) = delete;
  GlfwTarget& operator=(const GlfwTarget&) = delete;

  cv::Size size() const override;
  void UploadTexture(const cv::Mat& image, Texture* tex, TextureFormat format) override;
  void ReleaseTexture(Texture* tex) override;
  bool BeginFrame(double dt_s) override;
  void EndFrame() override;
  cv::Mat ReadPixels() override;
  void Present() override;

  // Paths dropped onto the window since the last call.
  std::vector<std::string> TakeDroppedPaths() override;
  // Seconds since the window opened (monotonic).
  double Time() const;
  // Blocks up to `timeout_s` for an input event (idle while paused and nothing changes).
  void WaitEvents(double timeout_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aw::ui
