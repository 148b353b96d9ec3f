// VTK's sphere impostors on a random sphere bed, on their own: the baseline opengl_bench divides
// by, to try by hand. The bed and camera are the benchmarks' (bench/random_bed.h: uniform centres
// in a 1 x 1 x 0.5 box, radii uniform in [0.5, 1] x r0, volumes adding up to 0.4 of the box,
// scalar = z through viridis; seen from the front right, about 28 degrees above, 30 degree field
// of view, fitted). Prints one line. Not run by CI; needs an X display (xvfb-run).
//
//   vtk_sphere_baseline [--particles N] [--width W] [--height H] [--frames F]
//                       [--mapper point_gaussian|opengl_sphere] [--png out.png] [--seed S]
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_report.h"
#include "bench/random_bed.h"
#include "bench/vtk_sphere_baseline.h"
#include "formats/image/png_image.h"
#include "scene/camera.h"

using namespace granary;

namespace {

struct Settings {
    std::size_t particles = 1'000'000;
    int width = 1920;
    int height = 1080;
    int frames = 10;
    bench::VtkSphereMapper mapper = bench::VtkSphereMapper::point_gaussian;
    std::string png;
    std::uint64_t seed = 2026;
};

int run(int argc, char** argv) {
    Settings s;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&] { return granary::bench::option_value(argc, argv, i); };
        if (a == "--particles") {
            const double v = std::stod(value());
            if (!(v >= 1.0) || v > 1e9) {
                throw std::runtime_error("--particles must be in [1, 1e9]");
            }
            s.particles = static_cast<std::size_t>(std::llround(v));
        } else if (a == "--width") {
            s.width = std::stoi(value());
        } else if (a == "--height") {
            s.height = std::stoi(value());
        } else if (a == "--frames") {
            s.frames = std::stoi(value());
        } else if (a == "--mapper") {
            const std::string m = value();
            if (m == "point_gaussian") {
                s.mapper = bench::VtkSphereMapper::point_gaussian;
            } else if (m == "opengl_sphere") {
                s.mapper = bench::VtkSphereMapper::opengl_sphere;
            } else {
                throw std::runtime_error("--mapper must be point_gaussian or opengl_sphere");
            }
        } else if (a == "--png") {
            s.png = value();
        } else if (a == "--seed") {
            s.seed = std::stoull(value());
        } else {
            std::fprintf(stderr,
                         "usage: vtk_sphere_baseline [--particles N] [--width W] [--height H] "
                         "[--frames F] [--mapper point_gaussian|opengl_sphere] [--png out.png] "
                         "[--seed S]\n");
            return 2;
        }
    }
    if (s.width <= 0 || s.height <= 0 || s.frames <= 0) {
        throw std::runtime_error("--width, --height and --frames must be positive");
    }

    // Other processes share llvmpipe's cores: the load at the start says how quiet it was.
    const double load = bench::load_average();
    float r0 = 0.0f;
    const render::ParticleBatch bed = bench::random_bed(s.particles, s.seed, r0);
    render::Bounds bounds;
    for (const glm::vec4& p : bed.spheres) {
        bounds.extend(glm::vec3(p), p.w);
    }
    const render::Camera camera = bench::bed_camera(bounds, s.width, s.height);
    bench::VtkSphereImage image;
    const bench::VtkSphereTiming t = bench::time_vtk_spheres(
        bed.spheres, bed.coloring.scalar, bed.coloring.mapping.lo, bed.coloring.mapping.hi, camera,
        s.width, s.height, s.frames, s.mapper, s.png.empty() ? nullptr : &image);
    const double fps = 1.0 / t.seconds_per_frame;
    std::printf(
        "vtk_sphere_baseline: %s | %s | %zu particles | %dx%d | first frame %.3f s | "
        "median %.4f s/frame over %d | %.2f frames/s | %.3g particles/s | load average %.2f at the "
        "start\n",
        t.mapper.c_str(), t.gl_renderer.c_str(), s.particles, s.width, s.height,
        t.first_frame_seconds, t.seconds_per_frame, t.frames, fps,
        static_cast<double>(s.particles) * fps, load);
    if (!s.png.empty()) {
        image::write_png_rgb8(s.png, image.width, image.height, image.rgb);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return granary::bench::run_guarded("vtk_sphere_baseline", run, argc, argv);
}
