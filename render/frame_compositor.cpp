#include "render/frame_compositor.h"

#include <epoxy/gl.h>

#include <stdexcept>
#include <string>

#include "render/render_scale.h"
#include "render/shaders.h"

namespace spreadlab::render {

FrameCompositor::~FrameCompositor() {
  release();
  if (copy_prog_) glDeleteProgram(copy_prog_);
  if (empty_vao_) glDeleteVertexArrays(1, &empty_vao_);
}

void FrameCompositor::release() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (colour_tex_) glDeleteTextures(1, &colour_tex_);
  if (depth_rb_) glDeleteRenderbuffers(1, &depth_rb_);
  fbo_ = colour_tex_ = depth_rb_ = 0;
  w_ = h_ = 0;
}

void FrameCompositor::allocate(int w, int h) {
  release();
  glGenFramebuffers(1, &fbo_);
  glGenTextures(1, &colour_tex_);
  glGenRenderbuffers(1, &depth_rb_);
  glBindTexture(GL_TEXTURE_2D, colour_tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  // The headless target's depth format: the sphere impostors write exact depth.
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour_tex_, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  const GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (st != GL_FRAMEBUFFER_COMPLETE) {
    release();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    throw std::runtime_error("scene framebuffer incomplete (status 0x" + std::to_string(st) + ")");
  }
  w_ = w;
  h_ = h;
}

void FrameCompositor::begin_scene(int width, int height, float scale) {
  width_ = width;
  height_ = height;
  const int w = scaled_pixels(width, scale), h = scaled_pixels(height, scale);
  if (w != w_ || h != h_) allocate(w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
}

void FrameCompositor::show_scene() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width_, height_);
  if (!copy_prog_) {
    copy_prog_ = link_program("upscale.vert.glsl", "upscale.frag.glsl");
    glGenVertexArrays(1, &empty_vao_);
    glUseProgram(copy_prog_);
    glUniform1i(glGetUniformLocation(copy_prog_, "u_scene"), 0);
  }
  // A textured quad, not glBlitFramebuffer(GL_LINEAR): on llvmpipe, 1280x720 from 512x288,
  // 1.7 ms against 12.5 ms. Nearest at 1:1 (the same pixels, half the cost of bilinear).
  const int filter = scaled() ? GL_LINEAR : GL_NEAREST;
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glUseProgram(copy_prog_);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, colour_tex_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
}

}  // namespace spreadlab::render
