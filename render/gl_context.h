// OpenGL contexts chosen by name (Polyscope-style): the same renderer draws into either.
//   "egl"             headless: the EGL device route on a hardware GPU if there is one, else
//                     surfaceless EGL on Mesa (llvmpipe), else any EGL device (software)
//   "egl-surfaceless" headless: EGL_PLATFORM_SURFACELESS_MESA only
//   "egl-device"      headless: EGL_EXT_device_enumeration + EGL_PLATFORM_DEVICE_EXT only
//   "glfw"            a GLFW window (needs a display); see window_context.h
// Headless contexts have no default framebuffer: draw into an FBO (headless.h does).
// Loader: libepoxy. Include <epoxy/gl.h> before any GLFW header, never <EGL/egl.h>.
#pragma once
#include <memory>
#include <string>

namespace spreadlab::render {

struct BackendOptions {
  int width = 1280, height = 720;   // window size (glfw); ignored by EGL
  std::string title = "spreadlab";
  bool visible = true;              // glfw: show the window
  bool vsync = false;               // glfw
  // glfw: give the window a depth + stencil buffer. Without one, llvmpipe draws 2-D layers
  // (a textured quad, the UI) into the window 4-5x faster; frame_compositor.h draws the scene
  // offscreen and needs none.
  bool depth_buffer = true;
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void make_current() = 0;
  virtual void done_current() = 0;
  // "egl-surfaceless", "egl-device", "glfw": the route actually taken.
  virtual std::string backend() const = 0;
  // GL_RENDERER / GL_VERSION of the context (queried when it was created).
  const std::string& gl_renderer() const { return renderer_; }
  const std::string& gl_version() const { return version_; }
  int gl_version_number() const { return version_number_; }  // e.g. 45

 protected:
  void query_gl_strings();  // call with the context current
  std::string renderer_, version_;
  int version_number_ = 0;
};

// Creates the named context and makes it current on the calling thread. Throws
// std::runtime_error with every attempt and its EGL/GLFW error when no context can be made.
std::unique_ptr<GlContext> initialize_backend(const std::string& name, const BackendOptions& opt = {});

// Tunes glibc malloc to keep freed memory (no trimming below 512 MB, no mmap below 32 MB).
// Called automatically when a context turns out to be software (llvmpipe/softpipe): their
// per-frame scene allocations otherwise page-fault back in every frame. Process-wide; once.
void keep_freed_memory_for_software_gl();

// The EGL routes, for initialize_backend and for tests.
std::unique_ptr<GlContext> create_egl_context(const std::string& route);  // "egl", "egl-surfaceless", "egl-device"

}  // namespace spreadlab::render
