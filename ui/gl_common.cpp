#include "ui/gl_common.hpp"

#include <GL/gl.h>
#include <backends/imgui_impl_opengl2.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <stdexcept>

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

void RenderImGui(cv::Size framebuffer) {
  ImGui::Render();
  glViewport(0, 0, framebuffer.width, framebuffer.height);
  glClearColor(0.09f, 0.10f, 0.11f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL2_RenderDrawData(ImGui::GetDrawData());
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
