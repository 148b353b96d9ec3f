// libFuzzer target: any bytes read as an EnSight 6 or Gold geometry file, in the encoding the
// bytes announce, either decode or throw a granary::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "formats/ensight/binary_input.h"
#include "formats/ensight/geometry_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace granary::ensight;
    const auto file =
        FileBytes::from_memory({reinterpret_cast<const char*>(data), size}, "fuzz.geo");
    const auto sniffed = sniff_encoding(*file);
    for (const auto dialect : {Dialect::ensight6, Dialect::gold}) {
        try {
            StepSource s{file, 0, 1, sniffed.encoding, sniffed.byte_order};
            const auto g = read_geometry(s, dialect);
            // Touch what was produced so that bad sizes show up under the sanitizers.
            for (const auto& p : g.parts) {
                for (const auto& b : p.blocks) {
                    for (const auto n : b.connectivity) {
                        if (n < 0 || static_cast<std::size_t>(n) >= p.node_count()) {
                            __builtin_trap();  // the reader promised local, checked indices
                        }
                    }
                }
            }
        } catch (const granary::Error&) {
        }
    }
    return 0;
}
