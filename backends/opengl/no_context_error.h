#pragma once
// The error that says "this machine cannot run the OpenGL backend" (no EGL platform gives an
// OpenGL 4.5 core context), as distinct from the backend failing on a machine that can: callers
// such as the tests may treat the first as the environment's doing and must treat any other
// granary::Error (a shader that does not link, an incomplete framebuffer) as a fault.

#include "core/error.h"

namespace granary::render {

/// No headless OpenGL 4.5 core context can be made here; the message says what was tried.
class NoOpenGLContextError : public Error {
  public:
    using Error::Error;
};

}  // namespace granary::render
