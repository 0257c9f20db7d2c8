#include <epoxy/gl.h>
// GLFW after epoxy.
#include <GLFW/glfw3.h>

#include <stdexcept>
#include <string>

#include "render/window_context.h"

namespace spreadlab::render {
namespace {
std::string g_last_error;
void on_error(int code, const char* msg) { g_last_error = std::string(msg) + " (GLFW error " + std::to_string(code) + ")"; }
int g_windows = 0;
}  // namespace

WindowContext::WindowContext(const BackendOptions& opt) {
  glfwSetErrorCallback(on_error);
  if (g_windows == 0 && !glfwInit())
    throw std::runtime_error("cannot start GLFW: " + g_last_error +
                             " (the window needs a display; headless rendering uses the egl backend)");
  for (auto [maj, min] : {std::pair{4, 5}, std::pair{3, 3}}) {
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, maj);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, min);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, opt.visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_DEPTH_BITS, opt.depth_buffer ? 24 : 0);
    glfwWindowHint(GLFW_STENCIL_BITS, opt.depth_buffer ? 8 : 0);
    window_ = glfwCreateWindow(opt.width, opt.height, opt.title.c_str(), nullptr, nullptr);
    if (window_) break;
  }
  if (!window_) {
    if (g_windows == 0) glfwTerminate();
    throw std::runtime_error("cannot open a GLFW window with OpenGL 3.3+ core: " + g_last_error);
  }
  ++g_windows;
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(opt.vsync ? 1 : 0);
  query_gl_strings();
}

WindowContext::~WindowContext() {
  glfwDestroyWindow(window_);
  if (--g_windows == 0) glfwTerminate();
}

void WindowContext::make_current() { glfwMakeContextCurrent(window_); }
void WindowContext::done_current() { glfwMakeContextCurrent(nullptr); }
bool WindowContext::should_close() const { return glfwWindowShouldClose(window_); }
void WindowContext::swap_buffers() { glfwSwapBuffers(window_); }
void WindowContext::poll_events() { glfwPollEvents(); }
void WindowContext::framebuffer_size(int& w, int& h) const { glfwGetFramebufferSize(window_, &w, &h); }

}  // namespace spreadlab::render
