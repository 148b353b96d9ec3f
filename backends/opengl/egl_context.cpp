#include "backends/opengl/egl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <fmt/format.h>

#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "backends/opengl/no_context_error.h"
#include "core/error.h"

namespace granary::render::gl {
namespace {

bool has_extension(const char* list, std::string_view name) {
    if (list == nullptr) {
        return false;
    }
    std::string_view all(list);
    for (std::size_t at = 0; at < all.size();) {
        const auto end = std::min(all.find(' ', at), all.size());
        if (all.substr(at, end - at) == name) {
            return true;
        }
        at = end + 1;
    }
    return false;
}

struct Attempt {
    EGLDisplay display = EGL_NO_DISPLAY;
    std::string what;
};

// EGL devices, hardware ones first (Mesa also lists a software device).
std::vector<Attempt> device_displays() {
    std::vector<Attempt> out;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!has_extension(client, "EGL_EXT_device_enumeration") ||
        !has_extension(client, "EGL_EXT_platform_device")) {
        return out;
    }
    EGLint count = 0;
    if (eglQueryDevicesEXT(0, nullptr, &count) != EGL_TRUE || count <= 0) {
        return out;
    }
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
    eglQueryDevicesEXT(count, devices.data(), &count);
    std::vector<Attempt> software;
    for (EGLint i = 0; i < count; ++i) {
        const char* ext =
            eglQueryDeviceStringEXT(devices[static_cast<std::size_t>(i)], EGL_EXTENSIONS);
        const bool is_software = has_extension(ext, "EGL_MESA_device_software");
        Attempt a{eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT,
                                           devices[static_cast<std::size_t>(i)], nullptr),
                  fmt::format("EGL device {}{}", i, is_software ? " (software)" : "")};
        (is_software ? software : out).push_back(a);
    }
    out.insert(out.end(), software.begin(), software.end());
    return out;
}

Attempt surfaceless_display() {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!has_extension(client, "EGL_MESA_platform_surfaceless")) {
        return {EGL_NO_DISPLAY, "Mesa surfaceless (not offered)"};
    }
    return {eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
            "Mesa surfaceless"};
}

}  // namespace

EglContext::EglContext() {
    const char* forced = std::getenv("GRANARY_EGL_PLATFORM");
    const std::string_view force = forced != nullptr ? forced : "";
    std::vector<Attempt> attempts;
    if (force != "surfaceless") {
        attempts = device_displays();
    }
    if (force != "device") {
        attempts.push_back(surfaceless_display());
    }
    std::string tried;
    for (const auto& a : attempts) {
        tried += fmt::format("{}{}", tried.empty() ? "" : "; ", a.what);
        if (a.display == EGL_NO_DISPLAY) {
            tried += ": no display";
            continue;
        }
        EGLint major = 0;
        EGLint minor = 0;
        if (eglInitialize(a.display, &major, &minor) != EGL_TRUE) {
            tried += fmt::format(": eglInitialize failed (0x{:x})", eglGetError());
            continue;
        }
        if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
            tried += ": no desktop OpenGL";
            continue;
        }
        // A config when the display has one for pbuffers, else none (EGL_KHR_no_config_context):
        // rendering goes to framebuffer objects, never to an EGL surface.
        const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                            EGL_OPENGL_BIT, EGL_NONE};
        EGLConfig config = nullptr;
        EGLint configs = 0;
        if (eglChooseConfig(a.display, config_attributes, &config, 1, &configs) != EGL_TRUE ||
            configs < 1) {
            config = EGL_NO_CONFIG_KHR;
        }
        const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                             4,
                                             EGL_CONTEXT_MINOR_VERSION,
                                             5,
                                             EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                             EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                             EGL_NONE};
        EGLContext context =
            eglCreateContext(a.display, config, EGL_NO_CONTEXT, context_attributes);
        if (context == EGL_NO_CONTEXT) {
            tried += fmt::format(": no OpenGL 4.5 core context (0x{:x})", eglGetError());
            continue;
        }
        if (eglMakeCurrent(a.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
            tried += fmt::format(": cannot make the context current (0x{:x})", eglGetError());
            eglDestroyContext(a.display, context);
            continue;
        }
        display_ = a.display;
        context_ = context;
        const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
        const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
        renderer_ = renderer != nullptr ? renderer : "?";
        description_ = fmt::format("{}, EGL {}.{}: {} (OpenGL {})", a.what, major, minor, renderer_,
                                   version != nullptr ? version : "?");
        return;
    }
    throw NoOpenGLContextError(
        fmt::format("no headless OpenGL 4.5 context could be made through EGL (tried: {})",
                    tried.empty() ? "nothing: no EGL platform offered" : tried));
}

EglContext::~EglContext() {
    if (display_ != nullptr) {
        // The display stays initialised: EGL displays are shared by the whole process, and
        // terminating one would take other renderers' contexts with it.
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display_, context_);
    }
}

void EglContext::make_current() const {
    if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
        throw Error(fmt::format("cannot make the OpenGL context current (EGL error 0x{:x})",
                                eglGetError()));
    }
}

}  // namespace granary::render::gl
