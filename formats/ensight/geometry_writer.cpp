#include "formats/ensight/geometry_writer.h"

#include <fmt/format.h>

#include <unordered_set>
#include <vector>

#include "core/error.h"
#include "formats/ensight/record_writer.h"

namespace granary::ensight {
namespace {

const char* id_word(IdMode mode) {
    return mode == IdMode::given ? "given" : "off";
}

// EnSight 6 ASCII uses %8d integers, Gold %10d; measured files use %8d in both.
int int_width(Dialect dialect) {
    return dialect == Dialect::ensight6 ? 8 : 10;
}

std::string_view binary_banner(Encoding encoding) {
    return encoding == Encoding::fortran_binary ? "Fortran Binary" : "C Binary";
}

// EnSight 6 connectivity names global nodes: by id when ids are given, else by 1-based position
// in the concatenated node list. Gold connectivity is always a 1-based index within the part.
std::int32_t connectivity_value(const Part& part, std::int32_t local, std::int64_t global_offset,
                                const WriteOptions& o) {
    if (o.dialect == Dialect::gold) {
        return local + 1;
    }
    if (o.node_ids == IdMode::given) {
        return part.node_ids[static_cast<std::size_t>(local)];
    }
    return static_cast<std::int32_t>(global_offset + local + 1);
}

void write_ascii(OutputFile& file, std::span<const Part> parts, const WriteOptions& o,
                 std::string_view description) {
    AsciiWriter w(file);
    const int iw = int_width(o.dialect);
    w.line(description);
    w.line("written by granary generate");
    w.line(fmt::format("node id {}", id_word(o.node_ids)));
    w.line(fmt::format("element id {}", id_word(o.element_ids)));
    if (o.dialect == Dialect::ensight6) {
        std::int64_t total = 0;
        for (const auto& p : parts) {
            total += static_cast<std::int64_t>(p.node_count());
        }
        w.line("coordinates");
        w.int_field(total, 8);
        w.end_line();
        for (const auto& p : parts) {
            for (std::size_t i = 0; i < p.node_count(); ++i) {
                if (o.node_ids == IdMode::given) {
                    w.int_field(p.node_ids[i], 8);
                }
                w.float_field(p.x[i]);
                w.float_field(p.y[i]);
                w.float_field(p.z[i]);
                w.end_line();
            }
        }
    }
    std::int64_t offset = 0;
    for (const auto& p : parts) {
        if (o.dialect == Dialect::ensight6) {
            w.line(fmt::format("part {}", p.number));
            w.line(p.name);
        } else {
            w.line("part");
            w.int_field(p.number, 10);
            w.end_line();
            w.line(p.name);
            w.line("coordinates");
            w.int_field(static_cast<std::int64_t>(p.node_count()), 10);
            w.end_line();
            if (o.node_ids == IdMode::given) {
                for (const auto id : p.node_ids) {
                    w.int_field(id, 10);
                    w.end_line();
                }
            }
            for (const auto* comp : {&p.x, &p.y, &p.z}) {
                for (const float v : *comp) {
                    w.float_field(v);
                    w.end_line();
                }
            }
        }
        for (const auto& b : p.blocks) {
            const int npe = nodes_per_element(b.type);
            w.line(keyword(b.type));
            w.int_field(static_cast<std::int64_t>(b.element_count()), iw);
            w.end_line();
            // Gold lists element ids on lines of their own before the connectivity; EnSight 6
            // puts each id first on its element's line.
            const bool ids = o.element_ids == IdMode::given;
            if (ids && o.dialect == Dialect::gold) {
                for (const auto id : b.ids) {
                    w.int_field(id, iw);
                    w.end_line();
                }
            }
            for (std::size_t e = 0; e < b.element_count(); ++e) {
                if (ids && o.dialect == Dialect::ensight6) {
                    w.int_field(b.ids[e], iw);
                }
                for (int k = 0; k < npe; ++k) {
                    w.int_field(connectivity_value(p, b.connectivity[e * npe + k], offset, o), iw);
                }
                w.end_line();
            }
        }
        offset += static_cast<std::int64_t>(p.node_count());
    }
    w.flush();
}

void write_binary(OutputFile& file, std::span<const Part> parts, const WriteOptions& o,
                  std::string_view description) {
    RecordWriter w(file, o.encoding, o.byte_order);
    w.string80(binary_banner(o.encoding));
    w.string80(description);
    w.string80("written by granary generate");
    w.string80(fmt::format("node id {}", id_word(o.node_ids)));
    w.string80(fmt::format("element id {}", id_word(o.element_ids)));
    if (o.dialect == Dialect::ensight6) {
        std::vector<std::int32_t> ids;
        std::vector<float> xyz;
        for (const auto& p : parts) {
            ids.insert(ids.end(), p.node_ids.begin(), p.node_ids.end());
            for (std::size_t i = 0; i < p.node_count(); ++i) {
                xyz.insert(xyz.end(), {p.x[i], p.y[i], p.z[i]});
            }
        }
        w.string80("coordinates");
        w.int32(static_cast<std::int32_t>(xyz.size() / 3));
        if (o.node_ids == IdMode::given) {
            w.int32s(ids);
        }
        w.float32s(xyz);
    }
    std::int64_t offset = 0;
    std::vector<std::int32_t> conn;
    for (const auto& p : parts) {
        if (o.dialect == Dialect::ensight6) {
            w.string80(fmt::format("part {}", p.number));
            w.string80(p.name);
        } else {
            w.string80("part");
            w.int32(p.number);
            w.string80(p.name);
            w.string80("coordinates");
            w.int32(static_cast<std::int32_t>(p.node_count()));
            if (o.node_ids == IdMode::given) {
                w.int32s(p.node_ids);
            }
            w.float32s(p.x);
            w.float32s(p.y);
            w.float32s(p.z);
        }
        for (const auto& b : p.blocks) {
            w.string80(keyword(b.type));
            w.int32(static_cast<std::int32_t>(b.element_count()));
            if (o.element_ids == IdMode::given) {
                w.int32s(b.ids);
            }
            conn.resize(b.connectivity.size());
            for (std::size_t i = 0; i < conn.size(); ++i) {
                conn[i] = connectivity_value(p, b.connectivity[i], offset, o);
            }
            w.int32s(conn);
        }
        offset += static_cast<std::int64_t>(p.node_count());
    }
}

}  // namespace

void validate_parts(std::span<const Part> parts, const WriteOptions& o) {
    for (const auto mode : {o.node_ids, o.element_ids}) {
        if (mode != IdMode::off && mode != IdMode::given) {
            throw ValueError("the writer writes ids 'off' or 'given' only");
        }
    }
    std::unordered_set<int> numbers;
    std::unordered_set<std::int32_t> global_ids;
    for (const auto& p : parts) {
        const auto where = fmt::format("part {} '{}'", p.number, p.name);
        if (!numbers.insert(p.number).second) {
            throw ValueError(fmt::format("{}: part number used twice", where));
        }
        if (p.y.size() != p.node_count() || p.z.size() != p.node_count()) {
            throw ValueError(fmt::format("{}: x, y and z have different lengths", where));
        }
        if (o.node_ids == IdMode::given) {
            if (p.node_ids.size() != p.node_count()) {
                throw ValueError(fmt::format("{}: {} node ids for {} nodes", where,
                                             p.node_ids.size(), p.node_count()));
            }
            // EnSight 6 connectivity refers to ids across the whole model, so they must be
            // unique over all parts.
            if (o.dialect == Dialect::ensight6) {
                for (const auto id : p.node_ids) {
                    if (id <= 0 || !global_ids.insert(id).second) {
                        throw ValueError(
                            fmt::format("{}: node id {} is not positive and unique", where, id));
                    }
                }
            }
        }
        for (const auto& b : p.blocks) {
            if (nodes_per_element(b.type) == 0) {
                throw ValueError(fmt::format("{}: the writer does not write {} elements", where,
                                             keyword(b.type)));
            }
            const auto npe = static_cast<std::size_t>(nodes_per_element(b.type));
            if (b.connectivity.size() % npe != 0) {
                throw ValueError(fmt::format("{}: {} connectivity is not a multiple of {}", where,
                                             keyword(b.type), npe));
            }
            if (o.element_ids == IdMode::given && b.ids.size() != b.element_count()) {
                throw ValueError(fmt::format("{}: {} element ids for {} {} elements", where,
                                             b.ids.size(), b.element_count(), keyword(b.type)));
            }
            for (const auto n : b.connectivity) {
                if (n < 0 || static_cast<std::size_t>(n) >= p.node_count()) {
                    throw ValueError(fmt::format("{}: {} refers to node {} of {}", where,
                                                 keyword(b.type), n, p.node_count()));
                }
            }
        }
    }
}

void write_geometry(const std::filesystem::path& path, std::span<const Part> parts,
                    const WriteOptions& options, std::string_view description) {
    validate_parts(parts, options);
    OutputFile file(path);
    if (options.encoding == Encoding::ascii) {
        write_ascii(file, parts, options, description);
    } else {
        write_binary(file, parts, options, description);
    }
    file.close();
}

void write_measured_geometry(const std::filesystem::path& path, const MeasuredParticles& particles,
                             const WriteOptions& options, std::string_view description) {
    if (particles.xyz.size() != 3 * particles.count()) {
        throw ValueError(fmt::format("measured particles: {} coordinates for {} ids",
                                     particles.xyz.size(), particles.count()));
    }
    OutputFile file(path);
    if (options.encoding == Encoding::ascii) {
        AsciiWriter w(file);
        w.line(description);
        w.line("particle coordinates");
        w.int_field(static_cast<std::int64_t>(particles.count()), 8);
        w.end_line();
        for (std::size_t i = 0; i < particles.count(); ++i) {
            w.int_field(particles.ids[i], 8);
            w.float_field(particles.xyz[3 * i]);
            w.float_field(particles.xyz[3 * i + 1]);
            w.float_field(particles.xyz[3 * i + 2]);
            w.end_line();
        }
        w.flush();
    } else {
        RecordWriter w(file, options.encoding, options.byte_order);
        w.string80(binary_banner(options.encoding));
        w.string80(description);
        w.string80("particle coordinates");
        w.int32(static_cast<std::int32_t>(particles.count()));
        w.int32s(particles.ids);
        w.float32s(particles.xyz);
    }
    file.close();
}

}  // namespace granary::ensight
