// GLSL sources embedded at build time from shaders/*.glsl (render/embed_shaders.cmake), and a
// small helper to compile and link them.
#pragma once
#include <string_view>

namespace spreadlab::render {

// The source of shaders/<name> (e.g. "sphere.vert.glsl"); throws std::runtime_error if absent.
const char* shader_source(std::string_view name);

// Compiles and links a program from two embedded shaders; throws with the GL info log.
// Needs a current context. Returns the GL program name.
unsigned link_program(std::string_view vert_name, std::string_view frag_name);

}  // namespace spreadlab::render
