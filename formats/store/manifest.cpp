#include "formats/store/manifest.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/staged_file.h"

namespace granary::store {

using nlohmann::json;

namespace {

std::string hex(std::uint64_t v) {
    return fmt::format("{:016x}", v);
}

// Reads values out of the JSON tree, naming the JSON path of whatever is wrong.
class Reader {
  public:
    explicit Reader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw FormatError(file_, std::nullopt, std::nullopt,
                          fmt::format("manifest {}: {}", where.empty() ? "/" : where, what));
    }

    const json& member(const json& j, const std::string& where, const char* key) const {
        if (!j.is_object()) {
            fail(where, "expected an object");
        }
        const auto it = j.find(key);
        if (it == j.end()) {
            fail(where, fmt::format("'{}' is missing", key));
        }
        return *it;
    }

    const json& array(const json& j, const std::string& where, const char* key) const {
        const auto& a = member(j, where, key);
        if (!a.is_array()) {
            fail(where + "/" + key, "expected an array");
        }
        return a;
    }

    std::string string(const json& j, const std::string& where, const char* key) const {
        const auto& v = member(j, where, key);
        if (!v.is_string()) {
            fail(where + "/" + key, "expected a string");
        }
        return v.get<std::string>();
    }

    std::uint64_t unsigned_int(const json& j, const std::string& where, const char* key) const {
        const auto& v = member(j, where, key);
        if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) {
            fail(where + "/" + key, "expected a non-negative integer");
        }
        return v.get<std::uint64_t>();
    }

    std::uint32_t unsigned32(const json& j, const std::string& where, const char* key) const {
        const auto v = unsigned_int(j, where, key);
        if (v > std::numeric_limits<std::uint32_t>::max()) {
            fail(where + "/" + key, "expected a 32-bit value");
        }
        return static_cast<std::uint32_t>(v);
    }

    int bounded(const json& j, const std::string& where, const char* key, int lo, int hi) const {
        const auto v = integer(j, where, key);
        if (v < lo || v > hi) {
            fail(where + "/" + key, fmt::format("expected {} to {}", lo, hi));
        }
        return static_cast<int>(v);
    }

    std::int64_t integer(const json& j, const std::string& where, const char* key) const {
        const auto& v = member(j, where, key);
        if (!v.is_number_integer()) {
            fail(where + "/" + key, "expected an integer");
        }
        return v.get<std::int64_t>();
    }

    double number(const json& j, const std::string& where, const char* key) const {
        const auto& v = member(j, where, key);
        if (!v.is_number()) {
            fail(where + "/" + key, "expected a number");
        }
        return v.get<double>();
    }

    std::uint64_t hash(const json& j, const std::string& where, const char* key) const {
        const auto s = string(j, where, key);
        if (s.size() != 16 || s.find_first_not_of("0123456789abcdef") != std::string::npos) {
            fail(where + "/" + key, "expected 16 lower-case hex digits");
        }
        return std::stoull(s, nullptr, 16);
    }

    std::vector<double> numbers(const json& j, const std::string& where, const char* key) const {
        const auto& a = array(j, where, key);
        std::vector<double> out;
        for (const auto& v : a) {
            if (!v.is_number()) {
                fail(where + "/" + key, "expected numbers");
            }
            out.push_back(v.get<double>());
        }
        return out;
    }

  private:
    std::string file_;
};

}  // namespace

std::uint64_t Manifest::raw_bytes() const {
    std::uint64_t n = 0;
    for (const auto& c : chunks) {
        n += c.seal.raw_bytes;
    }
    return n;
}

std::uint64_t Manifest::stored_bytes() const {
    std::uint64_t n = 0;
    for (const auto& c : chunks) {
        n += c.seal.bytes;
    }
    return n;
}

const AttributeInfo* Manifest::attribute(const std::string& name) const {
    for (const auto& a : attributes) {
        if (a.name == name) {
            return &a;
        }
    }
    return nullptr;
}

std::string manifest_to_json(const Manifest& m) {
    json j;
    j["format"] = "granary-store";
    j["format_version"] = m.format_version;
    j["generator"] = m.generator;
    j["source"] = {
        {"path", m.source.path}, {"format", m.source.format}, {"encoding", m.source.encoding}};
    if (m.particle_part) {
        j["source"]["particle_part"] = {{"number", m.particle_part->number},
                                        {"name", m.particle_part->name}};
    }
    j["brick_rows"] = m.brick_rows;
    j["steps_per_chunk"] = m.steps_per_chunk;
    j["tracks"] = m.tracks;
    j["ids"] = {{"source", m.ids.source},
                {"variable", m.ids.variable},
                {"min", m.ids.min},
                {"max", m.ids.max},
                {"linked", m.ids.linked},
                {"ambiguous", m.ids.ambiguous},
                {"born", m.ids.born},
                {"ended", m.ids.ended},
                {"expected_wrong", m.ids.expected_wrong}};
    j["attributes"] = json::array();
    for (const auto& a : m.attributes) {
        json attribute = {{"name", a.name},
                          {"type", value_type_name(a.type)},
                          {"components", a.components},
                          {"codec", codec_name(a.codec)},
                          {"min", a.min},
                          {"max", a.max}};
        if (a.precision > 0.0) {
            attribute["precision"] = a.precision;
        }
        j["attributes"].push_back(std::move(attribute));
    }
    j["part_variables"] = json::array();
    for (const auto& v : m.part_variables) {
        j["part_variables"].push_back({{"name", v.name},
                                       {"components", v.components},
                                       {"location", v.per_element ? "element" : "node"}});
    }
    j["topologies"] = json::array();
    for (const auto& t : m.topologies) {
        json parts = json::array();
        for (const auto& p : t.parts) {
            json elements = json::array();
            for (const auto& e : p.elements) {
                elements.push_back({{"type", e.type}, {"count", e.count}});
            }
            parts.push_back({{"number", p.number},
                             {"name", p.name},
                             {"nodes", p.nodes},
                             {"elements", elements}});
        }
        j["topologies"].push_back({{"chunk", t.chunk}, {"index", t.index}, {"parts", parts}});
    }
    j["chunks"] = json::array();
    for (const auto& c : m.chunks) {
        j["chunks"].push_back({{"file", c.file},
                               {"first_step", c.first_step},
                               {"steps", c.steps},
                               {"rows", c.rows},
                               {"bytes", c.seal.bytes},
                               {"raw_bytes", c.seal.raw_bytes},
                               {"directory_hash", hex(c.seal.directory_hash)}});
    }
    j["steps"] = json::array();
    for (const auto& s : m.steps) {
        json step = {{"time", s.time},
                     {"particles", s.particles},
                     {"chunk", s.chunk},
                     {"index", s.index},
                     {"topology", s.topology}};
        step["bounds"] = s.bounds ? json(*s.bounds) : json(nullptr);
        j["steps"].push_back(step);
    }
    j["raw_bytes"] = m.raw_bytes();
    j["stored_bytes"] = m.stored_bytes();
    try {
        return j.dump(2) + "\n";
    } catch (const json::type_error& e) {
        // A name or path that is not UTF-8 (an EnSight variable name in Latin-1, say).
        throw ValueError(fmt::format(
            "the manifest cannot be written: its names and paths must be UTF-8 text ({})",
            e.what()));
    }
}

Manifest manifest_from_json(std::string_view text, const std::string& file) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        throw FormatError(file, std::nullopt, e.byte > 0 ? e.byte - 1 : 0,
                          fmt::format("the manifest is not valid JSON: {}", e.what()));
    } catch (const json::exception& e) {
        // Well-formed text the parser still refuses, e.g. a number too large for a double.
        throw FormatError(file, std::nullopt, std::nullopt,
                          fmt::format("the manifest is not valid JSON: {}", e.what()));
    }
    const Reader r(file);
    if (r.string(j, "", "format") != "granary-store") {
        r.fail("/format", "expected \"granary-store\"");
    }
    Manifest m;
    const auto version = r.unsigned_int(j, "", "format_version");
    if (version != kStoreFormatVersion) {
        r.fail("/format_version", fmt::format("store format version {}, this reader reads {}",
                                              version, kStoreFormatVersion));
    }
    m.generator = r.string(j, "", "generator");
    const auto& src = r.member(j, "", "source");
    m.source = {r.string(src, "/source", "path"), r.string(src, "/source", "format"),
                r.string(src, "/source", "encoding")};
    // Optional: only stores whose particles were a geometry part have it.
    if (src.contains("particle_part")) {
        const auto& pp = r.member(src, "/source", "particle_part");
        const auto number = r.integer(pp, "/source/particle_part", "number");
        if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max()) {
            r.fail("/source/particle_part/number", "expected a 32-bit part number");
        }
        m.particle_part = ParticlePartInfo{static_cast<int>(number),
                                           r.string(pp, "/source/particle_part", "name")};
    }
    m.brick_rows = r.unsigned32(j, "", "brick_rows");
    m.steps_per_chunk = r.unsigned32(j, "", "steps_per_chunk");
    if (m.brick_rows == 0 || m.steps_per_chunk == 0) {
        r.fail("/brick_rows", "brick_rows and steps_per_chunk must be positive");
    }
    // Optional: stores written before tracks existed have none.
    if (const auto it = j.find("tracks"); it != j.end()) {
        if (!it->is_boolean()) {
            r.fail("/tracks", "expected true or false");
        }
        m.tracks = it->get<bool>();
    }
    const auto& ids = r.member(j, "", "ids");
    m.ids.source = r.string(ids, "/ids", "source");
    m.ids.variable = r.string(ids, "/ids", "variable");
    m.ids.min = r.unsigned_int(ids, "/ids", "min");
    m.ids.max = r.unsigned_int(ids, "/ids", "max");
    m.ids.linked = r.unsigned_int(ids, "/ids", "linked");
    m.ids.ambiguous = r.unsigned_int(ids, "/ids", "ambiguous");
    m.ids.born = r.unsigned_int(ids, "/ids", "born");
    m.ids.ended = r.unsigned_int(ids, "/ids", "ended");
    if (ids.contains("expected_wrong")) {  // stores written before issue 13 lack it
        m.ids.expected_wrong = r.number(ids, "/ids", "expected_wrong");
        if (!(m.ids.expected_wrong >= 0.0)) {
            r.fail("/ids/expected_wrong", "expected a number of 0 or more");
        }
    }

    const auto& attributes = r.array(j, "", "attributes");
    for (std::size_t i = 0; i < attributes.size(); ++i) {
        const auto where = fmt::format("/attributes/{}", i);
        const auto& a = attributes[i];
        AttributeInfo info;
        info.name = r.string(a, where, "name");
        const auto type = value_type_from_name(r.string(a, where, "type"));
        const auto codec = codec_from_name(r.string(a, where, "codec"));
        if (!type || !codec) {
            r.fail(where, "unknown value type or codec");
        }
        info.type = *type;
        info.codec = *codec;
        info.components = r.bounded(a, where, "components", 1, 16);
        info.min = r.numbers(a, where, "min");
        info.max = r.numbers(a, where, "max");
        if (a.contains("precision")) {  // absent: exact, as in stores written before it
            info.precision = r.number(a, where, "precision");
            if (!(info.precision > 0.0) || !std::isfinite(info.precision)) {
                r.fail(where + "/precision", "expected a positive number");
            }
        }
        m.attributes.push_back(std::move(info));
    }
    if (m.attributes.empty() || m.attributes[0].name != "position" ||
        m.attributes[0].components != 3 || m.attributes[0].type != ValueType::float32) {
        r.fail("/attributes/0", "the first attribute must be \"position\", float32 × 3");
    }
    const auto& part_variables = r.array(j, "", "part_variables");
    for (std::size_t i = 0; i < part_variables.size(); ++i) {
        const auto where = fmt::format("/part_variables/{}", i);
        const auto location = r.string(part_variables[i], where, "location");
        if (location != "node" && location != "element") {
            r.fail(where + "/location", "expected \"node\" or \"element\"");
        }
        m.part_variables.push_back({r.string(part_variables[i], where, "name"),
                                    r.bounded(part_variables[i], where, "components", 1, 16),
                                    location == "element"});
    }
    const auto& chunks = r.array(j, "", "chunks");
    std::uint64_t next_step = 0;
    for (std::size_t i = 0; i < chunks.size(); ++i) {
        const auto where = fmt::format("/chunks/{}", i);
        const auto& c = chunks[i];
        ChunkInfo info;
        info.file = r.string(c, where, "file");
        if (info.file.empty() || info.file.find("..") != std::string::npos ||
            info.file.front() == '/') {
            r.fail(where + "/file", "expected a path inside the store");
        }
        info.first_step = r.unsigned_int(c, where, "first_step");
        info.steps = r.unsigned_int(c, where, "steps");
        info.rows = r.unsigned_int(c, where, "rows");
        info.seal.bytes = r.unsigned_int(c, where, "bytes");
        info.seal.raw_bytes = r.unsigned_int(c, where, "raw_bytes");
        info.seal.directory_hash = r.hash(c, where, "directory_hash");
        if (info.first_step != next_step || info.steps == 0 ||
            info.steps > std::numeric_limits<std::uint64_t>::max() - next_step) {
            r.fail(where,
                   fmt::format("expected a chunk starting at step {} with steps", next_step));
        }
        next_step += info.steps;
        m.chunks.push_back(std::move(info));
    }
    const auto& topologies = r.array(j, "", "topologies");
    for (std::size_t i = 0; i < topologies.size(); ++i) {
        const auto where = fmt::format("/topologies/{}", i);
        TopologyInfo t;
        t.chunk = r.unsigned32(topologies[i], where, "chunk");
        t.index = r.unsigned32(topologies[i], where, "index");
        if (t.chunk >= m.chunks.size() || t.index >= m.chunks[t.chunk].steps) {
            r.fail(where, "names a chunk or step that the manifest does not list");
        }
        const auto& parts = r.array(topologies[i], where, "parts");
        for (std::size_t k = 0; k < parts.size(); ++k) {
            const auto pw = fmt::format("{}/parts/{}", where, k);
            PartInfo p;
            p.number = r.bounded(parts[k], pw, "number", std::numeric_limits<int>::min(),
                                 std::numeric_limits<int>::max());
            p.name = r.string(parts[k], pw, "name");
            p.nodes = r.unsigned_int(parts[k], pw, "nodes");
            const auto& elements = r.array(parts[k], pw, "elements");
            for (std::size_t e = 0; e < elements.size(); ++e) {
                const auto ew = fmt::format("{}/elements/{}", pw, e);
                p.elements.push_back(
                    {r.string(elements[e], ew, "type"), r.unsigned_int(elements[e], ew, "count")});
            }
            t.parts.push_back(std::move(p));
        }
        m.topologies.push_back(std::move(t));
    }
    const auto& steps = r.array(j, "", "steps");
    if (steps.size() != next_step) {
        r.fail("/steps",
               fmt::format("{} steps listed, the chunks hold {}", steps.size(), next_step));
    }
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const auto where = fmt::format("/steps/{}", i);
        const auto& s = steps[i];
        StepInfo info;
        info.time = r.number(s, where, "time");
        info.particles = r.unsigned_int(s, where, "particles");
        info.chunk = r.unsigned32(s, where, "chunk");
        info.index = r.unsigned32(s, where, "index");
        info.topology = r.bounded(s, where, "topology", -1, std::numeric_limits<int>::max());
        if (info.chunk >= m.chunks.size() || m.chunks[info.chunk].first_step + info.index != i) {
            r.fail(where, "chunk and index do not place this step");
        }
        if (info.particles > m.chunks[info.chunk].rows) {
            r.fail(where + "/particles", "more particles than the chunk has rows");
        }
        if (info.topology < -1 || info.topology >= static_cast<std::int64_t>(m.topologies.size())) {
            r.fail(where + "/topology", "names a topology that the manifest does not list");
        }
        const auto& bounds = r.member(s, where, "bounds");
        if (!bounds.is_null()) {
            const auto b = r.numbers(s, where, "bounds");
            if (b.size() != 6) {
                r.fail(where + "/bounds", "expected 6 numbers");
            }
            info.bounds = std::array<double, 6>{b[0], b[1], b[2], b[3], b[4], b[5]};
        }
        m.steps.push_back(info);
    }
    return m;
}

Manifest read_manifest(const std::filesystem::path& store) {
    const auto path = store / kManifestName;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (!std::filesystem::exists(store)) {
            throw IoError(fmt::format("no store at '{}'", store.string()));
        }
        throw IoError(
            fmt::format("'{}' has no {}: not a Granary store, or a conversion that never finished",
                        store.string(), kManifestName));
    }
    std::stringstream text;
    text << in.rdbuf();
    return manifest_from_json(text.str(), path.string());
}

void write_manifest(const std::filesystem::path& store, const Manifest& m) {
    const auto text = manifest_to_json(m);
    StagedFile file(store / kManifestName, "tmp", 0);
    file.write(text);
    // A crash after this returns keeps the new manifest; one before it, the old one.
    file.commit();
}

}  // namespace granary::store
