#include "ui/osmesa_target.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <backends/imgui_impl_opengl2.h>

#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "ui/gl_common.hpp"
#include "ui/style.hpp"

namespace aw::ui {

struct OsmesaTarget::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;
  ImGuiContext* imgui = nullptr;
  bool backend = false;
};

OsmesaTarget::OsmesaTarget(cv::Size size) : impl_(std::make_unique<Impl>()), size_(size) {
  if (size.width <= 0 || size.height <= 0 || size.width > 8192 || size.height > 8192)
    throw Error(ExitCode::kNoDisplay, "OSMesa: bad framebuffer size " + std::to_string(size.width) +
                                          "x" + std::to_string(size.height));
  // A compatibility-profile context: the opengl2 ImGui backend needs the fixed pipeline.
  impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
  if (impl_->ctx == nullptr)
    throw Error(ExitCode::kNoDisplay, "OSMesa: could not create an offscreen GL context");
  impl_->buffer.resize(static_cast<size_t>(size.width) * static_cast<size_t>(size.height) * 4);
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, size.width,
                         size.height)) {
    OSMesaDestroyContext(impl_->ctx);
    impl_->ctx = nullptr;
    throw Error(ExitCode::kNoDisplay, "OSMesa: could not make the offscreen GL context current");
  }
  impl_->imgui = ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // deterministic: no saved layout
  io.LogFilename = nullptr;
  io.DisplaySize = ImVec2(static_cast<float>(size.width), static_cast<float>(size.height));
  MapKeysLikeGlfw(&io);
  ApplyStyle();
  impl_->backend = ImGui_ImplOpenGL2_Init();
  if (!impl_->backend) {
    ImGui::DestroyContext(impl_->imgui);
    OSMesaDestroyContext(impl_->ctx);
    impl_->ctx = nullptr;
    throw Error(ExitCode::kNoDisplay, "OSMesa: the ImGui opengl2 backend failed to start");
  }
  gl::EnableLargeMeshes();
}

OsmesaTarget::~OsmesaTarget() {
  if (impl_->backend) ImGui_ImplOpenGL2_Shutdown();
  if (impl_->imgui != nullptr) ImGui::DestroyContext(impl_->imgui);
  if (impl_->ctx != nullptr) OSMesaDestroyContext(impl_->ctx);
}

void OsmesaTarget::UploadTexture(const cv::Mat& image, Texture* tex, TextureFormat format) {
  gl::UploadTexture(image, tex, format);
}

void OsmesaTarget::ReleaseTexture(Texture* tex) {
  gl::ReleaseTexture(tex);
}

bool OsmesaTarget::BeginFrame(double dt_s) {
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(size_.width), static_cast<float>(size_.height));
  io.DisplayFramebufferScale = ImVec2(1, 1);
  io.DeltaTime = dt_s > 0 ? static_cast<float>(dt_s) : 1.0f / 60.0f;
  ImGui_ImplOpenGL2_NewFrame();
  ImGui::NewFrame();
  return true;
}

void OsmesaTarget::EndFrame() {
  gl::RenderImGui(size_);
}

void OsmesaTarget::Present() {
  glFinish();
}

cv::Mat OsmesaTarget::ReadPixels() {
  return gl::ReadPixels(size_);
}

std::vector<std::string> OsmesaTarget::TakeDroppedPaths() {
  std::vector<std::string> out;
  out.swap(dropped_);
  return out;
}

void OsmesaTarget::Drop(std::vector<std::string> paths) {
  dropped_.insert(dropped_.end(), paths.begin(), paths.end());
}

}  // namespace aw::ui
