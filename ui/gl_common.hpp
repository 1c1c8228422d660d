// GL code shared by the two render targets (compiled into each target library separately, so it
// binds to libOSMesa in one and libGL in the other). Requires a current GL context.
#pragma once

#include "ui/render_target.hpp"

namespace aw::ui::gl {

void UploadTexture(const cv::Mat& image, Texture* tex, TextureFormat format);
void ReleaseTexture(Texture* tex);
// Lets ImGui build draw lists of more than 65536 vertices (ImGuiBackendFlags_RendererHasVtxOffset;
// RenderImGui draws them): call once after the renderer backend's Init.
void EnableLargeMeshes();
// Clears to the UI background and renders ImGui's draw data for the current frame.
void RenderImGui(cv::Size framebuffer);
// The current framebuffer's colour (back buffer) as RGBA, top row first.
cv::Mat ReadPixels(cv::Size framebuffer);

}  // namespace aw::ui::gl
