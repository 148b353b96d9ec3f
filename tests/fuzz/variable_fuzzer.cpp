// libFuzzer target: any bytes read as measured geometry, measured variables and per-node /
// per-element variables (for a small fixed model) either decode or throw a granary::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "formats/ensight/binary_input.h"
#include "formats/ensight/variable_reader.h"

namespace {

// Two parts: four nodes with two triangles, and three nodes with one triangle.
std::vector<granary::ensight::Part> model() {
    using namespace granary::ensight;
    Part a;
    a.number = 1;
    a.name = "a";
    a.x = {0, 1, 1, 0};
    a.y = {0, 0, 1, 1};
    a.z = {0, 0, 0, 0};
    a.source_nodes = {0, 1, 2, 3};
    a.blocks.push_back({ElementType::tria3, {0, 1, 2, 0, 2, 3}, {}, {}, {}});
    Part b;
    b.number = 2;
    b.name = "b";
    b.x = {0, 1, 0};
    b.y = {0, 0, 1};
    b.z = {1, 1, 1};
    b.source_nodes = {4, 5, 6};
    b.blocks.push_back({ElementType::tria3, {0, 1, 2}, {}, {}, {}});
    return {a, b};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace granary::ensight;
    static const auto parts = model();
    const auto file =
        FileBytes::from_memory({reinterpret_cast<const char*>(data), size}, "fuzz.var");
    const auto sniffed = sniff_encoding(*file);
    const StepSource s{file, 0, 1, sniffed.encoding, sniffed.byte_order};
    auto attempt = [](auto&& f) {
        try {
            f();
        } catch (const granary::Error&) {
        }
    };
    attempt([&] { (void)read_measured_geometry(s); });
    for (const int components : {1, 3}) {
        attempt([&] { (void)read_measured_variable(s, 5, components); });
        for (const auto dialect : {Dialect::ensight6, Dialect::gold}) {
            attempt([&] { (void)read_node_variable(s, dialect, parts, components); });
            attempt([&] { (void)read_element_variable(s, dialect, parts, components); });
        }
    }
    return 0;
}
