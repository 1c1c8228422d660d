#include "ui/gl_common.hpp"

#include <GL/gl.h>
#include <backends/imgui_impl_opengl2.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <vector>

namespace aw::ui::gl {

void UploadTexture(const cv::Mat& image, Texture* tex, TextureFormat tex_format) {
  GLenum format = 0;
  GLint internal = 0;
  switch (image.type()) {
    case CV_8UC1:
      format = tex_format == TextureFormat::kAlpha ? GL_ALPHA : GL_LUMINANCE;
      internal = tex_format == TextureFormat::kAlpha ? GL_ALPHA : GL_LUMINANCE;
      break;
    case CV_8UC3:
      format = GL_BGR;
      internal = GL_RGB;
      break;
    case CV_8UC4:
      format = GL_RGBA;
      internal = GL_RGBA;
      break;
    default:
      throw std::invalid_argument("UploadTexture: expects CV_8UC1, CV_8UC3 or CV_8UC4");
  }
  if (image.empty()) throw std::invalid_argument("UploadTexture: empty image");
  GLuint id = tex->handle;
  const bool fresh = id == 0;
  if (fresh) {
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  } else {
    glBindTexture(GL_TEXTURE_2D, id);
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(image.step[0] / image.elemSize()));
  GLint current_internal = 0;
  if (!fresh)
    glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_INTERNAL_FORMAT, &current_internal);
  if (fresh || tex->width != image.cols || tex->height != image.rows ||
      current_internal != internal) {
    glTexImage2D(GL_TEXTURE_2D, 0, internal, image.cols, image.rows, 0, format, GL_UNSIGNED_BYTE,
                 image.data);
  } else {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.cols, image.rows, format, GL_UNSIGNED_BYTE,
                    image.data);
  }
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glBindTexture(GL_TEXTURE_2D, 0);
  tex->handle = id;
  tex->id = reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(id));
  tex->width = image.cols;
  tex->height = image.rows;
}

void ReleaseTexture(Texture* tex) {
  if (tex->handle != 0) {
    const GLuint id = tex->handle;
    glDeleteTextures(1, &id);
  }
  *tex = Texture{};
}

void EnableLargeMeshes() {
  ImGui::GetIO().BackendFlags |= ImGuiBackendFlags_RendererHasVtxOffset;
}

namespace {

// Lists that hold one run of a draw list's commands sharing one ImDrawCmd::VtxOffset, each
// rebased to its own first vertex: the GL2 backend draws every list from its first vertex.
class RebasedLists {
 public:
  // Replaces draw_data's lists that use vertex offsets by rebased copies (valid until the next
  // call); lists without offsets are drawn as they are.
  void Apply(ImDrawData* draw_data) {
    lists_used_ = 0;
    order_.clear();
    bool any = false;
    for (int n = 0; n < draw_data->CmdListsCount; ++n)
      any = any || HasOffsets(*draw_data->CmdLists[n]);
    if (!any) return;
    for (int n = 0; n < draw_data->CmdListsCount; ++n) {
      ImDrawList* list = draw_data->CmdLists[n];
      if (HasOffsets(*list))
        Split(*list);
      else
        order_.push_back(list);
    }
    draw_data->CmdLists = order_.data();
    draw_data->CmdListsCount = static_cast<int>(order_.size());
  }

 private:
  static bool HasOffsets(const ImDrawList& list) {
    for (const ImDrawCmd& c : list.CmdBuffer)
      if (c.VtxOffset != 0) return true;
    return false;
  }

  // The copies only carry buffers to the backend: they never draw, so need no shared data.
  ImDrawList* Fresh() {
    if (lists_used_ == lists_.size()) lists_.push_back(std::make_unique<ImDrawList>(nullptr));
    ImDrawList* l = lists_[lists_used_++].get();
    l->CmdBuffer.resize(0);
    l->IdxBuffer.resize(0);
    l->VtxBuffer.resize(0);
    return l;
  }

  void Split(const ImDrawList& list) {
    const int cmds = list.CmdBuffer.Size;
    for (int i = 0; i < cmds;) {
      const unsigned int vtx0 = list.CmdBuffer[i].VtxOffset;
      int j = i;
      while (j < cmds && list.CmdBuffer[j].VtxOffset == vtx0) ++j;
      const unsigned int vtx1 =
          j < cmds ? list.CmdBuffer[j].VtxOffset : static_cast<unsigned int>(list.VtxBuffer.Size);
      const unsigned int idx0 = list.CmdBuffer[i].IdxOffset;
      const unsigned int idx1 = list.CmdBuffer[j - 1].IdxOffset + list.CmdBuffer[j - 1].ElemCount;
      ImDrawList* out = Fresh();
      out->Flags = list.Flags;
      out->VtxBuffer.resize(static_cast<int>(vtx1 - vtx0));
      if (vtx1 > vtx0)
        std::memcpy(out->VtxBuffer.Data, list.VtxBuffer.Data + vtx0,
                    sizeof(ImDrawVert) * (vtx1 - vtx0));
      out->IdxBuffer.resize(static_cast<int>(idx1 - idx0));
      if (idx1 > idx0)
        std::memcpy(out->IdxBuffer.Data, list.IdxBuffer.Data + idx0,
                    sizeof(ImDrawIdx) * (idx1 - idx0));
      for (int k = i; k < j; ++k) {
        ImDrawCmd c = list.CmdBuffer[k];
        c.VtxOffset = 0;
        c.IdxOffset -= idx0;
        out->CmdBuffer.push_back(c);
      }
      order_.push_back(out);
      i = j;
    }
  }

  std::vector<std::unique_ptr<ImDrawList>> lists_;
  size_t lists_used_ = 0;
  std::vector<ImDrawList*> order_;
};

}  // namespace

void RenderImGui(cv::Size framebuffer) {
  ImGui::Render();
  glViewport(0, 0, framebuffer.width, framebuffer.height);
  glClearColor(0.09f, 0.10f, 0.11f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  static thread_local RebasedLists rebased;
  ImDrawData* draw_data = ImGui::GetDrawData();
  rebased.Apply(draw_data);
  ImGui_ImplOpenGL2_RenderDrawData(draw_data);
}

cv::Mat ReadPixels(cv::Size framebuffer) {
  cv::Mat bottom_up(framebuffer, CV_8UC4);
  glFinish();
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, framebuffer.width, framebuffer.height, GL_RGBA, GL_UNSIGNED_BYTE,
               bottom_up.data);
  cv::Mat top_down;
  cv::flip(bottom_up, top_down, 0);
  return top_down;
}

}  // namespace aw::ui::gl
