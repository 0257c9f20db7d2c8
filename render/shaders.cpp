#include "render/shaders.h"

#include <epoxy/gl.h>

#include <cstddef>
#include <stdexcept>
#include <string>

namespace spreadlab::render {
namespace detail {
struct EmbeddedShader { const char* name; const char* source; };
extern const EmbeddedShader embedded_shaders[];
extern const std::size_t embedded_shader_count;
}  // namespace detail

const char* shader_source(std::string_view name) {
  for (std::size_t i = 0; i < detail::embedded_shader_count; ++i)
    if (name == detail::embedded_shaders[i].name) return detail::embedded_shaders[i].source;
  throw std::runtime_error("no embedded shader \"" + std::string(name) + "\" (shaders/*.glsl)");
}

namespace {
GLuint compile(GLenum type, std::string_view name) {
  const char* src = shader_source(name);
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint n = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &n);
    std::string log(static_cast<size_t>(n > 0 ? n : 1), '\0');
    glGetShaderInfoLog(s, n, nullptr, log.data());
    glDeleteShader(s);
    throw std::runtime_error("cannot compile shader " + std::string(name) + ": " + log);
  }
  return s;
}
}  // namespace

unsigned link_program(std::string_view vert_name, std::string_view frag_name) {
  GLuint vs = compile(GL_VERTEX_SHADER, vert_name);
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, frag_name);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint n = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &n);
    std::string log(static_cast<size_t>(n > 0 ? n : 1), '\0');
    glGetProgramInfoLog(p, n, nullptr, log.data());
    glDeleteProgram(p);
    throw std::runtime_error("cannot link " + std::string(vert_name) + " + " + std::string(frag_name) + ": " + log);
  }
  return p;
}

}  // namespace spreadlab::render
