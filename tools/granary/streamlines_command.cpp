// `granary streamlines`: streamlines of a velocity grid in a .vdb (a coarse-grained DEM
// velocity) as polylines for ParaView, laid out as its Stream Tracer's output
// (docs/streamlines.md).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "filters/continuum/streamline_seeds.h"
#include "filters/continuum/streamline_vtp.h"
#include "filters/continuum/streamlines.h"
#include "formats/vdb/vdb_file.h"
#include "tools/granary/cli_values.h"
#include "tools/granary/command_table.h"

namespace granary::cli {
namespace {

namespace fs = std::filesystem;
using filters::Termination;

struct StreamlinesRequest {
    std::string grid_file;
    std::string field = "velocity";
    std::string seeds;
    std::string output;
    std::string direction = "both";
    std::string sample_fields = "all";
    std::uint64_t default_seeds = 20;
    filters::StreamlineOptions options;
    bool json = false;
    bool quiet = false;
};

// The default seeds: a line through the middle of the field's active voxels along their longest
// side, so that a first run shows something.
std::vector<filters::Point3> default_seeds(const grid::VoxelGrid& field, std::size_t count) {
    const auto bounds = field.topology->active_index_bounds();
    if (!bounds) {
        throw ValueError(fmt::format("grid '{}' has no active voxels", field.name));
    }
    const double h = field.voxel_size();
    filters::Point3 lo{};
    filters::Point3 hi{};
    int longest = 0;
    for (int a = 0; a < 3; ++a) {
        lo[a] = hi[a] = 0.5 * ((*bounds)[0][a] + (*bounds)[1][a]) * h;
        const auto extent = [&](int b) { return (*bounds)[1][b] - (*bounds)[0][b]; };
        longest = extent(a) > extent(longest) ? a : longest;
    }
    // One voxel in from either end, where a sample still has its eight corners.
    lo[longest] = ((*bounds)[0][longest] + 1) * h;
    hi[longest] = ((*bounds)[1][longest] - 1) * h;
    return filters::line_seeds(lo, hi, count);
}

filters::Direction parse_direction(const std::string& word) {
    if (word == "forward") {
        return filters::Direction::forward;
    }
    if (word == "backward") {
        return filters::Direction::backward;
    }
    if (word == "both") {
        return filters::Direction::both;
    }
    throw ValueError(fmt::format("--direction '{}': use forward, backward or both", word));
}

// The float grids of the file to sample along the lines: `all`, `none` or a list of names.
std::vector<std::string> fields_to_sample(const StreamlinesRequest& r,
                                          const std::vector<grid::GridInfo>& grids) {
    std::vector<std::string> names;
    if (r.sample_fields == "none") {
        return names;
    }
    const auto taken = filters::streamline_array_names(r.field);
    for (const auto& g : grids) {
        if (g.value_type != "float" || g.name == r.field) {
            continue;
        }
        if (std::find(taken.begin(), taken.end(), g.name) != taken.end()) {
            log::warn("grid '{}' is not sampled: the output has an array of that name", g.name);
            continue;
        }
        names.push_back(g.name);
    }
    if (r.sample_fields == "all") {
        return names;
    }
    auto wanted = split(r.sample_fields, ',');
    for (const auto& w : wanted) {
        if (std::find(names.begin(), names.end(), w) == names.end()) {
            throw ValueError(
                fmt::format("--sample-fields: '{}' is not a float grid of '{}' "
                            "that can be sampled (those are: {})",
                            w, r.grid_file, fmt::join(names, ", ")));
        }
    }
    return wanted;
}

// Each ending's key in the JSON summary (vtkStreamTracer's names) and its words in the text.
struct ReasonName {
    Termination reason;
    const char* key;
    const char* words;
};
constexpr ReasonName kReasonNames[] = {
    {Termination::out_of_domain, "out_of_domain", "left the field"},
    {Termination::unexpected_value, "unexpected_value", "met a non-finite value"},
    {Termination::out_of_length, "out_of_length", "reached the maximum length"},
    {Termination::out_of_steps, "out_of_steps", "took the maximum steps"},
    {Termination::stagnation, "stagnation", "fell to the minimum speed"},
};

struct Summary {
    std::size_t seeds = 0;
    filters::StreamlineSet set;
    std::uint64_t points = 0;
    std::vector<std::string> sampled;
    double seconds = 0.0;
};

void print_summary(const StreamlinesRequest& r, const Summary& s) {
    std::map<Termination, std::uint64_t> ended;
    for (const auto& line : s.set.lines) {
        ++ended[line.reason];
    }
    if (r.json) {
        nlohmann::json reasons = nlohmann::json::object();
        for (const auto& [reason, key, words] : kReasonNames) {
            reasons[key] = ended[reason];
        }
        fmt::print("{}\n", nlohmann::json{{"output", r.output},
                                          {"field", r.field},
                                          {"seeds", s.seeds},
                                          {"dead_seeds", s.set.dead_seeds},
                                          {"lines", s.set.lines.size()},
                                          {"points", s.points},
                                          {"max_length", s.set.max_length},
                                          {"ended", reasons},
                                          {"sampled_fields", s.sampled},
                                          {"seconds", s.seconds}}
                               .dump(2));
        return;
    }
    std::string why;
    for (const auto& [reason, key, words] : kReasonNames) {
        if (ended[reason] > 0) {
            why += fmt::format("{}{} {}", why.empty() ? "" : ", ", ended[reason], words);
        }
    }
    fmt::print("{}: {} lines from {} seeds ({} gave none), {} points; {}\n", r.output,
               s.set.lines.size(), s.seeds, s.set.dead_seeds, s.points,
               why.empty() ? "no lines" : why);
}

int run_streamlines(const StreamlinesRequest& r) {
    const auto start = std::chrono::steady_clock::now();
    const fs::path out = r.output;
    if (out.extension() != ".vtp") {
        throw ValueError(fmt::format("-o '{}': streamlines are written as .vtp", r.output));
    }
    auto options = r.options;
    options.direction = parse_direction(r.direction);
    filters::check_options(options);
    const auto grids = grid::list_vdb(r.grid_file);
    const auto field = grid::read_vdb_grid(r.grid_file, r.field);
    const auto seeds =
        r.seeds.empty() ? default_seeds(field, r.default_seeds) : filters::parse_seeds(r.seeds);
    Summary s;
    s.seeds = seeds.size();
    s.set = filters::trace_streamlines(field, seeds, options, !r.quiet && !r.json);
    std::vector<filters::SampledField> sampled;
    for (const auto& name : fields_to_sample(r, grids)) {
        const auto g = grid::read_vdb_grid(r.grid_file, name);
        sampled.push_back({name, filters::sample_along(g, s.set.lines)});
        s.sampled.push_back(name);
    }
    filters::write_streamlines_vtp(out, s.set.lines, r.field, sampled);
    for (const auto& line : s.set.lines) {
        s.points += line.points.size();
    }
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!r.quiet) {
        print_summary(r, s);
    }
    return kOk;
}

}  // namespace

Action setup_streamlines(CLI::App& app) {
    auto r = std::make_shared<StreamlinesRequest>();
    auto& o = r->options;
    app.add_option("grid", r->grid_file, "The .vdb file (e.g. written by granary grid)")
        ->required();
    app.add_option("--field", r->field, "The Vec3 grid to follow")->capture_default_str();
    app.add_option("--seeds", r->seeds,
                   "line:X0,Y0,Z0:X1,Y1,Z1:N | plane:OX,OY,OZ:NX,NY,NZ:SIZE:N (N x N on a "
                   "square) | points:FILE (x y z a line); default: 20 on a line through the "
                   "middle of the field along its longest side");
    app.add_option("-o,--output", r->output, "streamlines.vtp (ParaView)")->required();
    app.add_option("--direction", r->direction, "forward, backward or both")->capture_default_str();
    app.add_option("--min-speed", o.min_speed, "End a line where the speed falls to this")
        ->capture_default_str();
    app.add_option("--max-length", o.max_length,
                   "Arc length of a line, world units (default: the field's diagonal)");
    app.add_option("--max-steps", o.max_steps, "Steps of a line at most")->capture_default_str();
    app.add_option("--tolerance", o.tolerance, "Largest local error of a step, voxels")
        ->capture_default_str();
    app.add_option("--initial-step", o.initial_step, "First step, voxels")->capture_default_str();
    app.add_option("--min-step", o.min_step, "Shortest step, voxels")->capture_default_str();
    app.add_option("--max-step", o.max_step, "Longest step, voxels")->capture_default_str();
    app.add_option("--sample-fields", r->sample_fields,
                   "Float grids sampled along the lines: all, none or NAME,NAME")
        ->capture_default_str();
    app.add_flag("--json", r->json, "Print the summary as JSON");
    app.add_flag("--quiet", r->quiet, "No progress bar and no summary");
    return [r]() { return run_streamlines(*r); };
}

}  // namespace granary::cli
