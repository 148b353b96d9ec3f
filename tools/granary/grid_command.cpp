// `granary grid`: coarse-grained continuum fields of store steps as OpenVDB files
// (docs/continuum.md).
#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/progress.h"
#include "filters/continuum/grid_files.h"
#include "tools/granary/cli_values.h"
#include "tools/granary/command_table.h"

namespace granary::cli {
namespace {

struct GridOptions {
    std::string store;
    std::optional<std::size_t> step;
    std::string steps;
    std::size_t every = 1;
    double voxel = 0.0;
    double width = 0.0;
    double cutoff = 3.0;
    std::string fields = "solid_fraction,density,velocity,granular_temperature";
    std::size_t time_window = 1;
    std::string box;
    bool conserve = false;
    double particle_density = 2500.0;
    std::vector<std::string> fluid;
    std::string output;
    bool json = false;
    bool quiet = false;
};

std::vector<std::pair<std::size_t, std::string>> outputs(const GridOptions& o,
                                                         const store::Store& store) {
    if (store.step_count() == 0) {
        throw ValueError(fmt::format("'{}' has no steps", o.store));
    }
    if (std::filesystem::path(o.output).extension() != ".vdb") {
        throw ValueError(fmt::format("-o '{}': write a .vdb file", o.output));
    }
    if (o.steps.empty()) {
        const std::size_t step = o.step.value_or(0);
        if (step >= store.step_count()) {
            throw ValueError(fmt::format("--step {} is out of range: the store has {} steps", step,
                                         store.step_count()));
        }
        return {{step, o.output}};
    }
    const auto [first, last] = parse_step_span(o.steps).within(store.step_count());
    std::vector<std::pair<std::size_t, std::string>> out;
    for (std::size_t s = first; s <= last; s += o.every) {
        out.emplace_back(s, sequence_path(o.output, s));
    }
    return out;
}

continuum::GridRunRequest plan(const GridOptions& o, const store::Store& store) {
    continuum::GridRunRequest r;
    r.outputs = outputs(o, store);
    r.fields = continuum::parse_fields(o.fields);
    r.settings.kernel.width =
        o.width > 0.0 ? o.width : continuum::default_width(store, r.outputs.front().first);
    r.settings.kernel.cutoff = o.cutoff;
    r.settings.voxel_size = o.voxel > 0.0 ? o.voxel : r.settings.kernel.width;
    r.settings.conserve = o.conserve;
    if (!o.box.empty()) {
        r.settings.box = parse_box(o.box, "--box");
    }
    r.time_window = o.time_window;
    r.particle_density = o.particle_density;
    r.fluid_parts = o.fluid;
    return r;
}

nlohmann::json summary_json(const continuum::GridRunRequest& r,
                            const std::vector<continuum::GridFileSummary>& files, double seconds) {
    auto list = nlohmann::json::array();
    for (const auto& f : files) {
        list.push_back({{"step", f.step},
                        {"time", f.time},
                        {"file", f.file},
                        {"time_window", {f.first_step, f.last_step}},
                        {"particles", f.particles},
                        {"active_voxels", f.active_voxels},
                        {"leaves", f.leaves},
                        {"grids", f.grids},
                        {"seconds",
                         {{"read", f.read_seconds},
                          {"compute", f.compute_seconds},
                          {"write", f.write_seconds}}}});
    }
    return {{"voxel_size", r.settings.voxel_size},
            {"width", r.settings.kernel.width},
            {"cutoff", r.settings.kernel.cutoff},
            {"conserve", r.settings.conserve},
            {"time_window", r.time_window},
            {"files", list},
            {"seconds", seconds}};
}

void print_summary(const continuum::GridRunRequest& r,
                   const std::vector<continuum::GridFileSummary>& files, double seconds) {
    for (const auto& f : files) {
        fmt::print("{}: step {} (t = {:g} s{}), {} particles, {} active voxels, grids {}\n", f.file,
                   f.step, f.time,
                   f.first_step == f.last_step
                       ? std::string{}
                       : fmt::format(", averaged over steps {}–{}", f.first_step, f.last_step),
                   f.particles, f.active_voxels, fmt::join(f.grids, ", "));
    }
    fmt::print("voxel {:g} m, Gaussian width {:g} m cut at {:g} widths{}; {:.2f} s\n",
               r.settings.voxel_size, r.settings.kernel.width, r.settings.kernel.cutoff,
               r.settings.conserve ? ", mass-conserving weights" : "", seconds);
}

int run_grid(const GridOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const auto store = store::Store::open(o.store);
    const auto request = plan(o, store);
    const std::size_t window = std::min(request.time_window, store.step_count());
    ProgressBar bar("grid", request.outputs.size() * window, !o.quiet && !o.json);
    const auto files = continuum::write_grid_files(store, request, [&] { bar.advance(); });
    bar.finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.json) {
        fmt::print("{}\n", summary_json(request, files, seconds).dump(2));
    } else if (!o.quiet) {
        print_summary(request, files, seconds);
    }
    return kOk;
}

}  // namespace

Action setup_grid(CLI::App& app) {
    auto o = std::make_shared<GridOptions>();
    app.add_option("store", o->store, "The Granary store")->required();
    auto* step = app.add_option("--step", o->step, "The step to coarse-grain (default 0)");
    app.add_option("--steps", o->steps, "Steps FIRST:LAST, one file OUT_0012.vdb each")
        ->excludes(step);
    app.add_option("--every", o->every, "Every N-th step of --steps")->check(CLI::PositiveNumber);
    app.add_option("--voxel", o->voxel, "Voxel size H in m (default: the width)")
        ->check(CLI::PositiveNumber);
    app.add_option("--width", o->width,
                   "Gaussian kernel standard deviation W in m (default: half the median "
                   "particle diameter)")
        ->check(CLI::PositiveNumber);
    app.add_option("--cutoff", o->cutoff, "Kernel cut-off C in widths (default 3)")
        ->check(CLI::PositiveNumber);
    app.add_option("--fields", o->fields,
                   "Comma-separated: number_density, density, solid_fraction, momentum, "
                   "velocity, granular_temperature, kinetic_stress, kinetic_pressure, "
                   "angular_velocity, mean:ATTR (default "
                   "solid_fraction,density,velocity,granular_temperature)");
    app.add_option("--time-window", o->time_window,
                   "Average the fields over K consecutive steps centred on each output step")
        ->check(CLI::PositiveNumber);
    app.add_option("--box", o->box, "Only voxels inside x0,y0,z0,x1,y1,z1");
    app.add_flag("--conserve", o->conserve,
                 "Renormalise each particle's weights over its voxels (discrete sums conserve "
                 "mass exactly)");
    app.add_option("--particle-density", o->particle_density,
                   "Grain density in kg/m³ when the store has no mass attribute (default 2500)")
        ->check(CLI::PositiveNumber);
    app.add_option("--fluid", o->fluid, "Fluid part (name or number) to resample as fluid_<var>");
    app.add_option("-o,--output", o->output, "OUT.vdb")->required();
    app.add_flag("--json", o->json, "Print the summary as JSON");
    app.add_flag("--quiet", o->quiet, "No progress bar and no summary");
    return [o]() { return run_grid(*o); };
}

}  // namespace granary::cli
