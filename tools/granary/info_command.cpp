// `granary info`: what an EnSight run holds (steps, times, parts, particle counts, variables),
// for people or as JSON.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "converters/particle_part.h"
#include "formats/ensight/ensight_run.h"
#include "tools/granary/command_table.h"
#include "tools/granary/store_info.h"

namespace granary::cli {
namespace {

using namespace ensight;

std::string location_words(VariableLocation l) {
    switch (l) {
        case VariableLocation::node:
            return "per node";
        case VariableLocation::element:
            return "per element";
        case VariableLocation::measured_node:
            return "per measured node";
        case VariableLocation::case_constant:
            return "constant per case";
    }
    return "?";
}

std::string shape_words(VariableShape s) {
    switch (s) {
        case VariableShape::scalar:
            return "scalar";
        case VariableShape::vector:
            return "vector";
        case VariableShape::tensor_symm:
            return "tensor symm";
        case VariableShape::tensor_asym:
            return "tensor asym";
        case VariableShape::complex_scalar:
            return "complex scalar";
        case VariableShape::complex_vector:
            return "complex vector";
    }
    return "?";
}

std::string encoding_words(const EnsightRun& run) {
    std::string text = run.encoding() == Encoding::ascii      ? "ASCII"
                       : run.encoding() == Encoding::c_binary ? "C binary"
                                                              : "Fortran binary";
    if (run.encoding() != Encoding::ascii && run.byte_order()) {
        text += *run.byte_order() == ByteOrder::big ? ", big-endian" : ", little-endian";
    }
    return text;
}

struct PartSummary {
    int number;
    std::string name;
    std::size_t nodes;
    std::map<std::string, std::size_t> elements;
};

// Where `granary convert` finds the particles of a run without measured data: its one part of
// only points, or none (then --particles must name it).
struct PartParticlesSummary {
    std::vector<convert::ParticlePart> candidates;

    [[nodiscard]] std::string words() const {
        if (candidates.size() == 1) {
            return candidates.front().description();
        }
        if (candidates.empty()) {
            return "none: no measured data and no part of only points or nodes";
        }
        std::string list;
        for (const auto& c : candidates) {
            list += (list.empty() ? "" : ", ") + c.description();
        }
        return fmt::format(
            "not chosen: {} parts hold only points ({}); convert with --particles "
            "PART",
            candidates.size(), list);
    }

    [[nodiscard]] nlohmann::json json() const {
        auto part = [](const convert::ParticlePart& p) {
            return nlohmann::json{{"part", p.number},
                                  {"name", p.name},
                                  {"nodes", p.nodes},
                                  {"point_elements", p.point_elements}};
        };
        if (candidates.size() == 1) {
            auto j = part(candidates.front());
            j["source"] = "part";
            return j;
        }
        nlohmann::json j = {{"source", "none"}, {"candidates", nlohmann::json::array()}};
        for (const auto& c : candidates) {
            j["candidates"].push_back(part(c));
        }
        return j;
    }
};

// What `info` prints about a run, gathered from its first step and its measured headers.
struct CaseSummary {
    std::vector<PartSummary> parts;
    bool geometry = false;
    std::vector<std::string> unsupported_parts;
    std::optional<PartParticlesSummary> part_particles;  // runs without measured data
    std::vector<std::size_t> counts;                     // measured particles per step
};

CaseSummary summarise(const EnsightRun& run) {
    CaseSummary s;
    const auto first = run.load(0, {true, false, {}, false});
    s.geometry = first.geometry.has_value();
    if (first.geometry) {
        for (const auto& p : first.geometry->parts) {
            PartSummary part{p.number, p.name, p.node_count(), {}};
            for (const auto& b : p.blocks) {
                part.elements[std::string(keyword(b.type))] += b.element_count();
            }
            s.parts.push_back(std::move(part));
        }
        s.unsupported_parts = first.geometry->unsupported_parts;
        if (!run.definition().measured) {
            s.part_particles =
                PartParticlesSummary{convert::particle_part_candidates(*first.geometry)};
        }
    }
    if (run.definition().measured) {
        for (std::size_t i = 0; i < run.step_count(); ++i) {
            s.counts.push_back(run.particle_count(i));
        }
    }
    return s;
}

const char* dialect_words(const EnsightRun& run) {
    return run.definition().dialect == Dialect::gold ? "EnSight Gold" : "EnSight 6";
}

void print_case_json(const std::string& path, const EnsightRun& run, const CaseSummary& s) {
    const auto& c = run.definition();
    nlohmann::json j;
    j["case"] = path;
    j["format"] = dialect_words(run);
    j["encoding"] = encoding_words(run);
    j["steps"] = run.times().size();
    j["times"] = run.times();
    for (const auto& p : s.parts) {
        j["parts"].push_back(
            {{"number", p.number}, {"name", p.name}, {"nodes", p.nodes}, {"elements", p.elements}});
    }
    if (s.geometry) {
        j["unsupported_parts"] = s.unsupported_parts;
    }
    j["particle_counts"] = s.counts;
    j["particles"] =
        s.part_particles ? s.part_particles->json() : nlohmann::json{{"source", "measured"}};
    for (const auto& v : c.variables) {
        j["variables"].push_back({{"name", v.name},
                                  {"location", location_words(v.location)},
                                  {"shape", shape_words(v.shape)}});
    }
    j["notes"] = c.notes;
    fmt::print("{}\n", j.dump(2));
}

void print_case_text(const std::string& path, const EnsightRun& run, const CaseSummary& s) {
    const auto& times = run.times();
    fmt::print("{}: {}, {}\n", path, dialect_words(run), encoding_words(run));
    fmt::print("  steps      {}, t = {} .. {}\n", times.size(), times.front(), times.back());
    for (const auto& p : s.parts) {
        std::string elements;
        for (const auto& [type, n] : p.elements) {
            elements += fmt::format(" {} {}", n, type);
        }
        fmt::print("  part {:<5} {:<24} {:>8} nodes,{}\n", p.number, p.name, p.nodes, elements);
    }
    for (const auto& name : s.unsupported_parts) {
        fmt::print("  part       {} (structured block: not read)\n", name);
    }
    if (!s.counts.empty()) {
        const auto [lo, hi] = std::minmax_element(s.counts.begin(), s.counts.end());
        fmt::print("  particles  {} to {} per step\n", *lo, *hi);
    }
    if (s.part_particles) {
        fmt::print("  particles  {}\n", s.part_particles->words());
    }
    for (const auto& v : run.definition().variables) {
        fmt::print("  variable   {} {} {}\n", shape_words(v.shape), location_words(v.location),
                   v.name);
    }
    for (const auto& n : run.definition().notes) {
        fmt::print("  note       {}\n", n);
    }
}

}  // namespace

Action setup_info(CLI::App& app) {
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    app.add_option("input", *path, "An EnSight case file (.case or .encas) or a Granary store")
        ->required();
    app.add_flag("--json", *json, "Print the same as JSON");
    return [path, json]() -> int {
        if (std::filesystem::is_directory(*path) ||
            std::filesystem::path(*path).extension() == ".granary") {
            return print_store_info(*path, *json);
        }
        const auto run = EnsightRun::open(*path);
        const auto summary = summarise(run);
        if (*json) {
            print_case_json(*path, run, summary);
        } else {
            print_case_text(*path, run, summary);
        }
        return kOk;
    };
}

}  // namespace granary::cli
