// `granary grid` as a user runs it (a fresh process: store opened, particles read, fields
// computed, .vdb written) on 10⁶ uniform random spheres (radius 2–3 mm) in a unit box, 10 mm
// voxels, Gaussian width W = 10 mm cut at 3W, against VTK 9.1's vtkPointInterpolator with a
// vtkGaussianKernel of the same width and cut-off on the same voxel centres and OpenVDB 10's
// points::rasterizeTrilinear of the same particles (a trilinear splat), all in the same run; the
// command's CPU time against MercuryCG's figure (../shared/build-notes.md); --time-window 5
// against one step; peak RSS of --steps over 50 steps against 5. Markdown tables on stdout
// (docs/performance.md, "Issue 15: grid"). Not run by CI.
//
//   grid_bench [--dir D] [--particles N] [--walk-particles N] [--walk-steps S] [--reps R]
//              [--vtk-reps R] [--granary PATH] [--only-cli]
//
// The stores are written once under --dir (default /tmp/granary-grid-bench) and reused while
// their generator string matches. The command is build/release/tools/granary/granary, found
// from this program's own place in the build folder unless --granary names it.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_report.h"
#include "bench/bench_timing.h"
#include "bench/grid_breakdown.h"
#include "bench/grid_openvdb_baseline.h"
#include "bench/grid_particles.h"
#include "bench/grid_process.h"
#include "bench/grid_vtk_baseline.h"

namespace fs = std::filesystem;
using namespace granary::bench;

namespace {

constexpr double kVoxel = 0.01;   // m, the 10 mm voxels
constexpr double kWidth = 0.01;   // m, W
constexpr double kCutoff = 3.0;   // C: the kernel reaches 3W
constexpr std::size_t kStep = 2;  // the step gridded: the centre of the 5-step window
constexpr double kMercuryCpu[2] = {61.0, 65.0};  // CPU-s a frame (build notes)

struct Options {
    fs::path dir = "/tmp/granary-grid-bench";
    std::size_t particles = 1'000'000;
    std::size_t walk_particles = 200'000;
    std::size_t walk_steps = 50;
    int reps = 3;
    int vtk_reps = 1;
    fs::path granary;
    fs::path launcher;      // grid_rss_launcher, beside this program
    bool only_cli = false;  // the command alone (for profiling)
};

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--only-cli") {
            o.only_cli = true;
        } else if (a == "--dir") {
            o.dir = option_value(argc, argv, i);
        } else if (a == "--particles") {
            o.particles = std::stoull(option_value(argc, argv, i));
        } else if (a == "--walk-particles") {
            o.walk_particles = std::stoull(option_value(argc, argv, i));
        } else if (a == "--walk-steps") {
            o.walk_steps = std::stoull(option_value(argc, argv, i));
        } else if (a == "--reps") {
            o.reps = std::stoi(option_value(argc, argv, i));
        } else if (a == "--vtk-reps") {
            o.vtk_reps = std::stoi(option_value(argc, argv, i));
        } else if (a == "--granary") {
            o.granary = option_value(argc, argv, i);
        } else {
            throw std::runtime_error("unknown option " + a);
        }
    }
    const auto self = fs::read_symlink("/proc/self/exe");
    if (o.granary.empty()) {
        o.granary = self.parent_path().parent_path() / "tools/granary/granary";
    }
    o.launcher = self.parent_path() / "grid_rss_launcher";
    return o;
}

// One configuration of the command: its arguments after the store, and a name for the tables.
struct GridCase {
    std::string name;
    std::vector<std::string> args;
    bool one_cpu = false;  // pinned to one CPU: TBB runs one thread
};

std::vector<std::string> grid_args(double voxel, double width) {
    return {"--voxel",  fmt::format("{}", voxel),  "--width", fmt::format("{}", width),
            "--cutoff", fmt::format("{}", kCutoff)};
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

// What a run of the command measured and what its --json summary says it made.
struct CliRun {
    ProcessUsage usage;
    std::uint64_t active_voxels = 0;  // of its first file
    std::size_t files = 0;
    // The command's own read / compute / write seconds of its first file, when its --json
    // summary gives them (negative otherwise).
    double read = -1.0, compute = -1.0, write = -1.0;
};

void read_own_seconds(const nlohmann::json& file, CliRun& run) {
    if (!file.contains("seconds") || !file.at("seconds").is_object()) {
        return;
    }
    const auto& s = file.at("seconds");
    run.read = s.value("read", -1.0);
    run.compute = s.value("compute", -1.0);
    run.write = s.value("write", -1.0);
}

// Median wall, CPU and peak RSS of `reps` runs after one that warms the page cache. Each run
// writes into an emptied folder (untimed), so none also frees the last one's files.
CliRun grid_cli(const Options& o, const fs::path& store, const GridCase& c) {
    std::vector<double> wall, cpu, rss;
    CliRun run;
    const auto out = o.dir / "out";
    for (int r = 0; r < o.reps + 1; ++r) {
        fs::remove_all(out);
        fs::create_directories(out);
        const auto args =
            with({"grid", store.string(), "-o", (out / "grid.vdb").string(), "--json"}, c.args);
        run.usage = run_measured(o.launcher.string(), o.granary.string(), args, o.dir / "grid.json",
                                 o.dir / "usage.txt", c.one_cpu);
        if (r > 0) {
            wall.push_back(run.usage.wall);
            cpu.push_back(run.usage.cpu);
            rss.push_back(run.usage.peak_rss_mib);
        }
    }
    run.usage = {median(wall), median(cpu), median(rss)};
    std::ifstream in(o.dir / "grid.json");
    const auto summary = nlohmann::json::parse(in);
    run.files = summary.at("files").size();
    run.active_voxels = summary.at("files").at(0).at("active_voxels").get<std::uint64_t>();
    read_own_seconds(summary.at("files").at(0), run);  // of the last run
    return run;
}

std::string secs(double s) {
    return s < 1.0 ? fmt::format("{:.0f} ms", s * 1e3) : fmt::format("{:.2f} s", s);
}

std::string mib(double m) {
    return fmt::format("{:.0f} MiB", m);
}

}  // namespace

namespace {

// --- The command against VTK's Gaussian interpolation and OpenVDB's trilinear splat ----------

VtkGaussianRun time_vtk(const Options& o, const BaselineParticles& p) {
    std::vector<double> wall, cpu;
    VtkGaussianRun run;
    for (int r = 0; r < o.vtk_reps; ++r) {
        run = vtk_gaussian_interpolation(p, kVoxel, kWidth, kCutoff);
        wall.push_back(run.times.wall);
        cpu.push_back(run.times.cpu);
    }
    run.times = {median(wall), median(cpu)};
    return run;
}

// Medians of `reps` runs after one that warms (the first pays OpenVDB's initialisation).
OpenVdbTrilinearRun time_openvdb(const Options& o, const BaselineParticles& p) {
    std::vector<std::vector<double>> t(6);
    OpenVdbTrilinearRun run;
    for (int r = 0; r < o.reps + 1; ++r) {
        run = openvdb_trilinear(p, kVoxel);
        const Times parts[3] = {run.build, run.mass, run.velocity};
        for (int k = 0; r > 0 && k < 3; ++k) {
            t[2 * k].push_back(parts[k].wall);
            t[2 * k + 1].push_back(parts[k].cpu);
        }
    }
    run.build = {median(t[0]), median(t[1])};
    run.mass = {median(t[2]), median(t[3])};
    run.velocity = {median(t[4]), median(t[5])};
    return run;
}

struct SpeedResults {
    CliRun four_fields;
    CliRun density;
    VtkGaussianRun vtk;
    OpenVdbTrilinearRun vdb;
};

void print_speed_row(const std::string& what, Times t, const std::string& rss,
                     const std::string& voxels, Times vtk) {
    fmt::print("| {} | {} | {} | {} | {} | {:.1f}x | {:.1f}x |\n", what, secs(t.wall), secs(t.cpu),
               rss, voxels, vtk.wall / t.wall, vtk.cpu / t.cpu);
}

void print_speed_table(const Options& o, const SpeedResults& r) {
    fmt::print("### 10^{:.0f} particles, 10 mm voxels, W = 10 mm cut at 3W\n\n",
               std::log10(static_cast<double>(o.particles)));
    fmt::print(
        "| what | time | CPU time | peak RSS | voxels computed | VTK's time / this | VTK's "
        "CPU time / this |\n");
    fmt::print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    const Times vtk = r.vtk.times;
    auto cli_row = [&](const std::string& what, const CliRun& c) {
        print_speed_row(what, {c.usage.wall, c.usage.cpu}, mib(c.usage.peak_rss_mib),
                        with_commas(c.active_voxels) + " active", vtk);
    };
    cli_row("`granary grid`, 4 default fields (6 floats a voxel), fresh process, .vdb written",
            r.four_fields);
    cli_row("`granary grid --fields density`, fresh process, .vdb written", r.density);
    print_speed_row(
        "VTK 9.1 vtkPointInterpolator + vtkGaussianKernel (R = 3W, sharpness "
        "3/√2), one scalar (mass), Update() in process",
        r.vtk.times, "",
        fmt::format("{} ({} reached)", with_commas(r.vtk.voxels), with_commas(r.vtk.valid_voxels)),
        vtk);
    print_speed_row("OpenVDB 10: point index grid + createPointDataGrid + mass, v attributes",
                    r.vdb.build, "", "", vtk);
    print_speed_row(
        "OpenVDB 10: rasterizeTrilinear of the mass (trilinear splat, not a "
        "Gaussian), in process",
        r.vdb.mass, "", with_commas(r.vdb.mass_voxels) + " active", vtk);
    print_speed_row("OpenVDB 10: rasterizeTrilinear of the velocity (Vec3)", r.vdb.velocity, "", "",
                    vtk);
    const Times vdb_all{r.vdb.build.wall + r.vdb.mass.wall + r.vdb.velocity.wall,
                        r.vdb.build.cpu + r.vdb.mass.cpu + r.vdb.velocity.cpu};
    print_speed_row("OpenVDB 10: the three above together", vdb_all, "", "", vtk);
    fmt::print(
        "\nCommand: medians of {} fresh processes after one that warms; VTK: median of "
        "{} ({}); OpenVDB: medians of {}.\n",
        o.reps, o.vtk_reps, vtk_smp_description(), o.reps);
}

SpeedResults speed(const Options& o, const fs::path& store, const BaselineParticles& p) {
    SpeedResults r;
    const auto step = std::vector<std::string>{"--step", std::to_string(kStep)};
    r.four_fields = grid_cli(o, store, {"4 fields", with(grid_args(kVoxel, kWidth), step)});
    r.density =
        grid_cli(o, store,
                 {"density", with(with(grid_args(kVoxel, kWidth), step), {"--fields", "density"})});
    if (o.only_cli) {
        return r;
    }
    r.vtk = time_vtk(o, p);
    r.vdb = time_openvdb(o, p);
    print_speed_table(o, r);
    const double ratio = vtk_gaussian_weight_ratio(kWidth, kCutoff);
    fmt::print(
        "VTK's weight at 2W over its weight at W: {:.6f} (a Gaussian of standard deviation "
        "W: exp(-3/2) = {:.6f}). VTK's interpolated mass summed over the reached voxels: "
        "{:.6g} kg; OpenVDB's splat: {:.6g} kg.\n\n",
        ratio, std::exp(-1.5), r.vtk.sum, r.vdb.mass_sum);
    return r;
}

}  // namespace

namespace {

// --- CPU time against MercuryCG's figure ------------------------------------------------------

// A 1 mm grid over the whole unit box is 10⁹ voxels (more than this machine's memory holds for
// the four fields), so the fine configurations grid a cube of side `side` in the box's middle.
// Their CPU time is scaled to the unit box as fixed + (cube − fixed) × (1 / side³), the fixed
// part (process, store opened, file written) measured with a --box of a single voxel.
struct CpuCase {
    std::string name;
    double voxel = 0.0;
    double width = 0.0;
    double side = 1.0;  // of the gridded cube in the box's middle; 1: the whole box, no --box
};

std::vector<std::string> cpu_case_args(const CpuCase& c) {
    auto args = with(grid_args(c.voxel, c.width), {"--step", std::to_string(kStep)});
    if (c.side < 1.0) {
        const double lo = 0.5 - 0.5 * c.side;
        const double hi = 0.5 + 0.5 * c.side;
        args = with(args, {"--box", fmt::format("{0},{0},{0},{1},{1},{1}", lo, hi)});
    }
    return args;
}

std::string times_less(double r) {
    return r >= 10.0 ? fmt::format("{:.0f}", r) : fmt::format("{:.2f}", r);
}

void print_cpu_row(const std::string& name, const CliRun& r, double scaled) {
    fmt::print("| {} | {} | {} | {} | {} | {:.2f} | {}–{}x |\n", name, with_commas(r.active_voxels),
               secs(r.usage.wall), secs(r.usage.cpu), mib(r.usage.peak_rss_mib), scaled,
               times_less(kMercuryCpu[0] / scaled), times_less(kMercuryCpu[1] / scaled));
}

void cpu_table(const Options& o, const fs::path& store, const CliRun& coarse) {
    constexpr double kSide = 0.2;
    const std::vector<CpuCase> cases = {
        {"1 mm voxels, W = 2.5 mm (half the median diameter, the command's default width)", 0.001,
         0.0025, kSide},
        {"1 mm voxels, W = 1 mm", 0.001, 0.001, kSide},
    };
    const CpuCase single{"", 0.001, 0.0025, 0.0};
    const double fixed = grid_cli(o, store, {"fixed", cpu_case_args(single)}).usage.cpu;
    const double scale = 1.0 / (kSide * kSide * kSide);
    fmt::print(
        "### CPU time a frame against MercuryCG (61–65 CPU-s, one thread, 10^6 particles, "
        "1 mm grid)\n\n");
    fmt::print(
        "| configuration | voxels computed | time | CPU time | peak RSS | CPU-s for the "
        "unit box | MercuryCG's CPU-s / this |\n");
    fmt::print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    print_cpu_row("10 mm voxels, W = 10 mm, the whole box (the table above)", coarse,
                  coarse.usage.cpu);
    // MercuryCG's figure is one thread's: the same run on one CPU, like for like.
    const auto one =
        grid_cli(o, store, {"one thread", cpu_case_args({"", kVoxel, kWidth, 1.0}), true});
    print_cpu_row("10 mm voxels, W = 10 mm, the whole box, one thread (pinned to one CPU)", one,
                  one.usage.cpu);
    for (const auto& c : cases) {
        const auto r = grid_cli(o, store, {c.name, cpu_case_args(c)});
        print_cpu_row(fmt::format("{}, --box: a {:g} m cube in the middle (scaled x{:.0f})", c.name,
                                  c.side, scale),
                      r, fixed + (r.usage.cpu - fixed) * scale);
    }
    fmt::print(
        "\nCPU time is user + system of the command's process (wait4's rusage), all "
        "threads. Fixed part (a --box of one voxel, 1 mm): {:.2f} CPU-s.\n\n",
        fixed);
}

// --- Where the command's time goes --------------------------------------------------------------

std::string own(double s) {
    return s < 0.0 ? std::string("–") : secs(s);
}

void phases_table(const Options& o, const fs::path& store, const CliRun& cli) {
    const auto p = grid_phases(store, kStep, kVoxel, kWidth, kCutoff, o.dir / "phases.vdb", o.reps);
    fmt::print(
        "### Where a step's time goes (10 mm voxels, 4 default fields, {} active "
        "voxels)\n\n",
        with_commas(p.active_voxels));
    fmt::print(
        "| phase | in process, warm: time | CPU time | the command's own --json seconds "
        "(last fresh process) |\n| --- | ---: | ---: | ---: |\n");
    const std::tuple<const char*, Times, double> rows[] = {
        {"store::Store::open", p.open, -1.0},
        {"continuum::load_cg_step (particles read, radii, masses)", p.load, cli.read},
        {"continuum::coarse_grain (TBB, all threads)", p.coarse_grain, cli.compute},
        {"continuum::coarse_grain on one thread (tbb::global_control)", p.coarse_grain_single,
         -1.0},
        {"grid::write_vdb", p.write, cli.write},
    };
    for (const auto& [what, t, command] : rows) {
        fmt::print("| {} | {} | {} | {} |\n", what, secs(t.wall), secs(t.cpu), own(command));
    }
    fmt::print(
        "\nIn process: the calls write_grid_files makes, medians of {} after one that "
        "warms (the process's heap and the store's pages already touched).\n\n",
        o.reps);
}

// --- --time-window K against one step ---------------------------------------------------------

void time_window_table(const Options& o, const fs::path& store) {
    const auto base = with(grid_args(kVoxel, kWidth), {"--step", std::to_string(kStep)});
    std::vector<std::pair<std::size_t, CliRun>> runs;
    for (const std::size_t k : {1, 3, 5}) {
        const auto args = k == 1 ? base : with(base, {"--time-window", std::to_string(k)});
        runs.emplace_back(k, grid_cli(o, store, {fmt::format("K = {}", k), args}));
    }
    fmt::print(
        "### --time-window K against one step (10^6 particles a step, step {}, 4 default "
        "fields, 10 mm voxels)\n\n",
        kStep);
    fmt::print(
        "| K | time | CPU time | peak RSS | active voxels | time / K | (time / K) / time "
        "at K = 1 | (CPU / K) / CPU at K = 1 |\n");
    fmt::print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    const ProcessUsage one = runs.front().second.usage;
    for (const auto& [k, r] : runs) {
        const double per = r.usage.wall / static_cast<double>(k);
        fmt::print("| {} | {} | {} | {} | {} | {} | {:.2f} | {:.2f} |\n", k, secs(r.usage.wall),
                   secs(r.usage.cpu), mib(r.usage.peak_rss_mib), with_commas(r.active_voxels),
                   secs(per), per / one.wall, r.usage.cpu / static_cast<double>(k) / one.cpu);
    }
    fmt::print("\nPeak RSS at K = 5 over K = 3: {:.2f}; over K = 1: {:.2f}.\n\n",
               runs[2].second.usage.peak_rss_mib / runs[1].second.usage.peak_rss_mib,
               runs[2].second.usage.peak_rss_mib / runs[0].second.usage.peak_rss_mib);
}

// --- Peak RSS of --steps over 50 steps against 5 and 20
// ----------------------------------------------

void steps_table(const Options& o, const fs::path& store) {
    const auto base = grid_args(kVoxel, kWidth);
    std::vector<std::pair<std::size_t, CliRun>> runs;
    for (const std::size_t n : {std::size_t{5}, std::size_t{20}, o.walk_steps}) {
        const auto span = fmt::format("0:{}", n - 1);
        runs.emplace_back(n, grid_cli(o, store, {span, with(base, {"--steps", span})}));
    }
    fmt::print(
        "### --steps over {} steps against 5 and 20 ({} particles a step, random walk, 4 default "
        "fields, 10 mm voxels)\n\n",
        o.walk_steps, with_commas(o.walk_particles));
    fmt::print("| steps | files | time | time a step | CPU time | peak RSS |\n");
    fmt::print("| ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (const auto& [n, r] : runs) {
        fmt::print("| {} | {} | {} | {} | {} | {} |\n", n, r.files, secs(r.usage.wall),
                   secs(r.usage.wall / static_cast<double>(n)), secs(r.usage.cpu),
                   mib(r.usage.peak_rss_mib));
    }
    fmt::print(
        "\nPeak RSS over {} steps / over 5: {:.2f}; over {} / over 20: {:.2f} (the store "
        "holds 16 steps a chunk).\n\n",
        o.walk_steps, runs[2].second.usage.peak_rss_mib / runs[0].second.usage.peak_rss_mib,
        o.walk_steps, runs[2].second.usage.peak_rss_mib / runs[1].second.usage.peak_rss_mib);
}

std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("model name", 0) == 0) {
            return line.substr(line.find(':') + 2);
        }
    }
    return "unknown";
}

int run(int argc, char** argv) {
    const auto o = parse(argc, argv);
    const auto start = Clock::now();
    fmt::print("grid_bench: {} cores ({}), load average {:.2f} at the start\n\n",
               std::thread::hardware_concurrency(), cpu_model(), load_average());
    const auto uniform = o.dir / "uniform.granary";
    const auto walk = o.dir / "walk.granary";
    if (ensure_walk_store(uniform, {o.particles, 5, 1})) {
        fmt::print(stderr, "wrote {}\n", uniform.string());
    }
    if (ensure_walk_store(walk, {o.walk_particles, o.walk_steps, 2})) {
        fmt::print(stderr, "wrote {}\n", walk.string());
    }
    const auto particles = read_baseline_particles(uniform, kStep);
    const auto coarse = speed(o, uniform, particles);
    if (o.only_cli) {
        fmt::print("granary grid: {} ({} CPU), --fields density: {}\n",
                   secs(coarse.four_fields.usage.wall), secs(coarse.four_fields.usage.cpu),
                   secs(coarse.density.usage.wall));
        return 0;
    }
    phases_table(o, uniform, coarse.four_fields);
    cpu_table(o, uniform, coarse.four_fields);
    time_window_table(o, uniform);
    steps_table(o, walk);
    fmt::print("grid_bench: {:.0f} s in all, load average {:.2f} at the end\n",
               seconds_since(start), load_average());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return run_guarded("grid_bench", run, argc, argv);
}
