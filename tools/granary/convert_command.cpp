// `granary convert`: an EnSight run into a Granary store, with a progress bar; --append adds
// the steps of a run that is still being written.
#include <fmt/format.h>

#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "converters/ensight_to_store.h"
#include "core/log.h"
#include "tools/granary/command_table.h"
#include "tools/granary/tracking_summary.h"

namespace granary::cli {
namespace {

const std::map<std::string, convert::IdSource> kIdSources{{"file", convert::IdSource::file},
                                                          {"variable", convert::IdSource::variable},
                                                          {"order", convert::IdSource::order},
                                                          {"track", convert::IdSource::track}};

struct ConvertRequest {
    std::string case_file;
    std::string store;
    std::string ids;  // empty: automatic
    std::string codec = "lz4";
    std::string position_codec = "raw";
    bool compact = false;
    bool no_predict = false;
    CLI::Option* steps_per_chunk = nullptr;
    convert::ConvertOptions options;
    bool json = false;
    bool quiet = false;
    bool wait = false;
};

// "variable id_n (by its name)", "file", "track".
std::string ids_words(const convert::ConvertSummary& s) {
    if (s.ids.source != "variable") {
        return s.ids.source;
    }
    return fmt::format("variable {}{}", s.ids.variable,
                       s.id_variable_by_name ? " (by its name)" : "");
}

nlohmann::json summary_json(const std::string& store, const convert::ConvertSummary& s) {
    nlohmann::json j = {{"store", store},
                        {"steps_written", s.steps_written},
                        {"steps", s.steps_total},
                        {"chunks_written", s.chunks_written},
                        {"particles_written", s.particles_written},
                        {"stored_bytes", s.stored_bytes},
                        {"raw_bytes", s.raw_bytes},
                        {"ids", s.ids.source},
                        {"seconds", s.seconds}};
    if (s.ids.source == "variable") {
        j["id_variable"] = {{"name", s.ids.variable}, {"by_name", s.id_variable_by_name}};
    }
    if (s.particle_part) {
        const auto& p = *s.particle_part;
        j["particles"] = {{"source", "part"},
                          {"part", p.number},
                          {"name", p.name},
                          {"nodes", p.nodes},
                          {"point_elements", p.point_elements},
                          {"requested", p.requested}};
    } else {
        j["particles"] = {{"source", "measured"}};
    }
    if (s.ids.source == "track") {
        j["tracking"] = tracking_json(s.ids);
    }
    return j;
}

void print_summary(const std::string& store, const convert::ConvertSummary& s) {
    const double ratio =
        s.raw_bytes > 0 ? static_cast<double>(s.stored_bytes) / static_cast<double>(s.raw_bytes)
                        : 0.0;
    fmt::print("{}: {} of {} steps written in {} chunks, {:.1f} s\n", store, s.steps_written,
               s.steps_total, s.chunks_written, s.seconds);
    fmt::print("  store      {:.1f} MB ({:.2f} of the decoded {:.1f} MB)\n",
               static_cast<double>(s.stored_bytes) / 1e6, ratio,
               static_cast<double>(s.raw_bytes) / 1e6);
    if (s.particle_part) {
        fmt::print("  particles  {}\n", s.particle_part->description());
    }
    fmt::print("  ids        {}\n", ids_words(s));
    if (s.ids.source == "track") {
        fmt::print("  tracking   {}\n", tracking_words(s.ids));
    }
}

int run_convert(ConvertRequest& r) {
    if (!r.options.id_variable.empty()) {
        r.ids = "variable";
    }
    r.options.ids = r.ids.empty() ? convert::IdSource::automatic : kIdSources.at(r.ids);
    auto codec = [](const std::string& name) {
        return name == "zstd"  ? store::Codec::shuffle_zstd
               : name == "raw" ? store::Codec::raw
                               : store::Codec::lz4;
    };
    // Tracks are written from all of a chunk's steps at once, so a tracked store's chunks stay
    // short unless asked otherwise: memory is a chunk's steps.
    if (r.options.store.tracks && r.steps_per_chunk->count() == 0) {
        r.options.store.steps_per_chunk = 8;
    }
    if (r.compact) {
        r.codec = "zstd";
        r.position_codec = "zstd";
    }
    r.options.store.column_codec = codec(r.codec);
    r.options.store.position_codec = codec(r.position_codec);
    // zstd columns ask for a small store: the ID index is compressed too, and the steps after a
    // chunk's first are predicted with zstd behind them.
    const bool zstd_columns = r.options.store.column_codec == store::Codec::shuffle_zstd;
    r.options.store.compact_index = zstd_columns;
    r.options.store.predicted_codec = r.no_predict   ? store::Codec::raw
                                      : zstd_columns ? store::Codec::predicted_zstd
                                                     : store::Codec::predicted_pack;
    r.options.progress = !r.quiet && !r.json;
    r.options.when_locked = r.wait ? store::WhenLocked::wait : store::WhenLocked::fail;
    const auto s = convert::convert_ensight(r.case_file, r.store, r.options);
    if (r.quiet) {
        return kOk;
    }
    if (r.json) {
        fmt::print("{}\n", summary_json(r.store, s).dump(2));
        return kOk;
    }
    print_summary(r.store, s);
    return kOk;
}

}  // namespace

Action setup_convert(CLI::App& app) {
    auto r = std::make_shared<ConvertRequest>();
    app.add_option("case", r->case_file, "The EnSight case file")->required();
    app.add_option("store", r->store, "The store to write, e.g. run.granary")->required();
    app.add_option("--ids", r->ids,
                   "Where persistent particle IDs come from: file (the measured files' IDs, or "
                   "the particle part's 'node id given' ids), variable (--id-variable), order "
                   "(file order; same count every step), track (matched between steps by "
                   "predicted position). Default: file for measured particles; for a particle "
                   "part a variable named like an ID (id, id_n, particle_id, atom_id), else its "
                   "node ids")
        ->check(CLI::IsMember({"file", "variable", "order", "track"}));
    app.add_option("--id-variable", r->options.id_variable,
                   "The float variable that holds the IDs: per measured node, or per node or per "
                   "element of the particle part (implies --ids variable)");
    app.add_option("--particles", r->options.particles,
                   "The geometry part (name or number) that holds the particles as point "
                   "elements or as nodes without elements, as vtkEnSightWriter writes them; by "
                   "default, in a run without measured data, the one such part");
    app.add_option("--track-fraction", r->options.tracker.search_fraction,
                   "--ids track: consider links whose prediction misses by up to this many "
                   "particle radii (the linking is optimal over all of them; collisions miss "
                   "by several radii)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--track-radius", r->options.tracker.search_radius,
                   "--ids track on runs without radii: the same gate in metres")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--track-candidates", r->options.tracker.candidates,
                   "--ids track: candidates kept per particle, nearest first")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    r->steps_per_chunk = app.add_option("--steps-per-chunk", r->options.store.steps_per_chunk,
                                        "Consecutive steps per chunk file (with --tracks: 8 "
                                        "unless given; the chunk's steps are held to write them)")
                             ->check(CLI::Range(1, 4096))
                             ->capture_default_str();
    app.add_option("--brick-rows", r->options.store.brick_rows,
                   "Particles per brick (the unit of the spatial index and of partial reads)")
        ->check(CLI::Range(64, 1 << 24))
        ->capture_default_str();
    app.add_option("--level", r->options.store.zstd_level, "zstd compression level")
        ->check(CLI::Range(-5, 19))
        ->capture_default_str();
    app.add_option("--codec", r->codec,
                   "Particle columns other than position: lz4 (fast to load), zstd (smaller) or "
                   "raw (fastest to load, largest); all lossless")
        ->check(CLI::IsMember({"lz4", "zstd", "raw"}))
        ->capture_default_str();
    app.add_option("--position-codec", r->position_codec,
                   "Positions, which every read needs: raw (read without decoding), lz4 or zstd "
                   "(with --codec zstd: the smallest store)")
        ->check(CLI::IsMember({"lz4", "zstd", "raw"}))
        ->capture_default_str();
    app.add_flag("--compact", r->compact,
                 "The smallest lossless store: every column and the ID index zstd-compressed, "
                 "the steps after a chunk's first coded from the step before with zstd (same as "
                 "--codec zstd --position-codec zstd); slower to convert and to load");
    app.add_option("--position-precision", r->options.store.position_precision,
                   "Store positions to within this absolute error in metres instead of exactly "
                   "(lossy: e.g. 1e-6 for micrometres; every position read back is within it); "
                   "smaller stores where the error is known to be harmless")
        ->check(CLI::PositiveNumber);
    app.add_flag("--no-predict", r->no_predict,
                 "Store every step on its own instead of as its difference from the step before "
                 "(larger; a step read alone then decodes nothing before it)");
    app.add_flag("--tracks", r->options.store.tracks,
                 "Also store tracks, a particle-major copy of the particle columns: trajectories "
                 "of scattered particles (pathlines --ids, a random sample) then read a few kB a "
                 "particle instead of every brick; costs about the columns' raw size once more. "
                 "An --append keeps the store's choice");
    app.add_flag("--append", r->options.append,
                 "Add the run's steps that the store does not have yet (old chunks are kept)");
    app.add_flag("--force", r->options.replace, "Replace an existing store");
    app.add_flag("--wait", r->wait,
                 "If another process is writing the store (an --append, a --force), wait for it "
                 "to finish instead of failing at once");
    app.add_flag("--json", r->json, "Print the summary as JSON");
    app.add_flag("--quiet", r->quiet, "No progress bar and no summary");
    return [r]() { return run_convert(*r); };
}

}  // namespace granary::cli
