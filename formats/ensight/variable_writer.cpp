#include "formats/ensight/variable_writer.h"

#include <fmt/format.h>

#include "core/error.h"
#include "formats/ensight/record_writer.h"

namespace granary::ensight {
namespace {

void check_components(int components) {
    if (components != 1 && components != 3) {
        throw ValueError(fmt::format("variables have 1 or 3 components, not {}", components));
    }
}

// EnSight 6-style value lists: six %12.5e values per line.
void write_six_per_line(AsciiWriter& w, std::span<const float> values) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        w.float_field(values[i]);
        if (i % 6 == 5 || i + 1 == values.size()) {
            w.end_line();
        }
    }
}

// The EnSight 6-style body shared by measured variables and EnSight 6 per-node variables: a
// description, then one flat list (vectors interleaved).
void write_flat_values(OutputFile& file, std::span<const float> values, const WriteOptions& options,
                       std::string_view description) {
    if (options.encoding == Encoding::ascii) {
        AsciiWriter w(file);
        w.line(description);
        write_six_per_line(w, values);
        w.flush();
    } else {
        RecordWriter w(file, options.encoding, options.byte_order);
        w.string80(description);
        w.float32s(values);
    }
}

}  // namespace

void write_measured_variable(const std::filesystem::path& path, std::span<const float> values,
                             int components, const WriteOptions& options,
                             std::string_view description) {
    check_components(components);
    OutputFile file(path);
    write_flat_values(file, values, options, description);
    file.close();
}

void write_node_variable(const std::filesystem::path& path, std::span<const Part> parts,
                         const std::vector<std::vector<float>>& values, int components,
                         const WriteOptions& options, std::string_view description) {
    check_components(components);
    if (values.size() != parts.size()) {
        throw ValueError(fmt::format("node variable: values for {} parts, model has {}",
                                     values.size(), parts.size()));
    }
    const auto nc = static_cast<std::size_t>(components);
    for (std::size_t i = 0; i < parts.size(); ++i) {
        if (values[i].size() != parts[i].node_count() * nc) {
            throw ValueError(fmt::format("node variable: part {} has {} nodes but {} values",
                                         parts[i].number, parts[i].node_count(), values[i].size()));
        }
    }
    OutputFile file(path);
    const bool ascii = options.encoding == Encoding::ascii;
    if (options.dialect == Dialect::ensight6) {
        // One list over the global node order, vectors interleaved.
        std::vector<float> all;
        for (const auto& v : values) {
            all.insert(all.end(), v.begin(), v.end());
        }
        write_flat_values(file, all, options, description);
    } else {
        // Gold: per part, one block per component.
        std::vector<float> component;
        auto gather = [&](std::size_t part, std::size_t c) {
            const std::size_t n = parts[part].node_count();
            component.resize(n);
            for (std::size_t j = 0; j < n; ++j) {
                component[j] = values[part][j * nc + c];
            }
        };
        if (ascii) {
            AsciiWriter w(file);
            w.line(description);
            for (std::size_t i = 0; i < parts.size(); ++i) {
                w.line("part");
                w.int_field(parts[i].number, 10);
                w.end_line();
                w.line("coordinates");
                for (std::size_t c = 0; c < nc; ++c) {
                    gather(i, c);
                    for (const float v : component) {
                        w.float_field(v);
                        w.end_line();
                    }
                }
            }
            w.flush();
        } else {
            RecordWriter w(file, options.encoding, options.byte_order);
            w.string80(description);
            for (std::size_t i = 0; i < parts.size(); ++i) {
                w.string80("part");
                w.int32(parts[i].number);
                w.string80("coordinates");
                for (std::size_t c = 0; c < nc; ++c) {
                    gather(i, c);
                    w.float32s(component);
                }
            }
        }
    }
    file.close();
}

}  // namespace granary::ensight
