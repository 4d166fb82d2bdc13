// An OSMesa (software, headless) OpenGL context, owned RAII, for MuJoCo's offscreen renderer.
//
// A GL context belongs to one thread: create, use and destroy it on the same thread.
#pragma once

#include <string>
#include <vector>

struct osmesa_context;

namespace legi::sensor {

// What the GL implementation says it is (record it with results: a slower fallback shows here).
struct GlInfo {
  std::string vendor, renderer, version;
};

class OsMesaContext {
 public:
  // a compatibility-profile RGBA context with depth and stencil, made current on this thread;
  // the default framebuffer is width x height (MuJoCo renders into its own offscreen buffer).
  // Throws legi::RunError when OSMesa cannot create or bind it.
  OsMesaContext(int width_px, int height_px);
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  // binds this context to the calling thread (no-op when it already is)
  void MakeCurrent();

  // GL_VENDOR, GL_RENDERER, GL_VERSION, read once at creation
  const GlInfo& info() const { return info_; }

 private:
  osmesa_context* context_ = nullptr;
  std::vector<unsigned char> buffer_;  // default framebuffer, RGBA8
  int width_px_ = 0, height_px_ = 0;
  GlInfo info_;
};

// Throws legi::RunError naming `where` and every pending GL error; returns when there is none.
void CheckGlErrors(const std::string& where);

}  // namespace legi::sensor
