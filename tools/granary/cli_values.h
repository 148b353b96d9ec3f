#pragma once
// Numbers, lists and step ranges typed on the command line, parsed once for every subcommand.
// Errors are ValueErrors naming the option and the word that was not understood.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace granary::cli {

/// The whole `word` as a number of type T (float, double, std::uint64_t); `what` names the
/// option in the error.
template <typename T>
T parse_number(std::string_view word, std::string_view what);

/// `text` cut at each `sep`, empty pieces dropped.
std::vector<std::string> split(std::string_view text, char sep);

/// "LOW:HIGH" as two floats.
std::pair<float, float> parse_float_pair(std::string_view text, std::string_view what);

/// A `--steps FIRST:LAST` range, inclusive; either end may be left out ("a:", ":b").
struct StepSpan {
    std::optional<std::size_t> first;
    std::optional<std::size_t> last;

    /// The range within a store of `count` steps (missing ends are its first and last);
    /// throws ValueError when it is empty or does not fit.
    [[nodiscard]] std::pair<std::size_t, std::size_t> within(std::size_t count) const;
};

StepSpan parse_step_span(std::string_view text);

/// "x0,y0,z0,x1,y1,z1" as min x y z, max x y z (each axis' ends put in order).
std::array<double, 6> parse_box(std::string_view text, std::string_view what);

/// The file of `step` in a sequence written to `out`: frame.png → frame_0012.png.
std::string sequence_path(const std::string& out, std::size_t step);

}  // namespace granary::cli
