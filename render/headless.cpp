#include "render/headless.h"

#include <epoxy/gl.h>

#include <cstring>
#include <stdexcept>

#include "render/image_io.h"

namespace spreadlab::render {

HeadlessRenderer::HeadlessRenderer(int width, int height, const std::string& backend, int samples)
    : width_(width), height_(height), samples_(samples) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("HeadlessRenderer: width and height must be positive");
  if (backend.rfind("egl", 0) != 0)
    throw std::invalid_argument("HeadlessRenderer: backend \"" + backend + "\" is not headless (use egl)");
  ctx_ = initialize_backend(backend);
  create_targets();
  renderer_ = std::make_unique<Renderer>();
}

HeadlessRenderer::~HeadlessRenderer() {
  ctx_->make_current();
  renderer_.reset();
  destroy_targets();
}

void HeadlessRenderer::create_targets() {
  auto make = [&](unsigned& fbo, unsigned& colour, unsigned& depth, int samples) {
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &colour);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, colour);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width_, height_);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT32F, width_, height_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("headless framebuffer incomplete (status 0x" + std::to_string(st) + ")");
  };
  make(fbo_, colour_rb_, depth_rb_, 0);
  if (samples_ > 0) make(ms_fbo_, ms_colour_rb_, ms_depth_rb_, samples_);
  glBindFramebuffer(GL_FRAMEBUFFER, samples_ > 0 ? ms_fbo_ : fbo_);
}

void HeadlessRenderer::destroy_targets() {
  for (unsigned* f : {&fbo_, &ms_fbo_})
    if (*f) glDeleteFramebuffers(1, f), *f = 0;
  for (unsigned* r : {&colour_rb_, &depth_rb_, &ms_colour_rb_, &ms_depth_rb_})
    if (*r) glDeleteRenderbuffers(1, r), *r = 0;
}

void HeadlessRenderer::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  if (width <= 0 || height <= 0) throw std::invalid_argument("HeadlessRenderer::resize: bad size");
  ctx_->make_current();
  destroy_targets();
  width_ = width;
  height_ = height;
  create_targets();
}

void HeadlessRenderer::draw(const SceneView& view, const Camera& camera, const RenderOptions& opt) {
  ctx_->make_current();  // several renderers may live on one thread
  glBindFramebuffer(GL_FRAMEBUFFER, samples_ > 0 ? ms_fbo_ : fbo_);
  renderer_->draw(view, camera, opt, width_, height_);
  if (samples_ > 0) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
}

void HeadlessRenderer::finish() {
  ctx_->make_current();
  glFinish();
}

void HeadlessRenderer::read_rgba_gl(std::vector<uint8_t>& out) {
  ctx_->make_current();
  out.resize(size_t(width_) * size_t(height_) * 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, out.data());
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("glReadPixels failed (GL error " + std::to_string(err) + ")");
}

void HeadlessRenderer::read_rgba(std::vector<uint8_t>& out) {
  read_rgba_gl(out);
  flip_rows(out.data(), width_, height_);
}

void HeadlessRenderer::save_png(const std::string& path) {
  read_rgba(scratch_);
  write_png(path, width_, height_, scratch_.data());
}

}  // namespace spreadlab::render
