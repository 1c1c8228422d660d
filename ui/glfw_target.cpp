#include "ui/glfw_target.hpp"

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl2.h>

#include <cstdio>
#include <string>

#include "core/common/error.hpp"
#include "ui/gl_common.hpp"
#include "ui/style.hpp"

namespace aw::ui {
namespace {

std::string g_glfw_error;
std::vector<std::string>* g_dropped = nullptr;

void OnGlfwError(int /*code*/, const char* description) {
  g_glfw_error = description != nullptr ? description : "unknown GLFW error";
}

void OnDrop(GLFWwindow* /*window*/, int count, const char** paths) {
  if (g_dropped == nullptr) return;
  for (int i = 0; i < count; ++i) g_dropped->emplace_back(paths[i]);
}

}  // namespace

struct GlfwTarget::Impl {
  GLFWwindow* window = nullptr;
  ImGuiContext* imgui = nullptr;
  std::string ini_path;
  std::vector<std::string> dropped;
  bool glfw_backend = false;
  bool gl_backend = false;
};

GlfwTarget::GlfwTarget(cv::Size size, const std::string& title, const std::string& ini_path)
    : impl_(std::make_unique<Impl>()) {
  glfwSetErrorCallback(OnGlfwError);
  if (!glfwInit())
    throw Error(ExitCode::kNoDisplay,
                "no display for the window (" + g_glfw_error +
                    "); set DISPLAY, or run under xvfb-run, or use `aerowatch report` headless");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
  impl_->window = glfwCreateWindow(size.width, size.height, title.c_str(), nullptr, nullptr);
  if (impl_->window == nullptr) {
    const std::string why = g_glfw_error;
    glfwTerminate();
    throw Error(ExitCode::kNoDisplay, "could not open a GL window (" + why + ")");
  }
  glfwMakeContextCurrent(impl_->window);
  glfwSwapInterval(1);
  g_dropped = &impl_->dropped;
  glfwSetDropCallback(impl_->window, OnDrop);

  impl_->imgui = ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  impl_->ini_path = ini_path;
  io.IniFilename = impl_->ini_path.empty() ? nullptr : impl_->ini_path.c_str();
  ApplyStyle();
  impl_->glfw_backend = ImGui_ImplGlfw_InitForOpenGL(impl_->window, true);
  impl_->gl_backend = ImGui_ImplOpenGL2_Init();
  if (!impl_->glfw_backend || !impl_->gl_backend)
    throw Error(ExitCode::kNoDisplay, "the ImGui GLFW/OpenGL2 backends failed to start");
  gl::EnableLargeMeshes();
}

GlfwTarget::~GlfwTarget() {
  if (impl_->gl_backend) ImGui_ImplOpenGL2_Shutdown();
  if (impl_->glfw_backend) ImGui_ImplGlfw_Shutdown();
  if (impl_->imgui != nullptr) ImGui::DestroyContext(impl_->imgui);
  g_dropped = nullptr;
  if (impl_->window != nullptr) glfwDestroyWindow(impl_->window);
  glfwTerminate();
}

cv::Size GlfwTarget::size() const {
  int w = 0;
  int h = 0;
  glfwGetFramebufferSize(impl_->window, &w, &h);
  return {w, h};
}

void GlfwTarget::UploadTexture(const cv::Mat& image, Texture* tex, TextureFormat format) {
  gl::UploadTexture(image, tex, format);
}

void GlfwTarget::ReleaseTexture(Texture* tex) {
  gl::ReleaseTexture(tex);
}

bool GlfwTarget::BeginFrame(double dt_s) {
  glfwPollEvents();
  if (glfwWindowShouldClose(impl_->window)) return false;
  ImGui_ImplOpenGL2_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  (void)dt_s;  // the GLFW backend measures real time
  ImGui::NewFrame();
  return true;
}

void GlfwTarget::EndFrame() {
  gl::RenderImGui(size());
}

cv::Mat GlfwTarget::ReadPixels() {
  glReadBuffer(GL_BACK);
  return gl::ReadPixels(size());
}

void GlfwTarget::Present() {
  glfwSwapBuffers(impl_->window);
}

std::vector<std::string> GlfwTarget::TakeDroppedPaths() {
  std::vector<std::string> out;
  out.swap(impl_->dropped);
  return out;
}

double GlfwTarget::Time() const {
  return glfwGetTime();
}

void GlfwTarget::WaitEvents(double timeout_s) {
  glfwWaitEventsTimeout(timeout_s);
}

}  // namespace aw::ui
