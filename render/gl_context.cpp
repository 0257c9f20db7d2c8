#include "render/gl_context.h"

#include <epoxy/gl.h>

#include <malloc.h>

#include <stdexcept>

#if SPREADLAB_HAVE_GLFW
#include "render/window_context.h"
#endif

namespace spreadlab::render {

void GlContext::query_gl_strings() {
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  renderer_ = str(GL_RENDERER);
  version_ = str(GL_VERSION);
  version_number_ = epoxy_gl_version();
  if (renderer_.find("llvmpipe") != std::string::npos || renderer_.find("softpipe") != std::string::npos)
    keep_freed_memory_for_software_gl();
}

void keep_freed_memory_for_software_gl() {
  // llvmpipe allocates and frees its binned scene (tens of MB for 50k spheres) every frame;
  // glibc returns that memory to the kernel each time, and faulting it back in cost about 40 %
  // of a frame (measured: 3,700 page faults and ~93 -> ~52 ms CPU per 50k-sphere frame).
  // Keep freed memory in the process instead (process-wide; memory is still reused).
  static bool done = false;
  if (done) return;
  done = true;
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
}

std::unique_ptr<GlContext> initialize_backend(const std::string& name, const BackendOptions& opt) {
  if (name == "egl" || name == "egl-surfaceless" || name == "egl-device") return create_egl_context(name);
  if (name == "glfw") {
#if SPREADLAB_HAVE_GLFW
    return std::make_unique<WindowContext>(opt);
#else
    (void)opt;
    throw std::runtime_error("render backend \"glfw\": spreadlab was built without GLFW (libglfw3-dev)");
#endif
  }
  throw std::runtime_error("unknown render backend \"" + name +
                           "\" (expected egl, egl-surfaceless, egl-device or glfw)");
}

}  // namespace spreadlab::render
