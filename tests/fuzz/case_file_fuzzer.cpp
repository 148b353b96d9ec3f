// libFuzzer target: any text given to the case-file parser either parses or throws a
// granary::Error; it never crashes, hangs or reads out of bounds.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "formats/ensight/case_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        const auto c = granary::ensight::parse_case_text(text, "/nonexistent/fuzz.case");
        for (const auto& ts : c.time_sets) {
            for (std::size_t i = 0; i < ts.file_numbers.size() && i < 4; ++i) {
                (void)granary::ensight::resolve_file(c, c.model, i);
            }
        }
    } catch (const granary::Error&) {
    }
    return 0;
}
