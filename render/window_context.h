// A GLFW window as a GlContext (the "glfw" backend), for the live view. Needs a display (X11
// or Xvfb). Core profile 4.5, falling back to 3.3. Include order: <epoxy/gl.h> before GLFW.
#pragma once
#include "render/gl_context.h"

struct GLFWwindow;

namespace spreadlab::render {

class WindowContext final : public GlContext {
 public:
  explicit WindowContext(const BackendOptions& opt);  // throws std::runtime_error with GLFW's message
  ~WindowContext() override;
  void make_current() override;
  void done_current() override;
  std::string backend() const override { return "glfw"; }

  GLFWwindow* window() const { return window_; }
  bool should_close() const;
  void swap_buffers();
  void poll_events();
  void framebuffer_size(int& w, int& h) const;

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace spreadlab::render
