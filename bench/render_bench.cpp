// The Embree backend on dense random sphere beds, against the same particles as triangulated
// glyph spheres through the same Embree, the comparison of the paper (markdown tables on stdout;
// docs/performance.md):
//   spheres  for each size: set_scene (the BVH build of RTC_GEOMETRY_TYPE_SPHERE_POINT) and
//            interactive renders at W x H, primary rays as 16-ray packets ("packets") and one
//            rtcIntersect1 per ray ("single"), shading included; bytes per sphere, ours (the
//            ParticleBatch arrays) and Embree's (its memory monitor: held after the build and
//            the peak during it);
//   glyphs   the same particles as UV spheres of theta and phi resolution 8 (the defaults of
//            vtkSphereSource: 50 vertices, 96 triangles each) in one TriangleMesh, built and
//            rendered by the same renderer from the same camera: build time, render time, bytes
//            per particle and their ratios to the spheres'.
// Not run by CI.
//
//   render_bench [--sizes 1e5,1e6,4e6] [--glyphs 1e5,1e6,4e6] [--width W] [--height H]
//                [--reps R] [--glyph-reps G] [--seed S]
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "backends/embree/embree_renderer.h"
#include "bench/bench_main.h"
#include "bench/bench_report.h"
#include "bench/bench_timing.h"
#include "bench/random_bed.h"
#include "scene/framebuffer.h"
#include "scene/scene.h"

using namespace granary;
using namespace granary::render;

namespace {

using namespace granary::bench;  // Times, Stopwatch, median

// ---- settings --------------------------------------------------------------------------------

struct Settings {
    std::vector<std::size_t> sizes = {100'000, 1'000'000, 4'000'000};
    std::vector<std::size_t> glyphs = {100'000, 1'000'000, 4'000'000};
    int width = 1920;
    int height = 1080;
    int reps = 5;        // renders, and builds of up to 2e6 spheres
    int glyph_reps = 3;  // builds of glyph meshes
    std::uint64_t seed = 2026;
};

constexpr int kGlyphTheta = 8;
constexpr int kGlyphPhi = 8;

// ---- output helpers --------------------------------------------------------------------------

std::string fmt_s(double seconds) {
    char b[32];
    if (seconds < 1.0) {
        std::snprintf(b, sizeof b, "%.1f ms", seconds * 1e3);
    } else {
        std::snprintf(b, sizeof b, "%.2f s", seconds);
    }
    return b;
}

double per(std::size_t bytes, std::size_t n) {
    return static_cast<double>(bytes) / static_cast<double>(n);
}

double gb(double bytes) {
    return bytes / 1e9;
}

std::string first_word_of_file(const char* path) {
    std::FILE* f = std::fopen(path, "r");
    char b[64] = "?";
    if (f != nullptr) {
        if (std::fscanf(f, "%63s", b) != 1) {
            std::strcpy(b, "?");
        }
        std::fclose(f);
    }
    return b;
}

// The value after `key` in a "key: value" file such as /proc/meminfo, or "" if absent.
std::string proc_field(const char* path, const char* key) {
    std::FILE* f = std::fopen(path, "r");
    if (f == nullptr) {
        return "";
    }
    char line[512];
    std::string value;
    const std::size_t n = std::strlen(key);
    while (std::fgets(line, sizeof line, f) != nullptr) {
        if (std::strncmp(line, key, n) == 0) {
            const char* v = std::strchr(line, ':');
            if (v != nullptr) {
                value = v + 1;
                value.erase(0, value.find_first_not_of(" \t"));
                value.erase(value.find_last_not_of(" \t\n") + 1);
            }
            break;
        }
    }
    std::fclose(f);
    return value;
}

double kib_field_bytes(const char* path, const char* key) {
    const std::string v = proc_field(path, key);
    return v.empty() ? 0.0 : 1024.0 * std::strtod(v.c_str(), nullptr);
}

std::string today() {
    const std::time_t t = std::time(nullptr);
    char b[64];
    std::strftime(b, sizeof b, "%Y-%m-%d %H:%M %Z", std::localtime(&t));
    return b;
}

// ---- the particles ---------------------------------------------------------------------------

std::size_t our_bytes(const ParticleBatch& b) {
    return b.spheres.size() * sizeof(glm::vec4) + b.ids.size() * sizeof(std::uint64_t) +
           b.coloring.scalar.size() * sizeof(float);
}

std::size_t our_bytes(const TriangleMesh& m) {
    return m.vertices.size() * sizeof(glm::vec3) + m.triangles.size() * sizeof(glm::uvec3) +
           m.coloring.scalar.size() * sizeof(float);
}

// ---- glyph spheres ---------------------------------------------------------------------------

// A unit UV sphere as vtkSphereSource makes it: the two poles and phi_res - 2 rings of
// theta_res vertices between them, triangle fans at the poles and two triangles per quad.
struct Glyph {
    std::vector<glm::vec3> vertices;
    std::vector<glm::uvec3> triangles;
};

Glyph uv_sphere(int theta_res, int phi_res) {
    Glyph g;
    g.vertices.emplace_back(0.0f, 0.0f, 1.0f);   // 0: north pole
    g.vertices.emplace_back(0.0f, 0.0f, -1.0f);  // 1: south pole
    const int rings = phi_res - 2;
    for (int j = 1; j <= rings; ++j) {
        const double phi = std::numbers::pi * j / (phi_res - 1);
        for (int i = 0; i < theta_res; ++i) {
            const double theta = 2.0 * std::numbers::pi * i / theta_res;
            g.vertices.emplace_back(static_cast<float>(std::sin(phi) * std::cos(theta)),
                                    static_cast<float>(std::sin(phi) * std::sin(theta)),
                                    static_cast<float>(std::cos(phi)));
        }
    }
    const auto at = [&](int ring, int i) {
        return static_cast<unsigned>(2 + (ring - 1) * theta_res + i % theta_res);
    };
    for (int i = 0; i < theta_res; ++i) {
        g.triangles.emplace_back(0u, at(1, i), at(1, i + 1));
        for (int j = 1; j < rings; ++j) {
            g.triangles.emplace_back(at(j, i), at(j + 1, i), at(j + 1, i + 1));
            g.triangles.emplace_back(at(j, i), at(j + 1, i + 1), at(j, i + 1));
        }
        g.triangles.emplace_back(1u, at(rings, i + 1), at(rings, i));
    }
    return g;
}

// Every particle of `b` as a copy of `g` scaled by its radius, in one mesh; each triangle gets
// its particle's scalar (a glyph filter passes point data on the same way).
TriangleMesh glyph_mesh(const ParticleBatch& b, const Glyph& g) {
    const std::size_t n = b.size();
    const std::size_t nv = g.vertices.size();
    const std::size_t nt = g.triangles.size();
    if (n * nv > std::numeric_limits<std::uint32_t>::max()) {
        throw std::runtime_error("too many glyph vertices for 32-bit indices");
    }
    TriangleMesh m;
    m.name = "glyphs";
    m.vertices.resize(n * nv);
    m.triangles.resize(n * nt);
    m.coloring.scalar.resize(n * nt);
    m.coloring.mapping = b.coloring.mapping;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            const glm::vec4 s = b.spheres[i];
            const glm::vec3 c(s);
            for (std::size_t k = 0; k < nv; ++k) {
                m.vertices[i * nv + k] = c + s.w * g.vertices[k];
            }
            const glm::uvec3 base(static_cast<unsigned>(i * nv));
            for (std::size_t k = 0; k < nt; ++k) {
                m.triangles[i * nt + k] = g.triangles[k] + base;
            }
            std::fill_n(m.coloring.scalar.begin() + static_cast<std::ptrdiff_t>(i * nt), nt,
                        b.coloring.scalar[i]);
        }
    });
    return m;
}

// ---- one scene -------------------------------------------------------------------------------

struct Built {
    Times set_scene;            // median
    double embree_build = 0.0;  // median of EmbreeStats::build_seconds
    EmbreeStats stats;          // after the last build
};

Built build(EmbreeRenderer& r, const Scene& scene, int reps) {
    std::vector<double> wall;
    std::vector<double> cpu;
    std::vector<double> embree;
    for (int i = 0; i < reps; ++i) {
        const Stopwatch watch;
        r.set_scene(scene);
        const Times t = watch.elapsed();
        wall.push_back(t.wall);
        cpu.push_back(t.cpu);
        embree.push_back(r.stats().build_seconds);
    }
    return {{median(wall), median(cpu)}, median(embree), r.stats()};
}

double covered_share(const Framebuffer& f) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < f.pixel_count(); ++i) {
        n += f.covered(i) ? 1 : 0;
    }
    return static_cast<double>(n) / static_cast<double>(f.pixel_count());
}

std::size_t identity_differences(const Framebuffer& a, const Framebuffer& b) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.pixel_count(); ++i) {
        n += (a.object[i] != b.object[i] || a.id[i] != b.id[i]) ? 1 : 0;
    }
    return n;
}

// Of the pixels either image covers, the share where the glyph image shows the same particle as
// the sphere image (a glyph's triangle t belongs to particle t / triangles per glyph).
double same_particle_share(const Framebuffer& spheres, const Framebuffer& glyphs,
                           const ParticleBatch& b, std::size_t triangles_per_glyph) {
    std::size_t either = 0;
    std::size_t same = 0;
    for (std::size_t i = 0; i < spheres.pixel_count(); ++i) {
        const bool s = spheres.covered(i);
        const bool g = glyphs.covered(i);
        either += (s || g) ? 1 : 0;
        if (s && g) {
            const auto particle = static_cast<std::size_t>(glyphs.id[i] / triangles_per_glyph);
            same += (particle < b.size() && b.id(particle) == spheres.id[i]) ? 1 : 0;
        }
    }
    return either == 0 ? 1.0 : static_cast<double>(same) / static_cast<double>(either);
}

// ---- the run ---------------------------------------------------------------------------------

struct SphereRow {
    std::size_t n = 0;
    float r0 = 0.0f;
    Built built;
    Times packets, single;
    double covered = 0.0;
    std::size_t id_differences = 0;
    std::size_t ours = 0;
};

struct GlyphRow {
    std::size_t n = 0;
    std::size_t triangles = 0;
    double triangulating = 0.0;
    Built built;
    Times packets, single;
    double covered = 0.0;
    double same_particle = 0.0;
    std::size_t id_differences = 0;
    std::size_t ours = 0;
    const SphereRow* spheres = nullptr;
};

struct Skipped {
    std::size_t n;
    double need_bytes;
    double available_bytes;
    std::string basis;
};

struct Results {
    std::vector<SphereRow> spheres;
    std::vector<GlyphRow> glyphs;
    std::vector<Skipped> skipped;
};

RenderSettings render_settings(const Settings& s, const char* mode) {
    RenderSettings r;
    r.width = s.width;
    r.height = s.height;
    r.quality = Quality::interactive;
    r.mode = mode;
    return r;
}

Times timed_render(EmbreeRenderer& r, const Camera& c, const RenderSettings& rs, Framebuffer& f) {
    const Stopwatch watch;
    r.render(c, rs, f);
    return watch.elapsed();
}

// Bytes a glyph scene of n particles would take at its peak: ours plus Embree's, per particle as
// measured for the largest glyph scene so far, else a guess of 100 bytes per triangle.
double glyph_bytes_needed(std::size_t n, const Results& res, std::string& basis) {
    const Glyph g = uv_sphere(kGlyphTheta, kGlyphPhi);
    const double ours_each = static_cast<double>(g.vertices.size() * sizeof(glm::vec3) +
                                                 g.triangles.size() * (sizeof(glm::uvec3) + 4));
    if (!res.glyphs.empty()) {
        const GlyphRow& last = res.glyphs.back();
        basis = "scaled from " + with_commas(last.n) + " glyphs";
        return static_cast<double>(n) *
               (ours_each + per(last.built.stats.embree_peak_bytes, last.n));
    }
    basis = "guessed at 100 bytes of Embree's per triangle";
    return static_cast<double>(n) * (ours_each + 100.0 * static_cast<double>(g.triangles.size()));
}

// A glyph build of 10^6 particles takes half a minute on two cores: at most two of those.
int glyph_build_reps(const Settings& s, std::size_t n) {
    return n >= 1'000'000 ? std::min(s.glyph_reps, 2) : s.glyph_reps;
}

void run_size(const Settings& s, std::size_t n, Results& res) {
    std::fprintf(stderr, "render_bench: %s spheres...\n", with_commas(n).c_str());
    SphereRow row;
    row.n = n;
    Scene scene;
    scene.particles.push_back(random_bed(n, s.seed, row.r0));
    row.ours = our_bytes(scene.particles[0]);
    const Camera camera = bed_camera(scene.bounds(), s.width, s.height);
    scene.camera = camera;
    EmbreeRenderer spheres;
    const int build_reps = n > 2'000'000 ? std::min(s.reps, 3) : s.reps;
    row.built = build(spheres, scene, build_reps);

    const bool with_glyphs = std::find(s.glyphs.begin(), s.glyphs.end(), n) != s.glyphs.end();
    std::optional<GlyphRow> glyph_row;
    std::optional<Scene> glyph_scene;
    std::optional<EmbreeRenderer> glyphs;
    if (with_glyphs) {
        std::string basis;
        const double need = glyph_bytes_needed(n, res, basis);
        const double available = kib_field_bytes("/proc/meminfo", "MemAvailable");
        if (need > 0.8 * available) {
            res.skipped.push_back({n, need, available, basis});
        } else {
            std::fprintf(stderr, "render_bench: %s glyph spheres...\n", with_commas(n).c_str());
            glyph_row.emplace();
            glyph_row->n = n;
            const Glyph g = uv_sphere(kGlyphTheta, kGlyphPhi);
            glyph_scene.emplace();
            const Stopwatch watch;
            glyph_scene->meshes.push_back(glyph_mesh(scene.particles[0], g));
            glyph_row->triangulating = watch.elapsed().wall;
            glyph_scene->camera = camera;
            glyph_row->triangles = glyph_scene->meshes[0].triangles.size();
            glyph_row->ours = our_bytes(glyph_scene->meshes[0]);
            glyphs.emplace();
            glyph_row->built = build(*glyphs, *glyph_scene, glyph_build_reps(s, n));
        }
    }

    // Renders, all kinds interleaved, after one untimed render of each.
    const RenderSettings packets = render_settings(s, "packets");
    const RenderSettings single = render_settings(s, "single");
    Framebuffer sp;
    Framebuffer ss;
    Framebuffer gp;
    Framebuffer gs;
    std::vector<std::function<Times()>> fns = {
        [&] { return timed_render(spheres, camera, packets, sp); },
        [&] { return timed_render(spheres, camera, single, ss); },
    };
    if (glyph_row) {
        fns.push_back([&] { return timed_render(*glyphs, camera, packets, gp); });
        fns.push_back([&] { return timed_render(*glyphs, camera, single, gs); });
    }
    for (const auto& f : fns) {
        f();
    }
    const auto times = interleaved(fns, s.reps);
    row.packets = times[0];
    row.single = times[1];
    row.covered = covered_share(sp);
    row.id_differences = identity_differences(sp, ss);
    res.spheres.push_back(row);
    if (glyph_row) {
        glyph_row->packets = times[2];
        glyph_row->single = times[3];
        glyph_row->covered = covered_share(gp);
        glyph_row->id_differences = identity_differences(gp, gs);
        glyph_row->same_particle =
            same_particle_share(sp, gp, scene.particles[0],
                                static_cast<std::size_t>(2 * kGlyphTheta * (kGlyphPhi - 2)));
        res.glyphs.push_back(*glyph_row);
    }
}

// ---- tables ----------------------------------------------------------------------------------

double mrays(const Settings& s, const Times& t) {
    return static_cast<double>(s.width) * s.height / t.wall / 1e6;
}

void print_tables(const Settings& s, Results& res) {
    // Rows point at their sphere rows only now that the vector no longer grows.
    for (auto& g : res.glyphs) {
        for (const auto& r : res.spheres) {
            if (r.n == g.n) {
                g.spheres = &r;
            }
        }
    }
    std::printf(
        "\n### Spheres (SPHERE_POINT): build and primary rays at %d x %d\n\n"
        "Interactive quality: one ray per pixel, shaded (two lights, viridis by a scalar), no "
        "shadows; CPU / wall: cores busy on average (2 at most; the framebuffer clear in render() "
        "and small "
        "builds are serial, and another process may hold a core); "
        "Mrays/s = %d x %d / wall time of the whole render() (shading and framebuffer "
        "included). Medians of %d interleaved renders; builds: medians of %d (%d above 2e6 "
        "spheres).\n\n",
        s.width, s.height, s.width, s.height, s.reps, s.reps, std::min(s.reps, 3));
    std::printf(
        "| spheres | r0 | set_scene | of which Embree | build CPU / wall | render packets | "
        "render single | render CPU / wall | Mrays/s packets | Mrays/s single | packets / single | "
        "pixels covered | IDs packets = single |\n");
    std::printf(
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- "
        "|\n");
    for (const auto& r : res.spheres) {
        std::printf(
            "| %s | %.4f | %s | %s | %.2f | %s | %s | %.2f | %.2f | %.2f | %.2fx | %.1f %% | %s "
            "|\n",
            with_commas(r.n).c_str(), static_cast<double>(r.r0),
            fmt_s(r.built.set_scene.wall).c_str(), fmt_s(r.built.embree_build).c_str(),
            r.built.set_scene.cpu / r.built.set_scene.wall, fmt_s(r.packets.wall).c_str(),
            fmt_s(r.single.wall).c_str(), r.packets.cpu / r.packets.wall, mrays(s, r.packets),
            mrays(s, r.single), r.single.wall / r.packets.wall, 100.0 * r.covered,
            r.id_differences == 0 ? "yes"
                                  : (with_commas(r.id_differences) + " pixels differ").c_str());
    }

    std::printf(
        "\n### Memory per sphere\n\n"
        "Ours: the ParticleBatch arrays (float4 centre + radius 16 B, scalar 4 B, 64-bit ID 8 B), "
        "which Embree shares without a copy. Embree's: its memory monitor, bytes held after "
        "set_scene (the hierarchy) and the most it held during the build.\n\n");
    std::printf(
        "| spheres | ours B/sphere | Embree held B/sphere | Embree peak B/sphere | total held "
        "B/sphere | total peak B/sphere | total held MB |\n");
    std::printf("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (const auto& r : res.spheres) {
        const auto& st = r.built.stats;
        std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", with_commas(r.n).c_str(),
                    per(r.ours, r.n), per(st.embree_bytes, r.n), per(st.embree_peak_bytes, r.n),
                    per(r.ours + st.embree_bytes, r.n), per(r.ours + st.embree_peak_bytes, r.n),
                    static_cast<double>(r.ours + st.embree_bytes) / 1e6);
    }

    if (!res.glyphs.empty()) {
        std::printf(
            "\n### Glyph spheres against SPHERE_POINT, the same particles through the same "
            "Embree\n\n"
            "Each particle as a UV sphere of theta and phi resolution %d (vtkSphereSource: %d "
            "vertices, %d triangles, flat facets inscribed in the sphere) in one TriangleMesh, "
            "coloured per triangle by its particle's scalar; same camera, same renderer, same "
            "settings. Triangulating: making the mesh (not in the ratios). Builds: medians of %d "
            "(%d from 10^6 particles); renders: medians of %d, interleaved with the sphere "
            "renders.\n\n",
            kGlyphTheta, kGlyphTheta * (kGlyphPhi - 2) + 2, 2 * kGlyphTheta * (kGlyphPhi - 2),
            s.glyph_reps, glyph_build_reps(s, 1'000'000), s.reps);
        std::printf(
            "| particles | triangles | triangulating | set_scene glyphs | set_scene spheres | "
            "build glyphs / spheres | render packets glyphs | Mrays/s glyphs | render glyphs / "
            "spheres (packets) | render glyphs / spheres (single) | packets / single (glyphs) "
            "|\n");
        std::printf(
            "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
        for (const auto& g : res.glyphs) {
            const SphereRow& r = *g.spheres;
            std::printf("| %s | %s | %s | %s | %s | %.1fx | %s | %.2f | %.2fx | %.2fx | %.2fx |\n",
                        with_commas(g.n).c_str(), with_commas(g.triangles).c_str(),
                        fmt_s(g.triangulating).c_str(), fmt_s(g.built.set_scene.wall).c_str(),
                        fmt_s(r.built.set_scene.wall).c_str(),
                        g.built.set_scene.wall / r.built.set_scene.wall,
                        fmt_s(g.packets.wall).c_str(), mrays(s, g.packets),
                        g.packets.wall / r.packets.wall, g.single.wall / r.single.wall,
                        g.single.wall / g.packets.wall);
        }
        std::printf(
            "\nset_scene includes validating the scene; of it, Embree's part (geometry, including "
            "copying the mesh into Embree's buffers, and the hierarchy):\n\n");
        std::printf(
            "| particles | Embree build glyphs | Embree build spheres | ratio | build CPU / wall "
            "glyphs | spheres |\n");
        std::printf("| ---: | ---: | ---: | ---: | ---: | ---: |\n");
        for (const auto& g : res.glyphs) {
            const SphereRow& r = *g.spheres;
            std::printf("| %s | %s | %s | %.1fx | %.2f | %.2f |\n", with_commas(g.n).c_str(),
                        fmt_s(g.built.embree_build).c_str(), fmt_s(r.built.embree_build).c_str(),
                        g.built.embree_build / r.built.embree_build,
                        g.built.set_scene.cpu / g.built.set_scene.wall,
                        r.built.set_scene.cpu / r.built.set_scene.wall);
        }
        std::printf(
            "\nBytes per particle. Glyphs, ours: the TriangleMesh (vertices 12 B each, triangles "
            "12 B each, a scalar per triangle 4 B); Embree's: its copy of vertices and triangles "
            "and the hierarchy (held), and the build's peak.\n\n");
        std::printf(
            "| particles | glyphs ours | glyphs Embree held | glyphs Embree peak | glyphs total "
            "held | spheres total held | memory glyphs / spheres (held) | (peak) | pixels covered "
            "glyphs / spheres | same particle seen | IDs packets = single (glyphs) |\n");
        std::printf(
            "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n");
        for (const auto& g : res.glyphs) {
            const SphereRow& r = *g.spheres;
            const auto& gs = g.built.stats;
            const auto& ss = r.built.stats;
            const double g_held = per(g.ours + gs.embree_bytes, g.n);
            const double s_held = per(r.ours + ss.embree_bytes, r.n);
            const double g_peak = per(g.ours + gs.embree_peak_bytes, g.n);
            const double s_peak = per(r.ours + ss.embree_peak_bytes, r.n);
            std::printf(
                "| %s | %.0f B | %.0f B | %.0f B | %.0f B (%.2f GB) | %.1f B | %.0fx | %.0fx | "
                "%.1f %% / %.1f %% | %.1f %% | %s |\n",
                with_commas(g.n).c_str(), per(g.ours, g.n), per(gs.embree_bytes, g.n),
                per(gs.embree_peak_bytes, g.n), g_held,
                gb(static_cast<double>(g.ours + gs.embree_bytes)), s_held, g_held / s_held,
                g_peak / s_peak, 100.0 * g.covered, 100.0 * r.covered, 100.0 * g.same_particle,
                g.id_differences == 0 ? "yes"
                                      : (with_commas(g.id_differences) + " pixels differ").c_str());
        }
        std::printf(
            "\nSame particle seen: of the pixels either image covers, the share where the glyph "
            "image shows the same particle as the exact spheres (the facets lie inside the "
            "sphere, so silhouettes shrink and neighbours show through at the edges).\n");
    }
    for (const auto& k : res.skipped) {
        std::printf(
            "\n%s glyph spheres skipped: they would need about %.1f GB (ours plus Embree's peak, "
            "%s) against %.1f GB available (MemAvailable; the limit is 80 %% of it).\n",
            with_commas(k.n).c_str(), gb(k.need_bytes), k.basis.c_str(), gb(k.available_bytes));
    }
    for (const auto& r : res.spheres) {
        if (r.n == 1'000'000) {
            std::printf(
                "\nReference (10^6 random spheres on this machine: build about 0.23 s, about 8 "
                "Mrays/s with plain rtcIntersect1): here set_scene %s (Embree %s), packets %.2f "
                "Mrays/s against single %.2f Mrays/s, both with shading.\n",
                fmt_s(r.built.set_scene.wall).c_str(), fmt_s(r.built.embree_build).c_str(),
                mrays(s, r.packets), mrays(s, r.single));
        }
    }
}

// ---- main ------------------------------------------------------------------------------------

std::vector<std::size_t> parse_sizes(const std::string& list) {
    std::vector<std::size_t> out;
    std::size_t at = 0;
    while (at <= list.size()) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        const std::string item = list.substr(at, comma - at);
        if (!item.empty()) {
            const double v = std::stod(item);
            if (!(v >= 1.0) || v > 1e9) {
                throw std::runtime_error("bad size '" + item + "'");
            }
            out.push_back(static_cast<std::size_t>(std::llround(v)));
        }
        at = comma + 1;
    }
    return out;
}

std::string native_packets() {
    RTCDevice d = rtcNewDevice(nullptr);
    if (d == nullptr) {
        return "?";
    }
    std::string s;
    for (const auto& [size, prop] : {std::pair{4, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED},
                                     std::pair{8, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED},
                                     std::pair{16, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED}}) {
        s += (s.empty() ? "" : ", ") + std::to_string(size) +
             (rtcGetDeviceProperty(d, prop) != 0 ? " yes" : " no");
    }
    rtcReleaseDevice(d);
    return s;
}

int run(int argc, char** argv) {
    Settings s;
    std::string command = "build/release/bench/render_bench";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        command += ' ' + a;
        auto value = [&] { return option_value(argc, argv, i); };
        if (a == "--sizes") {
            s.sizes = parse_sizes(value());
        } else if (a == "--glyphs") {
            s.glyphs = parse_sizes(value());
        } else if (a == "--width") {
            s.width = std::stoi(value());
        } else if (a == "--height") {
            s.height = std::stoi(value());
        } else if (a == "--reps") {
            s.reps = std::max(1, std::stoi(value()));
        } else if (a == "--glyph-reps") {
            s.glyph_reps = std::max(1, std::stoi(value()));
        } else if (a == "--seed") {
            s.seed = std::stoull(value());
        } else {
            std::fprintf(stderr,
                         "usage: render_bench [--sizes 1e5,1e6,4e6] [--glyphs 1e5,1e6,4e6] "
                         "[--width W] [--height H] [--reps R] [--glyph-reps G] [--seed S]\n");
            return 2;
        }
    }
    const auto start = Clock::now();
    std::printf(
        "render_bench: %s; Embree %s (native packets: %s); %u hardware threads, %s; "
        "load average %s at the start; %.1f GB available\n",
        today().c_str(), RTC_VERSION_STRING, native_packets().c_str(),
        std::thread::hardware_concurrency(), proc_field("/proc/cpuinfo", "model name").c_str(),
        first_word_of_file("/proc/loadavg").c_str(),
        gb(kib_field_bytes("/proc/meminfo", "MemAvailable")));
    std::printf(
        "Particles: uniform random centres in a %.1f x %.1f x %.1f box, radii uniform in "
        "[%.1f, 1] x r0, r0 such that the spheres' volumes add up to %.2f of the box (they "
        "overlap: about %.2f of the box is covered); coloured by height through viridis; seed "
        "%llu. "
        "Camera: perspective, 30 degrees, from the front right and %.0f degrees above, fitted "
        "(fit_camera).\n",
        static_cast<double>(kBox.x), static_cast<double>(kBox.y), static_cast<double>(kBox.z),
        kRadiusLo, kSolidFraction, 1.0 - std::exp(-kSolidFraction),
        static_cast<unsigned long long>(s.seed),
        std::atan2(0.6, std::hypot(0.55, 1.0)) * 180.0 / std::numbers::pi);
    std::fflush(stdout);
    Results res;
    for (const std::size_t n : s.sizes) {
        run_size(s, n, res);
    }
    print_tables(s, res);
    std::printf("\nrender_bench: %.0f s in all, load average %s at the end, peak RSS %.2f GB\n",
                seconds_since(start), first_word_of_file("/proc/loadavg").c_str(),
                gb(kib_field_bytes("/proc/self/status", "VmHWM")));
    std::printf("command: %s\n", command.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return granary::bench::run_guarded("render_bench", run, argc, argv);
}
