#pragma once
// Owned OpenGL objects and shader programs built from the embedded sources. Needs a current
// context (EglContext) for every call.

#include <epoxy/gl.h>

#include <string>
#include <utility>
#include <vector>

namespace granary::render::gl {

/// One OpenGL object name with its deleter, movable, deleted when it goes.
template <void (*Delete)(GLuint)>
class Handle {
  public:
    Handle() = default;
    explicit Handle(GLuint name) : name_(name) {}
    Handle(Handle&& o) noexcept : name_(std::exchange(o.name_, 0)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            name_ = std::exchange(o.name_, 0);
        }
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { reset(); }
    void reset() {
        if (name_ != 0) {
            Delete(name_);
            name_ = 0;
        }
    }
    [[nodiscard]] GLuint get() const { return name_; }

  private:
    GLuint name_ = 0;
};

void delete_buffer(GLuint name);
void delete_texture(GLuint name);
void delete_framebuffer(GLuint name);
void delete_vertex_array(GLuint name);
void delete_program(GLuint name);

using Buffer = Handle<delete_buffer>;
using Texture = Handle<delete_texture>;
using Framebuffer = Handle<delete_framebuffer>;
using VertexArray = Handle<delete_vertex_array>;
using Program = Handle<delete_program>;

/// A buffer of `bytes` bytes holding `data` (may be null), immutable storage.
Buffer make_buffer(std::size_t bytes, const void* data, GLbitfield flags = 0);

/// A buffer texture over all of `buffer`, read as texels of `format` (e.g. GL_RGBA32UI): shaders
/// read big tables through these (see common.glsl). Throws when the buffer holds more texels than
/// the driver's GL_MAX_TEXTURE_BUFFER_SIZE; `what` names the table in that message.
Texture buffer_texture(const Buffer& buffer, GLenum format, std::size_t texels, const char* what);

/// Links a program from embedded shader files, each stage given as its file names in order
/// (e.g. {"common.glsl", "sphere.frag"}), after `#version 450 core` and `defines` (lines such
/// as "#define MODE_EXACT 1"). Throws granary::Error with the file names and the driver's log.
struct Stage {
    GLenum type;
    std::vector<std::string> files;
};
Program build_program(const std::vector<Stage>& stages, const std::string& defines = {});

/// Throws granary::Error naming `what` if OpenGL reports an error.
void check_gl(const char* what);

}  // namespace granary::render::gl
