// `granary pathlines`: polylines of chosen particles from a store, as VTK PolyData (.vtp) for
// ParaView or CSV for scripts.
#include <fmt/format.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "filters/pathlines/csv_sink.h"
#include "filters/pathlines/vtp_sink.h"
#include "tools/granary/cli_values.h"
#include "tools/granary/command_table.h"

namespace granary::cli {
namespace {

struct PathlinesRequest {
    std::string store;
    std::string ids;
    bool all = false;
    std::string select;
    std::string steps;
    std::size_t every = 1;
    std::string attributes;
    std::string output;
    bool json = false;
    bool quiet = false;
};

// "box:x0,y0,z0,x1,y1,z1@STEP"
void parse_select(const std::string& text, filters::PathlineRequest& r) {
    const std::string prefix = "box:";
    const auto at = text.find('@');
    if (text.rfind(prefix, 0) != 0 || at == std::string::npos) {
        throw ValueError(fmt::format("--select '{}': expected box:x0,y0,z0,x1,y1,z1@STEP", text));
    }
    const auto box = parse_box(text.substr(prefix.size(), at - prefix.size()), "--select");
    r.select_box = box;
    r.select_step = parse_number<std::uint64_t>(text.substr(at + 1), "--select step");
}

}  // namespace

Action setup_pathlines(CLI::App& app) {
    auto r = std::make_shared<PathlinesRequest>();
    app.add_option("store", r->store, "The Granary store")->required();
    auto* ids = app.add_option("--ids", r->ids, "Particle IDs, comma-separated: 1,5,9");
    auto* all = app.add_flag("--all", r->all, "Every particle (streamed in batches)");
    auto* select = app.add_option("--select", r->select,
                                  "The particles inside a box at a step: "
                                  "box:x0,y0,z0,x1,y1,z1@STEP");
    ids->excludes(all)->excludes(select);
    all->excludes(select);
    app.add_option("--steps", r->steps, "Steps FIRST:LAST (inclusive; either may be left out)");
    app.add_option("--every", r->every, "Every N-th step")->check(CLI::PositiveNumber);
    app.add_option("--attributes", r->attributes,
                   "Attributes along the lines, comma-separated (default: all)");
    app.add_option("-o,--output", r->output, "paths.vtp (ParaView) or paths.csv")->required();
    app.add_flag("--json", r->json, "Print the summary as JSON");
    app.add_flag("--quiet", r->quiet, "No progress bar and no summary");
    return [r]() {
        filters::PathlineRequest q;
        for (const auto& w : split(r->ids, ',')) {
            q.ids.push_back(parse_number<std::uint64_t>(w, "--ids"));
        }
        q.all = r->all;
        if (!r->select.empty()) {
            parse_select(r->select, q);
        }
        if (q.ids.empty() && !q.all && !q.select_box) {
            throw ValueError("choose particles with --ids, --all or --select");
        }
        if (!r->steps.empty()) {
            const auto span = parse_step_span(r->steps);
            q.first_step = span.first.value_or(0);
            q.last_step = span.last;
        }
        q.every = r->every;
        q.attributes = split(r->attributes, ',');
        const std::filesystem::path out = r->output;
        std::unique_ptr<filters::PathlineSink> sink;
        if (out.extension() == ".vtp") {
            sink = std::make_unique<filters::VtpPathlineSink>(out);
        } else if (out.extension() == ".csv") {
            sink = std::make_unique<filters::CsvPathlineSink>(out);
        } else {
            throw ValueError(fmt::format("-o '{}': write .vtp or .csv", r->output));
        }
        const auto store = store::Store::open(r->store);
        const auto s = filters::extract_pathlines(store, q, *sink, !r->quiet && !r->json);
        if (r->json) {
            fmt::print("{}\n", nlohmann::json{{"output", r->output},
                                              {"particles", s.particles},
                                              {"lines", s.lines},
                                              {"samples", s.samples},
                                              {"batches", s.batches}}
                                   .dump(2));
        } else if (!r->quiet) {
            fmt::print("{}: {} lines of {} particles, {} points\n", r->output, s.lines, s.particles,
                       s.samples);
        }
        return kOk;
    };
}

}  // namespace granary::cli
