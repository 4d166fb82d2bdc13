#include "legi/sensor/gl_context.h"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdio>
#include <type_traits>

#include "legi/common/error.h"

namespace legi::sensor {
namespace {

// OSMesa's entry points, from the library loaded when the first context is made: a command that
// renders nothing (perceive --cloud, status, merge) does not load it, nor the LLVM it links,
// whose dynamic linking cost every start of the program about 13 ms. MuJoCo's GL loader finds
// the library among the loaded ones (mjr_makeContext).
struct OsMesaApi {
  decltype(&::OSMesaCreateContextExt) CreateContextExt;
  decltype(&::OSMesaMakeCurrent) MakeCurrent;
  decltype(&::OSMesaGetCurrentContext) GetCurrentContext;
  decltype(&::OSMesaDestroyContext) DestroyContext;
  decltype(&::glGetString) GetString;
  decltype(&::glGetError) GetError;
};

const OsMesaApi& OsMesa() {
  static const OsMesaApi api = [] {
    // as if linked: the library's symbols global, all bound now
    void* lib = dlopen(LEGI_OSMESA_SONAME, RTLD_NOW | RTLD_GLOBAL);
    if (!lib) {
      const char* why = dlerror();
      throw RunError(std::string("OSMesa: cannot load " LEGI_OSMESA_SONAME ": ") +
                     (why ? why : "unknown error"));
    }
    auto bind = [lib](const char* name, auto* f) {
      void* symbol = dlsym(lib, name);
      if (!symbol) throw RunError(std::string("OSMesa: " LEGI_OSMESA_SONAME " has no ") + name);
      *f = reinterpret_cast<std::remove_pointer_t<decltype(f)>>(symbol);
    };
    OsMesaApi a;
    bind("OSMesaCreateContextExt", &a.CreateContextExt);
    bind("OSMesaMakeCurrent", &a.MakeCurrent);
    bind("OSMesaGetCurrentContext", &a.GetCurrentContext);
    bind("OSMesaDestroyContext", &a.DestroyContext);
    bind("glGetString", &a.GetString);
    bind("glGetError", &a.GetError);
    return a;
  }();
  return api;
}

std::string GlString(GLenum name) {
  const GLubyte* s = OsMesa().GetString(name);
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
  const OsMesaApi& api = OsMesa();
  context_ = api.CreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!context_) throw RunError("OSMesa: cannot create a GL context (OSMesaCreateContextExt)");
  if (!api.MakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_px_, height_px_)) {
    api.DestroyContext(context_);
    throw RunError("OSMesa: cannot make the GL context current (OSMesaMakeCurrent)");
  }
  info_ = {GlString(GL_VENDOR), GlString(GL_RENDERER), GlString(GL_VERSION)};
}

OsMesaContext::~OsMesaContext() {
  // the caller has freed MuJoCo's context and scene with this context current
  const OsMesaApi& api = OsMesa();
  if (api.GetCurrentContext() == context_) {
    api.MakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
  }
  api.DestroyContext(context_);
}

void OsMesaContext::MakeCurrent() {
  const OsMesaApi& api = OsMesa();
  if (api.GetCurrentContext() == context_) return;
  if (!api.MakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_px_, height_px_)) {
    throw RunError("OSMesa: cannot make the GL context current (OSMesaMakeCurrent)");
  }
}

void CheckGlErrors(const std::string& where) {
  std::string errors;
  // bounded: a lost context can report errors forever
  for (int i = 0; i < 16; ++i) {
    GLenum e = OsMesa().GetError();
    if (e == GL_NO_ERROR) break;
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04x", e);
    errors += (errors.empty() ? "" : ", ") + std::string(GlErrorName(e)) + " (" + code + ")";
  }
  if (!errors.empty()) throw RunError("OpenGL error after " + where + ": " + errors);
}

}  // namespace legi::sensor
