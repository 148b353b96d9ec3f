#pragma once
// A headless OpenGL 4.5 core context through EGL, without a window system: the vendor's EGL
// device on a machine with a GPU, Mesa's surfaceless platform (llvmpipe) on one without. The
// environment variable GRANARY_EGL_PLATFORM=device|surfaceless forces one of them.

#include <string>

namespace granary::render::gl {

class EglContext {
  public:
    /// Creates the context and makes it current on this thread; throws NoOpenGLContextError
    /// (no_context_error.h) saying what was tried when no platform gives an OpenGL 4.5 core
    /// context.
    EglContext();
    ~EglContext();
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;

    /// Makes the context current on the calling thread.
    void make_current() const;
    /// "EGL device" or "Mesa surfaceless", GL_RENDERER and GL_VERSION: for logs and reports.
    [[nodiscard]] const std::string& description() const { return description_; }
    [[nodiscard]] const std::string& renderer() const { return renderer_; }

  private:
    void* display_ = nullptr;
    void* context_ = nullptr;
    std::string description_;
    std::string renderer_;
};

}  // namespace granary::render::gl
