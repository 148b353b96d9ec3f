// The Granary store, each figure against a baseline measured in the same run (markdown tables on
// stdout; docs/performance.md):
//   convert       convert_ensight of a ribbon-blender C-binary run against reading the same
//                 EnSight files (EnsightRun::open + load_into of every step) without writing;
//   rss           peak RSS of converting 10 and 100 steps of the same size (a child process each,
//                 ru_maxrss from wait4), beside a child that only reads the steps;
//   read          Store::read_step of one whole step against fread of its decoded bytes;
//   trajectories  read_trajectories of 1,000 particles over every step against read_step of
//                 every step and picking them out;
//   size          the store's bytes against the EnSight files it was converted from.
// Store options are the defaults (StoreOptions, ConvertOptions). Not run by CI.
//
//   store_bench [--dir D] [--particles N] [--steps S] [--reps R] [--brick-rows B] [--keep]
//               [section ...]
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <malloc.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_report.h"
#include "bench/bench_timing.h"
#include "converters/ensight_to_store.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/store_reader.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

extern char** environ;

namespace fs = std::filesystem;
using namespace granary;

namespace {

using namespace granary::bench;  // Clock, Times, Stopwatch, median, cpu_seconds

struct Settings {
    fs::path dir = fs::temp_directory_path() / "granary-store-bench";
    std::int64_t particles = 1'000'000;  // the large run (convert, read, trajectories)
    int steps = 50;
    int reps = 7;       // repetitions of the fast measurements
    int slow_reps = 3;  // of conversions and whole-run reads
    std::size_t picked = 1000;
    bool keep = false;
    std::set<std::string> sections;
};

Times operator/(Times t, double d) {
    return {t.wall / d, t.cpu / d};
}

double mb(std::uint64_t bytes) {
    return static_cast<double>(bytes) / 1e6;
}

std::string ms(double seconds) {
    char b[32];
    std::snprintf(b, sizeof b, seconds < 0.1 ? "%.2f ms" : "%.1f ms", seconds * 1e3);
    return b;
}

// Copies of a case side by side along x, each with its IDs offset: the ribbon blender holds at
// most 161,455 particles, so the 1,000,000-particle run is eight blenders of 125,000 in a row,
// with the same kinematics and surfaces.
class TiledCase final : public generate::DemCase {
  public:
    TiledCase(std::unique_ptr<generate::DemCase> base, int copies)
        : base_(std::move(base)), copies_(copies) {
        const auto p = base_->particles(0.0);
        id_stride_ = p.id.empty() ? 0 : *std::max_element(p.id.begin(), p.id.end());
        double lo = 1e30;
        double hi = -1e30;
        for (const auto& surface : base_->surfaces(0.0)) {
            for (const auto& n : surface.nodes) {
                lo = std::min(lo, n.x);
                hi = std::max(hi, n.x);
            }
        }
        shift_ = 1.1 * (hi - lo);
    }
    [[nodiscard]] std::string_view name() const override { return base_->name(); }
    [[nodiscard]] std::string description() const override {
        return std::to_string(copies_) + " x " + base_->description().substr(0, 70);
    }
    [[nodiscard]] generate::ParticleState particles(double t) const override {
        const auto p = base_->particles(t);
        generate::ParticleState out;
        out.reserve(p.size() * static_cast<std::size_t>(copies_));
        for (int k = 0; k < copies_; ++k) {
            const glm::dvec3 offset(k * shift_, 0.0, 0.0);
            for (std::size_t i = 0; i < p.size(); ++i) {
                out.push_back(p.id[i] + k * id_stride_, p.position[i] + offset, p.velocity[i],
                              p.angular_velocity[i], p.radius[i], p.material[i]);
            }
        }
        return out;
    }
    [[nodiscard]] std::vector<generate::Surface> surfaces(double t) const override {
        const auto base = base_->surfaces(t);
        std::vector<generate::Surface> out;
        for (int k = 0; k < copies_; ++k) {
            for (auto surface : base) {
                surface.name += '_';
                surface.name += std::to_string(k);
                for (auto& n : surface.nodes) {
                    n.x += k * shift_;
                }
                out.push_back(std::move(surface));
            }
        }
        return out;
    }
    [[nodiscard]] bool surfaces_move() const override { return base_->surfaces_move(); }
    [[nodiscard]] double default_dt() const override { return base_->default_dt(); }

  private:
    std::unique_ptr<generate::DemCase> base_;
    int copies_ = 1;
    std::int32_t id_stride_ = 0;
    double shift_ = 0.0;
};

constexpr std::int64_t kRibbonBlenderMost = 161'455;  // the most the case holds

// How many blenders in a row hold `particles` evenly (1 when one blender does).
std::int64_t ribbon_blender_copies(std::int64_t particles) {
    std::int64_t copies = (particles + kRibbonBlenderMost - 1) / kRibbonBlenderMost;
    while (copies > 1 && particles % copies != 0) {
        ++copies;
    }
    return std::max<std::int64_t>(1, copies);
}

// The ribbon blender with `particles` spheres: one blender, or copies of it in a row.
std::unique_ptr<generate::DemCase> ribbon_blender(std::int64_t particles) {
    const auto copies = ribbon_blender_copies(particles);
    if (copies == 1) {
        return generate::make_case("ribbon-blender", {particles, 1});
    }
    return std::make_unique<TiledCase>(
        generate::make_case("ribbon-blender", {particles / copies, 1}), static_cast<int>(copies));
}

std::string ribbon_blender_name(std::int64_t particles) {
    const auto copies = ribbon_blender_copies(particles);
    return copies == 1 ? "ribbon-blender"
                       : "ribbon-blender x" + std::to_string(copies) + " in a row";
}

fs::path write_case(const fs::path& dir, const generate::DemCase& c, int steps) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    generate::RunOptions o;
    o.steps = steps;
    o.progress = false;
    const auto summary = generate::write_run(c, dir, o);
    return dir / summary.case_file;
}

// A C-binary EnSight Gold run of `case_name` (particles 0: the case's default) in `dir`.
fs::path generate_run(const fs::path& dir, const char* case_name, std::int64_t particles,
                      int steps) {
    return write_case(dir, *generate::make_case(case_name, {particles, 1}), steps);
}

std::uint32_t g_brick_rows = 0;  // --brick-rows, for every conversion of the run

convert::ConvertSummary convert_run(const fs::path& case_file, const fs::path& store,
                                    bool tracks = false) {
    fs::remove_all(store);
    convert::ConvertOptions o;
    o.progress = false;
    o.store.tracks = tracks;
    if (g_brick_rows > 0) {
        o.store.brick_rows = g_brick_rows;
    }
    return convert::convert_ensight(case_file, store, o);
}

// What the converter reads, without writing anything.
void read_all_steps(const fs::path& case_file) {
    const auto run = ensight::EnsightRun::open(case_file);
    ensight::StepData d;
    for (std::size_t s = 0; s < run.step_count(); ++s) {
        run.load_into(s, {}, d);
        benchmark::DoNotOptimize(d.particles->xyz.data());
    }
}

// ---- child processes (peak RSS) --------------------------------------------------------------

// The peak resident set of this process's own address space (VmHWM). Not ru_maxrss from wait4:
// Linux carries the high-water mark of the address space a child replaces at exec into its
// ru_maxrss, and a child of posix_spawn (vfork) replaces its parent's, so that figure would be at
// least the parent's peak.
long peak_rss_kib() {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (f == nullptr) {
        return -1;
    }
    char line[256];
    long kib = -1;
    while (std::fgets(line, sizeof line, f) != nullptr) {
        if (std::strncmp(line, "VmHWM:", 6) == 0) {
            kib = std::strtol(line + 6, nullptr, 10);
        }
    }
    std::fclose(f);
    return kib;
}

struct ChildResult {
    double seconds = 0.0;
    double cpu_seconds = 0.0;  ///< user + system, from wait4
    long peak_rss_kib = 0;
};

// Runs this program again as `store_bench <what> <case> <store> <result file>`.
ChildResult run_child(const std::string& what, const fs::path& case_file, const fs::path& store,
                      const fs::path& result) {
    std::string self = fs::read_symlink("/proc/self/exe").string();
    std::vector<std::string> args = {what, case_file.string(), store.string(), result.string()};
    std::vector<char*> argv = {self.data()};
    for (auto& a : args) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    fs::remove(result);
    const auto start = Clock::now();
    pid_t pid = 0;
    if (posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
        throw std::runtime_error("posix_spawn failed");
    }
    int status = 0;
    rusage usage{};
    if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw std::runtime_error("child " + what + " failed");
    }
    ChildResult r;
    r.seconds = seconds_since(start);
    auto tv = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    r.cpu_seconds = tv(usage.ru_utime) + tv(usage.ru_stime);
    std::FILE* f = std::fopen(result.c_str(), "r");
    if (f == nullptr || std::fscanf(f, "%ld", &r.peak_rss_kib) != 1) {
        throw std::runtime_error("child " + what + " left no result");
    }
    std::fclose(f);
    return r;
}

int child_main(const std::string& what, const fs::path& case_file, const fs::path& store,
               const fs::path& result) {
    if (what == "--child-convert") {
        convert::ConvertOptions o;
        o.progress = false;
        o.replace = true;
        convert::convert_ensight(case_file, store, o);
    } else {
        read_all_steps(case_file);
    }
    std::FILE* f = std::fopen(result.c_str(), "w");
    if (f == nullptr) {
        return 1;
    }
    std::fprintf(f, "%ld\n", peak_rss_kib());
    std::fclose(f);
    return 0;
}

// ---- checks ----------------------------------------------------------------------------------

bool same_bits(const float* a, const float* b, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
        if (std::bit_cast<std::uint32_t>(a[k]) != std::bit_cast<std::uint32_t>(b[k])) {
            return false;
        }
    }
    return true;
}

// Whether the store's step holds exactly the EnSight step's particles, bit for bit.
bool lossless_step(const ensight::EnsightRun& run, const store::Store& st, std::size_t step) {
    const auto d = run.load(step, {false, true, {}, true});
    const auto p = st.read_step(step);
    const auto& m = *d.particles;
    if (p.count() != m.count()) {
        return false;
    }
    const std::size_t n = m.count();
    std::vector<std::pair<std::uint64_t, std::size_t>> a(n);
    std::vector<std::pair<std::uint64_t, std::size_t>> b(n);
    for (std::size_t i = 0; i < n; ++i) {
        a[i] = {static_cast<std::uint64_t>(m.ids[i]), i};
        b[i] = {p.ids[i], i};
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    const auto names = st.attribute_names({});
    std::vector<const std::vector<float>*> file_values;
    std::vector<std::size_t> components;
    for (const auto& name : names) {
        const ensight::VariableData* found = nullptr;
        for (const auto& v : d.variables) {
            if (v.name == name) {
                found = &v;
            }
        }
        if (found == nullptr) {
            return false;
        }
        file_values.push_back(&found->particle_values);
        components.push_back(static_cast<std::size_t>(found->components));
    }
    for (std::size_t k = 0; k < n; ++k) {
        const auto [ia, i] = a[k];
        const auto [ib, j] = b[k];
        if (ia != ib || !same_bits(&m.xyz[3 * i], &p.position[3 * j], 3)) {
            return false;
        }
        for (std::size_t c = 0; c < names.size(); ++c) {
            const auto nc = components[c];
            if (!same_bits(file_values[c]->data() + nc * i, p.attributes[c].data() + nc * j, nc)) {
                return false;
            }
        }
    }
    return true;
}

// ---- the large run ---------------------------------------------------------------------------

struct LargeRun {
    fs::path ensight_dir;
    fs::path case_file;
    fs::path store;
    fs::path tracks_store;  // the same run converted with --tracks (trajectories section)
    std::uint64_t ensight_bytes = 0;
    bool converted = false;
    bool tracks_converted = false;
    std::optional<ChildResult> child_convert;  // `granary convert`'s conditions
    std::uint64_t child_store_bytes = 0;
};

// Generated on first use; converted on first use unless `convert` is false (the convert section
// converts it itself, timed).
LargeRun& large_run(const Settings& s, bool convert = true) {
    static LargeRun run;
    if (run.case_file.empty()) {
        run.ensight_dir = s.dir / "ribbon-large";
        run.store = s.dir / "ribbon-large.granary";
        run.tracks_store = s.dir / "ribbon-large-tracks.granary";
        const auto start = Clock::now();
        run.case_file = write_case(run.ensight_dir, *ribbon_blender(s.particles), s.steps);
        run.ensight_bytes = folder_bytes(run.ensight_dir);
        std::fprintf(stderr, "generated ribbon-blender %lld x %d (%.0f MB) in %.1f s\n",
                     static_cast<long long>(s.particles), s.steps, mb(run.ensight_bytes),
                     seconds_since(start));
    }
    if (convert && !run.converted) {
        const auto start = Clock::now();
        convert_run(run.case_file, run.store);
        run.converted = true;
        std::fprintf(stderr, "converted in %.1f s\n", seconds_since(start));
    }
    return run;
}

// The large run converted with tracks, on first use.
const fs::path& large_run_with_tracks(const Settings& s) {
    auto& run = large_run(s, false);
    if (!run.tracks_converted) {
        const auto start = Clock::now();
        convert_run(run.case_file, run.tracks_store, true);
        run.tracks_converted = true;
        std::fprintf(stderr, "converted with tracks in %.1f s\n", seconds_since(start));
    }
    return run.tracks_store;
}

void section_convert(const Settings& s) {
    auto& run = large_run(s, false);
    read_all_steps(run.case_file);  // page cache warm for both sides
    convert::ConvertSummary summary;
    const auto t = interleaved({[&] {
                                    const Stopwatch watch;
                                    read_all_steps(run.case_file);
                                    return watch.elapsed();
                                },
                                [&] {
                                    fs::remove_all(run.store);  // not timed
                                    const Stopwatch watch;
                                    convert::ConvertOptions o;
                                    o.progress = false;
                                    if (g_brick_rows > 0) {
                                        o.store.brick_rows = g_brick_rows;
                                    }
                                    summary = convert::convert_ensight(run.case_file, run.store, o);
                                    return watch.elapsed();
                                }},
                               s.slow_reps);
    run.converted = true;
    const double items = static_cast<double>(summary.particles_written);
    std::printf(
        "\n### Convert: %s, %s particles x %d steps, C binary, %.1f MB of "
        "EnSight files\n\n",
        ribbon_blender_name(s.particles).c_str(),
        with_commas(static_cast<std::uint64_t>(s.particles)).c_str(), s.steps,
        mb(run.ensight_bytes));
    std::printf(
        "| what | time | CPU time | MB/s of EnSight input | particles x steps / s | "
        "vs read only |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: | ---: |\n");
    const char* names[] = {"read only (EnsightRun::open + load_into of every step)",
                           "convert_ensight (defaults)"};
    for (std::size_t i = 0; i < 2; ++i) {
        std::printf("| %s | %.2f s | %.2f s | %.0f | %.1f M | %.2fx |\n", names[i], t[i].wall,
                    t[i].cpu, mb(run.ensight_bytes) / t[i].wall, items / t[i].wall / 1e6,
                    t[i].wall / t[0].wall);
    }
    // The same in a fresh process with glibc's default heap, as `granary convert` runs it.
    const auto child_store = s.dir / "child-convert.granary";
    const auto c = run_child("--child-convert", run.case_file, child_store, s.dir / "child-result");
    run.child_convert = c;
    run.child_store_bytes = folder_bytes(child_store);
    fs::remove_all(child_store);
    std::printf(
        "| convert_ensight in a child process, default heap (as granary convert), 1 run "
        "| %.2f s | %.2f s | %.0f | %.1f M | %.2fx |\n",
        c.seconds, c.cpu_seconds, mb(run.ensight_bytes) / c.seconds, items / c.seconds / 1e6,
        c.seconds / t[0].wall);
    std::printf(
        "\nstore: %.1f MB written (%.3f of the decoded %.1f MB, %.3f of the EnSight "
        "input), %zu chunks; medians of %d\n",
        mb(summary.stored_bytes),
        static_cast<double>(summary.stored_bytes) / static_cast<double>(summary.raw_bytes),
        mb(summary.raw_bytes),
        static_cast<double>(summary.stored_bytes) / static_cast<double>(run.ensight_bytes),
        summary.chunks_written, s.slow_reps);
}

void section_rss(const Settings& s) {
    std::printf("\n### Peak RSS (VmHWM) of a child process: ribbon-blender, C binary\n\n");
    std::printf(
        "| particles | steps | EnSight MB | read only: peak RSS | convert: peak RSS | convert "
        "time | store MB |\n");
    std::printf("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    const auto result = s.dir / "child-result";
    auto row = [&](std::uint64_t particles, int steps, const fs::path& case_file,
                   const fs::path& ensight_dir, const fs::path& store,
                   const std::optional<ChildResult>& converted, std::uint64_t store_bytes) {
        read_all_steps(case_file);  // page cache warm
        const auto reader = run_child("--child-read", case_file, store, result);
        const auto converter =
            converted ? *converted : run_child("--child-convert", case_file, store, result);
        std::printf("| %s | %d | %.1f | %.0f MiB | %.0f MiB | %.2f s | %.1f |\n",
                    with_commas(particles).c_str(), steps, mb(folder_bytes(ensight_dir)),
                    static_cast<double>(reader.peak_rss_kib) / 1024.0,
                    static_cast<double>(converter.peak_rss_kib) / 1024.0, converter.seconds,
                    mb(converted ? store_bytes : folder_bytes(store)));
    };
    for (const int steps : {10, 50, 100}) {
        const auto dir = s.dir / ("rss-" + std::to_string(steps));
        const auto store = s.dir / ("rss-" + std::to_string(steps) + ".granary");
        row(100'000, steps, generate_run(dir, "ribbon-blender", 100'000, steps), dir, store,
            std::nullopt, 0);
        if (!s.keep) {
            fs::remove_all(dir);
            fs::remove_all(store);
        }
    }
    // The large run, converted into a store of its own.
    auto& big = large_run(s, false);
    const auto store = s.dir / "rss-large.granary";
    row(static_cast<std::uint64_t>(s.particles), s.steps, big.case_file, big.ensight_dir, store,
        big.child_convert, big.child_store_bytes);
    fs::remove_all(store);
}

void section_read(const Settings& s) {
    auto& run = large_run(s);
    const auto st = store::Store::open(run.store);
    const auto& m = st.manifest();
    const auto names = st.attribute_names({});
    // The decoded step as plain files, one per column, for the raw floor.
    const auto raw_dir = s.dir / "raw-step";
    fs::remove_all(raw_dir);
    fs::create_directories(raw_dir);
    std::vector<fs::path> raw_files;
    std::uint64_t raw_bytes = 0;
    {
        const auto p = st.read_step(0);
        auto put = [&](const void* data, std::size_t bytes) {
            raw_files.push_back(raw_dir / std::to_string(raw_files.size()));
            std::FILE* f = std::fopen(raw_files.back().c_str(), "wb");
            std::fwrite(data, 1, bytes, f);
            std::fclose(f);
            raw_bytes += bytes;
        };
        put(p.ids.data(), p.ids.size() * sizeof(std::uint64_t));
        put(p.position.data(), p.position.size() * sizeof(float));
        for (const auto& a : p.attributes) {
            put(a.data(), a.size() * sizeof(float));
        }
    }
    const std::size_t particles = m.steps[0].particles;
    auto raw_read = [&] {
        const Stopwatch watch;
        std::vector<std::unique_ptr<char[]>> buffers;
        for (const auto& path : raw_files) {
            const auto size = fs::file_size(path);
            buffers.emplace_back(new char[size]);
            std::FILE* f = std::fopen(path.c_str(), "rb");
            benchmark::DoNotOptimize(std::fread(buffers.back().get(), 1, size, f));
            std::fclose(f);
            benchmark::ClobberMemory();
        }
        return watch.elapsed();
    };
    // The same bytes read by two threads (each file in halves, pread into fresh buffers): the
    // store decodes on both cores, so this is the floor it is fair to hold it to as well.
    auto raw_read_two_threads = [&] {
        const Stopwatch watch;
        std::vector<std::unique_ptr<char[]>> buffers;
        std::vector<std::pair<int, std::size_t>> files;
        for (const auto& path : raw_files) {
            const auto size = static_cast<std::size_t>(fs::file_size(path));
            buffers.emplace_back(new char[size]);
            files.emplace_back(::open(path.c_str(), O_RDONLY), size);
        }
        auto read_half = [&](std::size_t half) {
            for (std::size_t f = 0; f < files.size(); ++f) {
                const auto [fd, size] = files[f];
                const std::size_t begin = half == 0 ? 0 : size / 2;
                const std::size_t end = half == 0 ? size / 2 : size;
                for (std::size_t at = begin; at < end;) {
                    const auto n =
                        ::pread(fd, buffers[f].get() + at, end - at, static_cast<off_t>(at));
                    if (n <= 0) {
                        throw std::runtime_error("pread failed");
                    }
                    at += static_cast<std::size_t>(n);
                }
            }
        };
        std::thread other(read_half, 1);
        read_half(0);
        other.join();
        for (const auto& [fd, size] : files) {
            ::close(fd);
        }
        benchmark::ClobberMemory();
        return watch.elapsed();
    };
    auto check = [&](const store::ParticleStep& p) {
        if (p.count() != particles) {
            throw std::runtime_error("read_step returned the wrong particle count");
        }
    };
    // Reading any step of another chunk with a box that meets nothing decodes that chunk's ID
    // index (the store caches one), so the next read of this chunk must decode its own again.
    const std::size_t other_chunk_step = m.chunks.size() > 1 ? m.chunks[1].first_step : 0;
    const store::Box nowhere = {1e30, 1e30, 1e30, 1e30, 1e30, 1e30};
    auto first_of_chunk = [&] {
        (void)st.read_step(other_chunk_step, {"position"}, nowhere);
        const Stopwatch watch;
        const auto p = st.read_step(0);
        const auto t = watch.elapsed();
        check(p);
        return t;
    };
    auto later_in_chunk = [&] {
        (void)st.read_step(2, {"position"}, nowhere);  // chunk 0's index cached
        const Stopwatch watch;
        const auto p = st.read_step(1);
        const auto t = watch.elapsed();
        check(p);
        return t;
    };
    // As a viewer or converter steps through a run: into the same ParticleStep each time.
    store::ParticleStep reused;
    auto later_into = [&] {
        (void)st.read_step(2, {"position"}, nowhere);  // chunk 0's index cached
        const Stopwatch watch;
        st.read_step_into(1, {}, std::nullopt, reused);
        const auto t = watch.elapsed();
        check(reused);
        return t;
    };
    auto first_of_chunk_into = [&] {
        (void)st.read_step(other_chunk_step, {"position"}, nowhere);
        const Stopwatch watch;
        st.read_step_into(0, {}, std::nullopt, reused);
        const auto t = watch.elapsed();
        check(reused);
        return t;
    };
    auto open_and_read = [&] {
        const Stopwatch watch;
        const auto fresh = store::Store::open(run.store);
        const auto p = fresh.read_step(0);
        const auto t = watch.elapsed();
        check(p);
        return t;
    };
    const std::size_t S = st.step_count();
    auto sequence = [&] {
        const Stopwatch watch;
        for (std::size_t step = 0; step < S; ++step) {
            const auto p = st.read_step(step);
            benchmark::DoNotOptimize(p.position.data());
        }
        return watch.elapsed() / static_cast<double>(S);
    };
    for (int i = 0; i < 2; ++i) {  // warm
        raw_read();
        first_of_chunk();
        later_in_chunk();
    }
    const auto t =
        interleaved({raw_read, first_of_chunk, later_in_chunk, open_and_read, later_into}, s.reps);
    auto sequence_into = [&] {
        const Stopwatch watch;
        for (std::size_t step = 0; step < S; ++step) {
            st.read_step_into(step, {}, std::nullopt, reused);
            benchmark::DoNotOptimize(reused.position.data());
        }
        return watch.elapsed() / static_cast<double>(S);
    };
    const auto t_seq = interleaved({sequence}, s.slow_reps)[0];
    const auto t_seq_into = interleaved({sequence_into}, s.slow_reps)[0];
    // The same on a store just opened (the files in the page cache; no block hashed yet).
    auto sequence_into_fresh = [&] {
        const auto fresh = store::Store::open(run.store);
        store::ParticleStep q;
        const Stopwatch watch;
        for (std::size_t step = 0; step < S; ++step) {
            fresh.read_step_into(step, {}, std::nullopt, q);
            benchmark::DoNotOptimize(q.position.data());
        }
        return watch.elapsed() / static_cast<double>(S);
    };
    const auto t_seq_fresh = interleaved({sequence_into_fresh}, s.slow_reps)[0];
    const auto t_first_into = interleaved({raw_read, first_of_chunk_into}, s.reps)[1];
    const auto t_raw2 = interleaved({raw_read, raw_read_two_threads}, s.reps)[1];
    std::printf("\n### Loading one step: %s particles, all %zu attributes, %.1f MB decoded\n\n",
                with_commas(particles).c_str(), names.size() + 1, mb(raw_bytes));
    std::printf(
        "| read | time | CPU time | MB/s decoded | particles/s | vs raw | goal <= 1.5x |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: | ---: | --- |\n");
    auto row = [&](const char* what, Times times, bool goal) {
        const double ratio = times.wall / t[0].wall;
        std::printf("| %s | %s | %s | %.0f | %.0f M | %.2fx | %s |\n", what, ms(times.wall).c_str(),
                    ms(times.cpu).c_str(), mb(raw_bytes) / times.wall,
                    static_cast<double>(particles) / times.wall / 1e6, ratio,
                    !goal          ? ""
                    : ratio <= 1.5 ? "met"
                                   : "not met");
    };
    row("raw: fread of the same bytes (one file per column) into fresh buffers", t[0], false);
    row("raw, two threads: pread of each file's halves into fresh buffers", t_raw2, false);
    row("read_step, first step of a chunk (ID index decoded)", t[1], true);
    row("read_step, later step of the chunk (ID index cached)", t[2], true);
    row("Store::open + read_step(0)", t[3], false);
    row("read_step_into, first step of a chunk (ID index decoded), arrays reused", t_first_into,
        true);
    row("read_step_into, later step of the chunk, arrays reused", t[4], true);
    char what[96];
    std::snprintf(what, sizeof what, "read_step of steps 0..%zu in order, per step", S - 1);
    row(what, t_seq, true);
    std::snprintf(what, sizeof what, "read_step_into of steps 0..%zu in order, per step", S - 1);
    row(what, t_seq_into, true);
    std::snprintf(what, sizeof what,
                  "the same, first pass after Store::open (every block hashed), per step");
    row(what, t_seq_fresh, true);
    std::printf("\nMedians of %d (the sequence: of %d).\n", s.reps, s.slow_reps);
    fs::remove_all(raw_dir);
}

// The bricks that hold `ids`, per chunk (rows from the first step of each chunk; valid when
// every row of the chunk is present there, as in the ribbon blender).
double bricks_per_chunk(const store::Store& st, const std::vector<std::uint64_t>& ids,
                        std::size_t& total_bricks) {
    const auto& m = st.manifest();
    double sum = 0.0;
    total_bricks = 0;
    for (const auto& c : m.chunks) {
        const auto p = st.read_step(c.first_step, {"position"});
        if (p.count() != c.rows) {
            return -1.0;
        }
        std::set<std::size_t> bricks;
        for (std::size_t r = 0; r < p.count(); ++r) {
            if (std::binary_search(ids.begin(), ids.end(), p.ids[r])) {
                bricks.insert(r / m.brick_rows);
            }
        }
        sum += static_cast<double>(bricks.size());
        total_bricks = (c.rows + m.brick_rows - 1) / m.brick_rows;
    }
    return sum / static_cast<double>(m.chunks.size());
}

void section_trajectories(const Settings& s) {
    auto& run = large_run(s);
    const auto chooser = store::Store::open(run.store);  // picks the particles
    const std::size_t S = chooser.step_count();
    const auto all_ids = chooser.particle_ids(0, S - 1);
    // (a) at random among all IDs, seeded.
    std::vector<std::uint64_t> random_ids;
    std::mt19937_64 rng(2026);
    std::sample(all_ids.begin(), all_ids.end(), std::back_inserter(random_ids), s.picked, rng);
    std::sort(random_ids.begin(), random_ids.end());
    // (b) the nearest to the centre of step 0's bounds (a compact set, as --select box gives).
    std::vector<std::uint64_t> near_ids;
    {
        const auto p = chooser.read_step(0, {"position"});
        const auto& b = *chooser.manifest().steps[0].bounds;
        const std::array<double, 3> centre = {(b[0] + b[3]) / 2, (b[1] + b[4]) / 2,
                                              (b[2] + b[5]) / 2};
        std::vector<std::pair<double, std::uint64_t>> d(p.count());
        for (std::size_t i = 0; i < p.count(); ++i) {
            double d2 = 0.0;
            for (std::size_t a = 0; a < 3; ++a) {
                const double x = static_cast<double>(p.position[3 * i + a]) - centre[a];
                d2 += x * x;
            }
            d[i] = {d2, p.ids[i]};
        }
        const auto k = std::min(s.picked, d.size());
        std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
        for (std::size_t i = 0; i < k; ++i) {
            near_ids.push_back(d[i].second);
        }
        std::sort(near_ids.begin(), near_ids.end());
    }
    std::printf("\n### Trajectories of %zu particles over %zu steps of a %s-particle run\n\n",
                s.picked, S, with_commas(all_ids.size()).c_str());
    std::printf(
        "| store | selection | attributes | bricks read per step | read_trajectories (CPU) | "
        "read_step_into of every step + pick (CPU) | speed-up | goal >= 20x |\n");
    std::printf("| --- | --- | --- | ---: | ---: | ---: | ---: | --- |\n");
    const std::uint64_t max_id = all_ids.back();
    const fs::path default_store = run.store;
    for (const bool with_tracks : {false, true}) {
        const auto store_path = with_tracks ? large_run_with_tracks(s) : default_store;
        const auto st = store::Store::open(store_path);
        const char* store_name = with_tracks ? "--tracks" : "default";
        for (const bool all_attributes : {true, false}) {
            const std::vector<std::string> attributes =
                all_attributes ? std::vector<std::string>{} : std::vector<std::string>{"position"};
            const auto names = st.attribute_names(attributes);
            std::vector<std::size_t> comps;
            comps.reserve(names.size());
            for (const auto& n : names) {
                comps.push_back(static_cast<std::size_t>(st.manifest().attribute(n)->components));
            }
            for (const auto* ids : {&random_ids, &near_ids}) {
                // The baseline: every step read (the same attributes, into arrays reused from step
                // to step: the fastest way the store offers) and the particles picked out into the
                // same particle-major layout.
                store::Trajectories picked;
                store::ParticleStep p;
                const store::Store* from = &st;  // the store read; a fresh one for "first" rows
                auto read_and_pick = [&] {
                    const Stopwatch watch;
                    std::vector<std::int32_t> slot(max_id + 1, -1);
                    for (std::size_t k = 0; k < ids->size(); ++k) {
                        slot[(*ids)[k]] = static_cast<std::int32_t>(k);
                    }
                    const std::size_t P = ids->size();
                    picked = {};
                    picked.steps = S;
                    picked.present.assign(P * S, 0);
                    picked.position.assign(P * S * 3, 0.0f);
                    picked.attributes.resize(names.size());
                    for (std::size_t a = 0; a < names.size(); ++a) {
                        picked.attributes[a].assign(P * S * comps[a], 0.0f);
                    }
                    for (std::size_t step = 0; step < S; ++step) {
                        from->read_step_into(step, attributes, std::nullopt, p);
                        for (std::size_t i = 0; i < p.count(); ++i) {
                            const auto id = p.ids[i];
                            if (id > max_id || slot[id] < 0) {
                                continue;
                            }
                            const std::size_t at =
                                picked.at(static_cast<std::size_t>(slot[id]), step);
                            picked.present[at] = 1;
                            std::copy_n(&p.position[3 * i], 3, &picked.position[3 * at]);
                            for (std::size_t a = 0; a < names.size(); ++a) {
                                std::copy_n(&p.attributes[a][comps[a] * i], comps[a],
                                            &picked.attributes[a][comps[a] * at]);
                            }
                        }
                    }
                    return watch.elapsed();
                };
                store::Trajectories got;
                auto trajectories = [&] {
                    const Stopwatch watch;
                    got = from->read_trajectories(*ids, 0, S - 1, attributes);
                    return watch.elapsed();
                };
                // The first query after Store::open (the files in the page cache, the store's own
                // state fresh: no block hashed yet, no page of the chunks mapped), as a command
                // line run pays it; medians of 3, each side on a store of its own.
                auto first_after_open = [&](const std::function<Times()>& body) {
                    std::vector<Times> t;
                    for (int r = 0; r < 3; ++r) {
                        const auto fresh = store::Store::open(store_path);
                        from = &fresh;
                        t.push_back(body());
                        from = &st;
                    }
                    std::sort(t.begin(), t.end(),
                              [](const Times& a, const Times& b) { return a.wall < b.wall; });
                    return t[1];
                };
                const auto t_traj_first = first_after_open(trajectories);
                const auto t_base_first = first_after_open(read_and_pick);
                trajectories();  // warm
                const auto t_traj = interleaved({trajectories}, s.reps)[0];
                const auto t_base = interleaved({read_and_pick}, s.slow_reps)[0];
                if (got.present != picked.present || got.position != picked.position ||
                    got.attributes != picked.attributes) {
                    throw std::runtime_error("read_trajectories differs from read_step + pick");
                }
                std::size_t total_bricks = 0;
                const double bricks = bricks_per_chunk(st, *ids, total_bricks);
                const double speedup = t_base.wall / t_traj.wall;
                std::printf(
                    "| %s | %s | %s | %.0f of %zu | %s (%s) | %s (%s) | %.1fx | %s |\n", store_name,
                    ids == &random_ids ? "(a) random, seeded" : "(b) nearest to a point",
                    all_attributes ? "all (position + 4)" : "position", bricks, total_bricks,
                    ms(t_traj.wall).c_str(), ms(t_traj.cpu).c_str(), ms(t_base.wall).c_str(),
                    ms(t_base.cpu).c_str(), speedup, speedup >= 20.0 ? "met" : "not met");
                const double first_speedup = t_base_first.wall / t_traj_first.wall;
                std::printf(
                    "| %s | %s, first query after Store::open | %s | | %s (%s) | %s (%s) | %.1fx | "
                    "%s "
                    "|\n",
                    store_name,
                    ids == &random_ids ? "(a) random, seeded" : "(b) nearest to a point",
                    all_attributes ? "all (position + 4)" : "position",
                    ms(t_traj_first.wall).c_str(), ms(t_traj_first.cpu).c_str(),
                    ms(t_base_first.wall).c_str(), ms(t_base_first.cpu).c_str(), first_speedup,
                    first_speedup >= 20.0 ? "met" : "not met");
            }
        }
    }
    std::printf(
        "\nread_trajectories gave exactly the values picked from read_step, every "
        "particle and step. Medians of %d (read_trajectories) and %d (the baseline).\n",
        s.reps, s.slow_reps);
}

void section_size(const Settings& s) {
    struct Case {
        const char* name;
        std::int64_t particles;
    };
    std::printf("\n### Store size against the EnSight C-binary files (%d steps, defaults)\n\n",
                s.steps);
    std::printf(
        "| run | particles | EnSight MB | store MB | store / EnSight | goal <= 0.6x | "
        "lossless |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: | --- | --- |\n");
    auto row = [&](const std::string& name, std::uint64_t particles, const fs::path& case_file,
                   const fs::path& ensight_dir, const fs::path& store_path, bool every_step) {
        const auto e = folder_bytes(ensight_dir);
        const auto g = folder_bytes(store_path);
        const auto run = ensight::EnsightRun::open(case_file);
        const auto st = store::Store::open(store_path);
        bool same = true;
        const std::size_t S = st.step_count();
        for (std::size_t step = 0; step < S; ++step) {
            if (every_step || step == 0 || step == S / 2 || step + 1 == S) {
                same = same && lossless_step(run, st, step);
            }
        }
        const double ratio = static_cast<double>(g) / static_cast<double>(e);
        std::printf("| %s | %s | %.1f | %.1f | %.3f | %s | %s |\n", name.c_str(),
                    with_commas(particles).c_str(), mb(e), mb(g), ratio,
                    ratio <= 0.6 ? "met" : "not met",
                    !same        ? "NO"
                    : every_step ? "yes (every step)"
                                 : "yes (steps 0, S/2, S-1)");
    };
    for (const Case c : {Case{"ribbon-blender", 0}, Case{"conveyor", 0}, Case{"spouted-bed", 0}}) {
        const auto dir = s.dir / (std::string("size-") + c.name);
        const auto store_path = s.dir / (std::string("size-") + c.name + ".granary");
        const auto case_file = generate_run(dir, c.name, c.particles, s.steps);
        const auto summary = convert_run(case_file, store_path);
        const auto particles = summary.particles_written / summary.steps_written;
        row(c.name, particles, case_file, dir, store_path, true);
        if (!s.keep) {
            fs::remove_all(dir);
            fs::remove_all(store_path);
        }
    }
    auto& big = large_run(s);
    row(ribbon_blender_name(s.particles), static_cast<std::uint64_t>(s.particles), big.case_file,
        big.ensight_dir, big.store, false);
    // With the particle-major copy for trajectories (not the default; the goal is the default's).
    row(ribbon_blender_name(s.particles) + ", convert --tracks",
        static_cast<std::uint64_t>(s.particles), big.case_file, big.ensight_dir,
        large_run_with_tracks(s), false);
}

// The load average as text for the report.
std::string load_text() {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", load_average());
    return b;
}

}  // namespace

int run_benchmarks(int argc, char** argv) {
    if (argc == 5 && std::string(argv[1]).rfind("--child-", 0) == 0) {
        return child_main(argv[1], argv[2], argv[3], argv[4]);
    }
    Settings s;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&] { return option_value(argc, argv, i); };
        if (a == "--dir") {
            s.dir = value();
        } else if (a == "--particles") {
            s.particles = std::stoll(value());
        } else if (a == "--steps") {
            s.steps = std::stoi(value());
        } else if (a == "--reps") {
            s.reps = std::stoi(value());
        } else if (a == "--brick-rows") {
            g_brick_rows = static_cast<std::uint32_t>(std::stoul(value()));
        } else if (a == "--keep") {
            s.keep = true;
        } else if (a == "convert" || a == "rss" || a == "read" || a == "trajectories" ||
                   a == "size") {
            s.sections.insert(a);
        } else {
            std::fprintf(
                stderr,
                "usage: store_bench [--dir D] [--particles N] [--steps S] [--reps R] "
                "[--brick-rows B] [--keep] [convert] [rss] [read] [trajectories] [size]\n");
            return 2;
        }
    }
    // Freed memory stays in the process, so every reader gets the same warm heap
    // (bench/ensight_read_bench.cpp explains why).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    fs::create_directories(s.dir);
    const auto start = Clock::now();
    std::printf("store_bench: %u hardware threads, load average %s at the start\n",
                std::thread::hardware_concurrency(), load_text().c_str());
    auto wanted = [&](const char* name) { return s.sections.empty() || s.sections.count(name); };
    if (wanted("convert")) {
        section_convert(s);
    }
    if (wanted("rss")) {
        section_rss(s);
    }
    if (wanted("read")) {
        section_read(s);
    }
    if (wanted("trajectories")) {
        section_trajectories(s);
    }
    if (wanted("size")) {
        section_size(s);
    }
    if (!s.keep) {
        fs::remove_all(s.dir);
    }
    std::printf("\nstore_bench: %.0f s in all, load average %s at the end\n", seconds_since(start),
                load_text().c_str());
    return 0;
}

int main(int argc, char** argv) {
    return granary::bench::run_guarded("store_bench", run_benchmarks, argc, argv);
}
