// Frames per second and particles per second of the OpenGL backend in each mode (sprite, flat,
// exact) for 10^5, 10^6 and 4 x 10^6 spheres at 1920 x 1080, and in the same run VTK's own
// sphere impostors (vtkPointGaussianMapper with a sphere splat, vtkOpenGLSphereMapper) on the
// same particles, camera and resolution through the same Mesa; prints markdown tables
// (docs/performance.md). VTK renders only through X on Debian: run the whole benchmark under
// `xvfb-run -a -s "-screen 0 1920x1080x24"`; without a display the VTK rows are skipped.
//
//   build/release/bench/opengl_bench [--sizes 1e5,1e6,4e6] [--width W] [--height H]
//       [--frames F] [--modes sprite,flat,exact] [--no-vtk] [--check]

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "backends/opengl/opengl_renderer.h"
#include "backends/registry.h"
#include "bench/bench_main.h"
#include "bench/bench_report.h"
#include "bench/bench_timing.h"
#include "bench/random_bed.h"
#include "bench/vtk_sphere_baseline.h"
#include "scene/framebuffer_compare.h"

using namespace granary;
using namespace granary::render;
using namespace granary::bench;

namespace {

struct Settings {
    std::vector<std::size_t> sizes = {100'000, 1'000'000, 4'000'000};
    std::vector<std::string> modes = {"sprite", "flat", "exact"};
    int width = 1920;
    int height = 1080;
    int frames = 5;
    bool vtk = true;
    bool check = false;  // also compare exact mode with Embree at each size
    std::uint64_t seed = 2026;
};

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::size_t at = 0;
    while (at <= s.size()) {
        const auto end = std::min(s.find(',', at), s.size());
        out.push_back(s.substr(at, end - at));
        at = end + 1;
    }
    return out;
}

struct ModeResult {
    double first_frame = 0.0;                            // shaders compiled, first draw
    double seconds_per_frame = 0.0;                      // median
    std::vector<std::pair<std::string, double>> passes;  // ms of one profiled frame's passes
};

struct SizeResult {
    std::size_t n = 0;
    double upload_seconds = 0.0;
    double bytes_per_particle = 0.0;
    std::map<std::string, ModeResult> modes;
    std::map<std::string, VtkSphereTiming> vtk;
    std::string vtk_error;
    std::string check;
};

std::string fps(double seconds) {
    return seconds > 0.0 ? fmt::format("{:.2f}", 1.0 / seconds) : "-";
}

std::string rate(std::size_t n, double seconds) {
    if (seconds <= 0.0) {
        return "-";
    }
    const double r = static_cast<double>(n) / seconds;
    return r >= 1e9 ? fmt::format("{:.2f} G", r / 1e9) : fmt::format("{:.1f} M", r / 1e6);
}

int run(int argc, char** argv) {
    Settings s;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&] { return option_value(argc, argv, i); };
        if (a == "--sizes") {
            s.sizes.clear();
            for (const auto& v : split(value())) {
                s.sizes.push_back(static_cast<std::size_t>(std::stod(v)));
            }
        } else if (a == "--modes") {
            s.modes = split(value());
        } else if (a == "--width") {
            s.width = std::stoi(value());
        } else if (a == "--height") {
            s.height = std::stoi(value());
        } else if (a == "--frames") {
            s.frames = std::max(1, std::stoi(value()));
        } else if (a == "--no-vtk") {
            s.vtk = false;
        } else if (a == "--check") {
            s.check = true;
        } else {
            std::fprintf(stderr,
                         "usage: opengl_bench [--sizes 1e5,1e6,4e6] [--width W] [--height H] "
                         "[--frames F] [--modes sprite,flat,exact] [--no-vtk] [--check]\n");
            return 2;
        }
    }
    if (s.vtk && std::getenv("DISPLAY") == nullptr) {
        std::fprintf(stderr, "no DISPLAY: VTK's rows are skipped (run under xvfb-run)\n");
        s.vtk = false;
    }
    std::printf("opengl_bench: %d x %d, %d timed frames per mode (median), load average %.2f\n",
                s.width, s.height, s.frames, load_average());
    std::vector<SizeResult> results;
    std::string context;
    for (const std::size_t n : s.sizes) {
        SizeResult res;
        res.n = n;
        float r0 = 0.0f;
        Scene scene;
        scene.particles.push_back(random_bed(n, s.seed, r0));
        const Camera camera = bed_camera(scene.bounds(), s.width, s.height);
        {
            OpenGLRenderer gl;
            context = gl.stats().context;
            gl.set_scene(scene);
            const auto stats = gl.stats();
            res.upload_seconds = stats.upload_seconds;
            res.bytes_per_particle =
                static_cast<double>(stats.particle_gpu_bytes) / static_cast<double>(n);
            RenderSettings rs;
            rs.width = s.width;
            rs.height = s.height;
            for (const auto& mode : s.modes) {
                rs.mode = mode;
                ModeResult m;
                const Stopwatch first;
                gl.draw(camera, rs);
                m.first_frame = first.elapsed().wall;
                std::vector<double> t;
                for (int f = 0; f < s.frames; ++f) {
                    const Stopwatch w;
                    gl.draw(camera, rs);
                    t.push_back(w.elapsed().wall);
                }
                m.seconds_per_frame = median(t);
                gl.set_profiling(true);  // one more frame, waiting after each pass
                gl.draw(camera, rs);
                m.passes = gl.last_frame_passes();
                gl.set_profiling(false);
                res.modes[mode] = m;
                std::fprintf(stderr, "%zu particles, %s: %.1f ms a frame\n", n, mode.c_str(),
                             1e3 * m.seconds_per_frame);
            }
            if (s.check) {
                rs.mode = "exact";
                Framebuffer a;
                Framebuffer b;
                gl.render(camera, rs, b);
                auto embree = create_renderer("embree");
                embree->set_scene(scene);
                RenderSettings reference = rs;
                reference.mode.clear();
                embree->render(camera, reference, a);
                const auto c = compare_framebuffers(a, b, CompareThresholds{});
                res.check = fmt::format("{:.3f} % IDs differ, depth p99 {:.1e}, PSNR {:.1f} dB",
                                        100.0 * c.id_mismatch_share, c.depth_error_p99, c.psnr_db);
            }
        }
        if (s.vtk) {
            for (const auto mapper :
                 {VtkSphereMapper::point_gaussian, VtkSphereMapper::opengl_sphere}) {
                try {
                    const auto t = time_vtk_spheres(
                        scene.particles[0].spheres, scene.particles[0].coloring.scalar, 0.0f,
                        kBox.z, camera, s.width, s.height, s.frames, mapper);
                    res.vtk[t.mapper] = t;
                    std::fprintf(stderr, "%zu particles, VTK %s: %.1f ms a frame\n", n,
                                 t.mapper.c_str(), 1e3 * t.seconds_per_frame);
                } catch (const std::exception& e) {
                    res.vtk_error = e.what();
                }
            }
        }
        results.push_back(std::move(res));
    }

    std::printf("\nOpenGL context: %s\n\n", context.c_str());
    std::printf(
        "| particles | upload | GPU bytes / particle | mode | first frame | frame | "
        "frames/s | particles/s |\n");
    std::printf("| ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: |\n");
    for (const auto& r : results) {
        for (const auto& mode : s.modes) {
            const auto& m = r.modes.at(mode);
            std::printf("| %s | %.3f s | %.1f | %s | %.3f s | %.1f ms | %s | %s |\n",
                        with_commas(r.n).c_str(), r.upload_seconds, r.bytes_per_particle,
                        mode.c_str(), m.first_frame, 1e3 * m.seconds_per_frame,
                        fps(m.seconds_per_frame).c_str(), rate(r.n, m.seconds_per_frame).c_str());
        }
    }
    if (s.vtk) {
        std::printf(
            "\n| particles | VTK mapper | VTK's renderer | VTK frame | VTK frames/s | "
            "ours: exact frames/s | exact vs VTK | flat vs VTK | sprite vs VTK |\n");
        std::printf("| ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
        for (const auto& r : results) {
            if (r.vtk.empty()) {
                std::printf("| %s | (failed: %s) | | | | | | | |\n", with_commas(r.n).c_str(),
                            r.vtk_error.c_str());
            }
            for (const auto& [name, t] : r.vtk) {
                auto ratio = [&](const char* mode) -> std::string {
                    const auto it = r.modes.find(mode);
                    if (it == r.modes.end() || t.seconds_per_frame <= 0.0) {
                        return "-";
                    }
                    return fmt::format("{:.2f}x",
                                       t.seconds_per_frame / it->second.seconds_per_frame);
                };
                const auto exact = r.modes.find("exact");
                std::printf(
                    "| %s | %s | %s | %.1f ms | %s | %s | %s | %s | %s |\n",
                    with_commas(r.n).c_str(), name.c_str(), t.gl_renderer.c_str(),
                    1e3 * t.seconds_per_frame, fps(t.seconds_per_frame).c_str(),
                    exact != r.modes.end() ? fps(exact->second.seconds_per_frame).c_str() : "-",
                    ratio("exact").c_str(), ratio("flat").c_str(), ratio("sprite").c_str());
            }
        }
    }
    std::printf(
        "\nWhere a frame's time goes (one more frame, waiting for the GPU after each pass; "
        "ms):\n\n");
    for (const auto& r : results) {
        for (const auto& mode : s.modes) {
            std::string line;
            for (const auto& [what, ms] : r.modes.at(mode).passes) {
                line += fmt::format("{}{} {:.1f}", line.empty() ? "" : "; ", what, ms);
            }
            std::printf("- %s particles, %s: %s\n", with_commas(r.n).c_str(), mode.c_str(),
                        line.c_str());
        }
    }
    if (s.check) {
        std::printf("\nexact mode against Embree (same camera, %d x %d):\n\n", s.width, s.height);
        for (const auto& r : results) {
            std::printf("- %s particles: %s\n", with_commas(r.n).c_str(), r.check.c_str());
        }
    }
    std::printf("\nload average %.2f at the end\n", load_average());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return granary::bench::run_guarded("opengl_bench", run, argc, argv);
}
