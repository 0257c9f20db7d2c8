#include "render/gl_context.h"

#include <epoxy/gl.h>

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
