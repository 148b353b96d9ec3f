#pragma once
// VTK 9.1's own sphere impostors drawing the particles our OpenGL backend draws, from the same
// camera at the same size: the baseline of opengl_bench ("our frames/s / VTK's frames/s").
// VTK headers stay inside vtk_sphere_baseline.cpp so that users of this header never see them.

#include <glm/vec4.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "scene/camera.h"

namespace granary::bench {

struct VtkSphereTiming {
    std::string mapper;       // which VTK mapper drew the spheres, with its shader
    std::string gl_renderer;  // GL_RENDERER of VTK's context (llvmpipe under Xvfb)
    int frames = 0;           // frames timed
    /// Median over the timed frames, each from Render() until the GPU finished it
    /// (vtkRenderWindow::WaitForCompletion, a glFinish).
    double seconds_per_frame = 0;
    /// The first render: GL context creation, VBO build and upload, shader compile, the frame.
    double first_frame_seconds = 0;
};

enum class VtkSphereMapper {
    /// vtkPointGaussianMapper with a sphere splat shader (ParaView's "Point Gaussian"
    /// representation, "Sphere" preset): a shaded disk per particle, depth of its centre plane.
    point_gaussian,
    /// vtkOpenGLSphereMapper: ray-sphere intersection per fragment, lit by VTK's headlight,
    /// depth written per fragment.
    opengl_sphere,
};

/// The last frame VTK drew, 8-bit RGB, row 0 at the top (write_png_rgb8 takes it as is).
struct VtkSphereImage {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;
};

/// Renders `spheres` (centre xyz, radius w per particle) coloured by `scalar` (one per
/// particle) through a viridis lookup table over [lo, hi], on a white background, from `camera`
/// (eye, look_at, up, fov_y_degrees or ortho_height; auto_fit is not applied here: pass a
/// fitted camera) at width x height, off screen; one untimed first frame, then `frames` timed
/// ones. When `last_frame` is given it receives the image of the last frame.
///
/// Throws std::invalid_argument for inconsistent arguments and std::runtime_error when no X
/// display or no suitable OpenGL context is available (Debian's VTK 9.1 renders through GLX
/// only: run under xvfb-run).
VtkSphereTiming time_vtk_spheres(const std::vector<glm::vec4>& spheres,
                                 const std::vector<float>& scalar, float lo, float hi,
                                 const render::Camera& camera, int width, int height, int frames,
                                 VtkSphereMapper mapper, VtkSphereImage* last_frame = nullptr);

/// "point_gaussian" or "opengl_sphere".
const char* to_string(VtkSphereMapper mapper);

}  // namespace granary::bench
