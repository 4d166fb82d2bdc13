#include "legi/sensor/gl_context.h"

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <cstdio>

#include "legi/common/error.h"

namespace legi::sensor {
namespace {

std::string GlString(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "(unknown)";
}

const char* GlErrorName(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case 0x0506: return "GL_INVALID_FRAMEBUFFER_OPERATION";
  }
  return "unknown GL error";
}

}  // namespace

OsMesaContext::OsMesaContext(int width_px, int height_px)
    : buffer_(static_cast<size_t>(width_px) * height_px * 4), width_px_(width_px),
      height_px_(height_px) {
  // rgba colour, 24-bit depth, 8-bit stencil, no accumulation buffer, no sharing
  context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!context_) throw RunError("OSMesa: cannot create a GL context (OSMesaCreateContextExt)");
  if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_px_, height_px_)) {
    OSMesaDestroyContext(context_);
    throw RunError("OSMesa: cannot make the GL context current (OSMesaMakeCurrent)");
  }
  info_ = {GlString(GL_VENDOR), GlString(GL_RENDERER), GlString(GL_VERSION)};
}

OsMesaContext::~OsMesaContext() {
  // the caller has freed MuJoCo's context and scene with this context current
  if (OSMesaGetCurrentContext() == context_) {
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
  }
  OSMesaDestroyContext(context_);
}

void OsMesaContext::MakeCurrent() {
  if (OSMesaGetCurrentContext() == context_) return;
  if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_px_, height_px_)) {
    throw RunError("OSMesa: cannot make the GL context current (OSMesaMakeCurrent)");
  }
}

void CheckGlErrors(const std::string& where) {
  std::string errors;
  // bounded: a lost context can report errors forever
  for (int i = 0; i < 16; ++i) {
    GLenum e = glGetError();
    if (e == GL_NO_ERROR) break;
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04x", e);
    errors += (errors.empty() ? "" : ", ") + std::string(GlErrorName(e)) + " (" + code + ")";
  }
  if (!errors.empty()) throw RunError("OpenGL error after " + where + ": " + errors);
}

}  // namespace legi::sensor
