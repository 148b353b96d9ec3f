#include "tools/granary/store_info.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "formats/store/manifest.h"
#include "tools/granary/command_table.h"
#include "tools/granary/tracking_summary.h"

namespace granary::cli {
namespace {

std::uint64_t size_on_disk(const std::filesystem::path& dir) {
    std::uint64_t n = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        if (e.is_regular_file()) {
            n += e.file_size();
        }
    }
    return n;
}

std::string range_text(const store::AttributeInfo& a) {
    if (a.min.empty()) {
        return "no values";
    }
    std::string text;
    for (std::size_t c = 0; c < a.min.size(); ++c) {
        text += fmt::format("{}[{:.6g}, {:.6g}]", c > 0 ? " " : "", a.min[c], a.max[c]);
    }
    return text;
}

struct StoreFacts {
    std::vector<std::uint64_t> counts;
    std::vector<double> times;
    std::uint64_t disk = 0;
    double ratio = 0.0;
};

nlohmann::json parts_json(const store::Manifest& m) {
    nlohmann::json parts;
    if (!m.topologies.empty()) {
        for (const auto& p : m.topologies.front().parts) {
            nlohmann::json elements;
            for (const auto& e : p.elements) {
                elements[e.type] = e.count;
            }
            parts.push_back({{"number", p.number},
                             {"name", p.name},
                             {"nodes", p.nodes},
                             {"elements", elements}});
        }
    }
    return parts;
}

nlohmann::json ids_json(const store::IdInfo& ids) {
    nlohmann::json j = {{"source", ids.source}, {"min", ids.min}, {"max", ids.max}};
    if (!ids.variable.empty()) {
        j["variable"] = ids.variable;
    }
    if (ids.source == "track") {
        j["tracking"] = tracking_json(ids);
    }
    return j;
}

void print_json(const std::string& path, const store::Manifest& m, const StoreFacts& f) {
    nlohmann::json j;
    j["store"] = path;
    j["format_version"] = m.format_version;
    j["source"] = {
        {"path", m.source.path}, {"format", m.source.format}, {"encoding", m.source.encoding}};
    if (m.particle_part) {
        j["source"]["particle_part"] = {{"number", m.particle_part->number},
                                        {"name", m.particle_part->name}};
    }
    j["steps"] = m.steps.size();
    j["times"] = f.times;
    j["particle_counts"] = f.counts;
    j["ids"] = ids_json(m.ids);
    for (const auto& a : m.attributes) {
        nlohmann::json attribute = {{"name", a.name},
                                    {"type", store::value_type_name(a.type)},
                                    {"components", a.components},
                                    {"codec", store::codec_name(a.codec)},
                                    {"min", a.min},
                                    {"max", a.max}};
        if (a.precision > 0.0) {
            attribute["precision"] = a.precision;
        }
        j["attributes"].push_back(std::move(attribute));
    }
    if (auto parts = parts_json(m); !parts.is_null()) {
        j["parts"] = std::move(parts);
    }
    for (const auto& v : m.part_variables) {
        j["part_variables"].push_back({{"name", v.name},
                                       {"components", v.components},
                                       {"location", v.per_element ? "element" : "node"}});
    }
    j["topologies"] = m.topologies.size();
    j["chunks"] = m.chunks.size();
    j["size_on_disk"] = f.disk;
    j["stored_bytes"] = m.stored_bytes();
    j["raw_bytes"] = m.raw_bytes();
    j["compression_ratio"] = f.ratio;
    j["tracks"] = m.tracks;
    fmt::print("{}\n", j.dump(2));
}

void print_parts(const store::Manifest& m) {
    if (m.topologies.empty()) {
        return;
    }
    for (const auto& p : m.topologies.front().parts) {
        std::string elements;
        for (const auto& e : p.elements) {
            elements += fmt::format(" {} {}", e.count, e.type);
        }
        fmt::print("  part {:<5} {:<24} {:>8} nodes,{}\n", p.number, p.name, p.nodes, elements);
    }
    if (m.topologies.size() > 1) {
        fmt::print("  topology   {} versions (elements change during the run)\n",
                   m.topologies.size());
    }
}

void print_text(const std::string& path, const store::Manifest& m, const StoreFacts& f) {
    fmt::print("{}: Granary store (format {}), from {} ({}, {})\n", path, m.format_version,
               m.source.path, m.source.format, m.source.encoding);
    if (!f.times.empty()) {
        fmt::print("  steps      {}, t = {} .. {}\n", f.times.size(), f.times.front(),
                   f.times.back());
        const auto [lo, hi] = std::minmax_element(f.counts.begin(), f.counts.end());
        fmt::print("  particles  {} to {} per step{}\n", *lo, *hi,
                   m.particle_part ? fmt::format(", from part {} '{}'", m.particle_part->number,
                                                 m.particle_part->name)
                                   : "");
    }
    fmt::print("  ids        {}{} ({} .. {})\n", m.ids.source,
               m.ids.variable.empty() ? "" : " " + m.ids.variable, m.ids.min, m.ids.max);
    if (m.ids.source == "track") {
        fmt::print("  tracking   {}\n", tracking_words(m.ids));
    }
    for (const auto& a : m.attributes) {
        fmt::print("  attribute  {:<18} {} x {}  {}{}\n", a.name, store::value_type_name(a.type),
                   a.components, range_text(a),
                   a.precision > 0.0 ? fmt::format("  (lossy: within {})", a.precision) : "");
    }
    print_parts(m);
    for (const auto& v : m.part_variables) {
        fmt::print("  variable   {} per {} ({} components)\n", v.name,
                   v.per_element ? "element" : "node", v.components);
    }
    fmt::print("  tracks     {}\n", m.tracks ? "yes (a particle-major copy for trajectories)"
                                             : "no (convert --tracks adds them)");
    fmt::print("  size       {:.1f} MB on disk in {} chunks; {:.2f} of the decoded {:.1f} MB\n",
               static_cast<double>(f.disk) / 1e6, m.chunks.size(), f.ratio,
               static_cast<double>(m.raw_bytes()) / 1e6);
}

}  // namespace

int print_store_info(const std::string& path, bool json) {
    const auto m = store::read_manifest(path);
    StoreFacts f;
    f.disk = size_on_disk(path);
    f.ratio = m.raw_bytes() > 0
                  ? static_cast<double>(m.stored_bytes()) / static_cast<double>(m.raw_bytes())
                  : 0.0;
    for (const auto& s : m.steps) {
        f.counts.push_back(s.particles);
        f.times.push_back(s.time);
    }
    if (json) {
        print_json(path, m, f);
    } else {
        print_text(path, m, f);
    }
    return kOk;
}

}  // namespace granary::cli
