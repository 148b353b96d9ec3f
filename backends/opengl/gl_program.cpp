#include "backends/opengl/gl_program.h"

#include <fmt/format.h>

#include "backends/opengl/shader_sources.h"
#include "core/error.h"

namespace granary::render::gl {

void delete_buffer(GLuint name) {
    glDeleteBuffers(1, &name);
}
void delete_texture(GLuint name) {
    glDeleteTextures(1, &name);
}
void delete_framebuffer(GLuint name) {
    glDeleteFramebuffers(1, &name);
}
void delete_vertex_array(GLuint name) {
    glDeleteVertexArrays(1, &name);
}
void delete_program(GLuint name) {
    glDeleteProgram(name);
}

Buffer make_buffer(std::size_t bytes, const void* data, GLbitfield flags) {
    GLuint name = 0;
    glCreateBuffers(1, &name);
    Buffer b(name);
    // Zero-sized storage is not allowed; a buffer of one word keeps bindings valid.
    glNamedBufferStorage(name, static_cast<GLsizeiptr>(bytes > 0 ? bytes : 4),
                         bytes > 0 ? data : nullptr, flags);
    check_gl("allocating a buffer");
    return b;
}

Texture buffer_texture(const Buffer& buffer, GLenum format, std::size_t texels, const char* what) {
    GLint largest = 0;
    glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &largest);
    if (texels > static_cast<std::size_t>(largest)) {
        throw Error(
            fmt::format("{} of {} entries exceed this OpenGL's buffer textures ({} texels); "
                        "draw fewer or smaller particles at a time",
                        what, texels, largest));
    }
    GLuint name = 0;
    glCreateTextures(GL_TEXTURE_BUFFER, 1, &name);
    Texture t(name);
    glTextureBuffer(name, format, buffer.get());
    check_gl("making a buffer texture");
    return t;
}

void check_gl(const char* what) {
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        const char* name = e == GL_OUT_OF_MEMORY                   ? "out of memory"
                           : e == GL_INVALID_VALUE                 ? "invalid value"
                           : e == GL_INVALID_OPERATION             ? "invalid operation"
                           : e == GL_INVALID_ENUM                  ? "invalid enum"
                           : e == GL_INVALID_FRAMEBUFFER_OPERATION ? "invalid framebuffer operation"
                                                                   : "error";
        throw Error(fmt::format("OpenGL {} while {} (0x{:x})", name, what, e));
    }
}

Program build_program(const std::vector<Stage>& stages, const std::string& defines) {
    Program program(glCreateProgram());
    std::vector<GLuint> shaders;
    std::string names;
    for (const auto& stage : stages) {
        std::string text = "#version 450 core\n" + defines + "\n";
        std::string files;
        for (const auto& f : stage.files) {
            text += fmt::format("#line 1 {}\n", shaders.size() * 10 + (&f - stage.files.data()));
            text += shader_source(f);
            text += "\n";
            files += (files.empty() ? "" : " + ") + f;
        }
        names += (names.empty() ? "" : ", ") + files;
        const GLuint s = glCreateShader(stage.type);
        const char* source = text.c_str();
        glShaderSource(s, 1, &source, nullptr);
        glCompileShader(s);
        GLint ok = 0;
        glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (ok == 0) {
            GLint length = 0;
            glGetShaderiv(s, GL_INFO_LOG_LENGTH, &length);
            std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
            glGetShaderInfoLog(s, length, nullptr, log.data());
            glDeleteShader(s);
            for (const auto other : shaders) {
                glDeleteShader(other);
            }
            // #line numbers name the file: 10 × stage + file index within the stage.
            throw Error(fmt::format("compiling the shader {} failed ({}): {}", files,
                                    defines.empty() ? "no defines" : defines, log.c_str()));
        }
        glAttachShader(program.get(), s);
        shaders.push_back(s);
    }
    glLinkProgram(program.get());
    for (const auto s : shaders) {
        glDetachShader(program.get(), s);
        glDeleteShader(s);
    }
    GLint ok = 0;
    glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
    if (ok == 0) {
        GLint length = 0;
        glGetProgramiv(program.get(), GL_INFO_LOG_LENGTH, &length);
        std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
        glGetProgramInfoLog(program.get(), length, nullptr, log.data());
        throw Error(fmt::format("linking the shader program {} failed: {}", names, log.c_str()));
    }
    return program;
}

}  // namespace granary::render::gl
