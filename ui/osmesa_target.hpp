// The headless render target: an offscreen RGBA buffer rendered by OSMesa (llvmpipe, no display,
// no GPU). Links libOSMesa; never link it into a binary that links libGL.
//
// Deterministic pixels for golden images: built-in font, no imgui.ini, fixed size, fixed dt.
// Input for scripted tests goes straight into ImGui::GetIO() before BeginFrame (KeysDown uses
// GLFW key codes, as in the window, see ui/key_bindings.hpp).
#pragma once

#include <memory>

#include "ui/render_target.hpp"

namespace aw::ui {

class OsmesaTarget : public RenderTarget {
 public:
  // Makes the GL context and the ImGui context. Throws aw::Error(ExitCode::kNoDisplay) when
  // OSMesa cannot make a context.
  explicit OsmesaTarget(cv::Size size);
  ~OsmesaTarget() override;
  OsmesaTarget(const OsmesaTarget&) = delete;
  OsmesaTarget& operator=(const OsmesaTarget&) = delete;

  cv::Size size() const override { return size_; }
  void UploadTexture(const cv::Mat& image, Texture* tex, TextureFormat format) override;
  void ReleaseTexture(Texture* tex) override;
  bool BeginFrame(double dt_s) override;
  void EndFrame() override;
  cv::Mat ReadPixels() override;
  // Offscreen there is nothing to show: finishes the rendering (glFinish), as a swap would.
  void Present() override;
  std::vector<std::string> TakeDroppedPaths() override;
  // Scripted input: paths "dropped onto the window", handed out by the next TakeDroppedPaths().
  void Drop(std::vector<std::string> paths);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  cv::Size size_;
  std::vector<std::string> dropped_;
};

}  // namespace aw::ui
