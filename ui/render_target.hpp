// A place the views draw into: the GLFW window (ui/glfw_target.hpp) or an offscreen OSMesa
// buffer (ui/osmesa_target.hpp). Both own the ImGui context and its opengl2 backend; the views
// (aerowatch_ui) only call ImGui and this interface, never gl*.
//
// Frame protocol:  BeginFrame(dt) -> ImGui calls -> EndFrame() -> [ReadPixels()] -> Present().
#pragma once

#include <imgui.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aw::ui {

// A GPU texture owned by a render target. Plain value; release it through the same target.
struct Texture {
  ImTextureID id = nullptr;  // what ImGui::Image / ImDrawList::AddImage take
  unsigned handle = 0;       // the target's own name for it (0 = none)
  int width = 0;             // texels
  int height = 0;
};

enum class TextureFormat { kAuto, kAlpha };

class RenderTarget {
 public:
  virtual ~RenderTarget() = default;

  // Framebuffer size in pixels (= ImGui display size; the framebuffer scale is 1).
  virtual cv::Size size() const = 0;

  // Creates *tex or updates it in place with `image`: CV_8UC1 (gray, or with kAlpha a coverage
  // mask: white with alpha = the value, so a tint colour paints only where the mask is set),
  // CV_8UC3 (BGR, OpenCV's order) or CV_8UC4 (RGBA). Any row stride. Magnification is
  // nearest-neighbour, so zoomed-in pixels stay pixels. Throws std::invalid_argument for other
  // types or an empty image.
  virtual void UploadTexture(const cv::Mat& image, Texture* tex,
                             TextureFormat format = TextureFormat::kAuto) = 0;
  virtual void ReleaseTexture(Texture* tex) = 0;

  // Polls input (window) and starts an ImGui frame of `dt_s` seconds. False when the window was
  // asked to close (then no frame was started).
  virtual bool BeginFrame(double dt_s) = 0;
  // Ends the ImGui frame and renders it into the framebuffer.
  virtual void EndFrame() = 0;
  // The framebuffer as rendered by the last EndFrame(): CV_8UC4 RGBA, top row first.
  virtual cv::Mat ReadPixels() = 0;
  // Shows the frame (swap buffers); offscreen it only finishes rendering.
  virtual void Present() = 0;
  // Paths dropped onto the window since the last call (the window's drop callback; a headless
  // target returns what a script handed it). App::RunFrame turns each into cmd::OpenFile.
  virtual std::vector<std::string> TakeDroppedPaths() { return {}; }
};

}  // namespace aw::ui
