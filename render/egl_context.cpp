// Headless OpenGL through EGL, no display server: surfaceless Mesa or the EGL device route.
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <map>
#include <mutex>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/gl_context.h"

namespace spreadlab::render {
namespace {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%x", static_cast<unsigned>(e));
      return buf;
    }
  }
}

bool has_ext(const char* list, const char* ext) {
  if (!list) return false;
  const size_t n = std::strlen(ext);
  for (const char* p = list; (p = std::strstr(p, ext)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// EGL displays are shared per platform and device: one eglTerminate would end every context
// on it. Count the users and terminate with the last one.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_users;
void retain_display(EGLDisplay d) {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  ++g_display_users[d];
}
void release_display(EGLDisplay d) {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  auto it = g_display_users.find(d);
  if (it == g_display_users.end() || --it->second == 0) {
    if (it != g_display_users.end()) g_display_users.erase(it);
    eglTerminate(d);
  }
}
bool display_in_use(EGLDisplay d) {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  return g_display_users.count(d) > 0;
}

class EglContext final : public GlContext {
 public:
  EglContext(EGLDisplay d, EGLContext c, std::string route) : display_(d), context_(c), route_(std::move(route)) {
    retain_display(d);
  }
  ~EglContext() override {
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    release_display(display_);
  }
  void make_current() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw std::runtime_error("eglMakeCurrent failed: " + egl_error_name(eglGetError()));
  }
  void done_current() override { eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }
  std::string backend() const override { return route_; }
  void query() { query_gl_strings(); }

 private:
  EGLDisplay display_;
  EGLContext context_;
  std::string route_;
};

// Initialises the display, creates a core-profile context (4.5, then 3.3) and makes it current
// with no surface. Returns nullptr and appends to `log` on failure (the display is terminated).
std::unique_ptr<EglContext> try_display(EGLDisplay d, const std::string& route, std::string& log) {
  if (d == EGL_NO_DISPLAY) {
    log += "  " + route + ": no display (" + egl_error_name(eglGetError()) + ")\n";
    return nullptr;
  }
  EGLint major = 0, minor = 0;
  if (!eglInitialize(d, &major, &minor)) {
    log += "  " + route + ": eglInitialize failed (" + egl_error_name(eglGetError()) + ")\n";
    return nullptr;
  }
  const char* exts = eglQueryString(d, EGL_EXTENSIONS);
  if (!has_ext(exts, "EGL_KHR_surfaceless_context")) {
    log += "  " + route + ": no EGL_KHR_surfaceless_context\n";
    if (!display_in_use(d)) eglTerminate(d);
    return nullptr;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    log += "  " + route + ": eglBindAPI(EGL_OPENGL_API) failed (" + egl_error_name(eglGetError()) + ")\n";
    if (!display_in_use(d)) eglTerminate(d);
    return nullptr;
  }
  EGLConfig config = nullptr;
  EGLint n = 0;
  const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  if (!eglChooseConfig(d, cfg_attr, &config, 1, &n) || n < 1) {
    if (has_ext(exts, "EGL_KHR_no_config_context") || has_ext(exts, "EGL_MESA_configless_context")) {
      config = EGL_NO_CONFIG_KHR;
    } else {
      log += "  " + route + ": no EGL config for desktop OpenGL\n";
      if (!display_in_use(d)) eglTerminate(d);
      return nullptr;
    }
  }
  for (auto [maj, min] : {std::pair{4, 5}, std::pair{3, 3}}) {
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, maj, EGL_CONTEXT_MINOR_VERSION, min,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
    EGLContext c = eglCreateContext(d, config, EGL_NO_CONTEXT, ctx_attr);
    if (c == EGL_NO_CONTEXT) {
      log += "  " + route + ": eglCreateContext " + std::to_string(maj) + "." + std::to_string(min) +
             " core failed (" + egl_error_name(eglGetError()) + ")\n";
      continue;
    }
    if (!eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, c)) {
      log += "  " + route + ": eglMakeCurrent with no surface failed (" + egl_error_name(eglGetError()) + ")\n";
      eglDestroyContext(d, c);
      continue;
    }
    auto ctx = std::make_unique<EglContext>(d, c, route);
    ctx->query();
    return ctx;
  }
  if (!display_in_use(d)) eglTerminate(d);
  return nullptr;
}

std::unique_ptr<EglContext> try_surfaceless(std::string& log) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_ext(client, "EGL_MESA_platform_surfaceless")) {
    log += "  egl-surfaceless: no EGL_MESA_platform_surfaceless client extension\n";
    return nullptr;
  }
  // The ...EXT entry point: epoxy refuses the EGL 1.5 name before a context exists.
  EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  return try_display(d, "egl-surfaceless", log);
}

// hardware: true = only devices that are not Mesa's software device; false = any device.
std::unique_ptr<EglContext> try_devices(bool hardware_only, std::string& log) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_ext(client, "EGL_EXT_device_enumeration") || !has_ext(client, "EGL_EXT_platform_device")) {
    log += "  egl-device: no EGL_EXT_device_enumeration / EGL_EXT_platform_device\n";
    return nullptr;
  }
  EGLint n = 0;
  if (!eglQueryDevicesEXT(0, nullptr, &n) || n <= 0) {
    log += "  egl-device: no EGL devices\n";
    return nullptr;
  }
  std::vector<EGLDeviceEXT> devices(static_cast<size_t>(n));
  eglQueryDevicesEXT(n, devices.data(), &n);
  for (EGLint i = 0; i < n; ++i) {
    const char* dexts = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
    const bool software = has_ext(dexts, "EGL_MESA_device_software");
    if (hardware_only && software) continue;
    EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    auto ctx = try_display(d, "egl-device", log);
    if (ctx) return ctx;
  }
  if (hardware_only) log += "  egl-device: no hardware device gave a context\n";
  return nullptr;
}

}  // namespace

std::unique_ptr<GlContext> create_egl_context(const std::string& route) {
  std::string log;
  std::unique_ptr<EglContext> ctx;
  if (route == "egl") {
    ctx = try_devices(true, log);              // a GPU machine: the device route
    if (!ctx) ctx = try_surfaceless(log);      // Mesa (llvmpipe): surfaceless
    if (!ctx) ctx = try_devices(false, log);   // any device, software included
  } else if (route == "egl-surfaceless") {
    ctx = try_surfaceless(log);
  } else if (route == "egl-device") {
    ctx = try_devices(false, log);
  } else {
    throw std::runtime_error("unknown EGL route \"" + route + "\"");
  }
  if (!ctx)
    throw std::runtime_error("cannot create a headless OpenGL context through EGL (route \"" + route +
                             "\"); attempts:\n" + log +
                             "Headless rendering needs libEGL with Mesa (EGL_MESA_platform_surfaceless) "
                             "or a GPU driver with EGL_EXT_platform_device.");
  return ctx;
}

}  // namespace spreadlab::render
