#include "tools/granary/cli_values.h"

#include <filesystem>

#include <fmt/format.h>

#include <charconv>

#include "core/error.h"

namespace granary::cli {

template <typename T>
T parse_number(std::string_view word, std::string_view what) {
    T v{};
    const auto* end = word.data() + word.size();
    const auto [p, ec] = std::from_chars(word.data(), end, v);
    if (word.empty() || ec != std::errc() || p != end) {
        throw ValueError(fmt::format("{}: '{}' is not a number", what, word));
    }
    return v;
}

template float parse_number<float>(std::string_view, std::string_view);
template double parse_number<double>(std::string_view, std::string_view);
template std::uint64_t parse_number<std::uint64_t>(std::string_view, std::string_view);

std::vector<std::string> split(std::string_view text, char sep) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const auto end = std::min(text.find(sep, start), text.size());
        if (end > start) {
            out.emplace_back(text.substr(start, end - start));
        }
        start = end + 1;
    }
    return out;
}

std::pair<float, float> parse_float_pair(std::string_view text, std::string_view what) {
    const auto colon = text.find(':');
    if (colon == std::string_view::npos) {
        throw ValueError(fmt::format("{} '{}': expected LOW:HIGH", what, text));
    }
    return {parse_number<float>(text.substr(0, colon), what),
            parse_number<float>(text.substr(colon + 1), what)};
}

std::array<double, 6> parse_box(std::string_view text, std::string_view what) {
    const auto numbers = split(text, ',');
    if (numbers.size() != 6) {
        throw ValueError(
            fmt::format("{} '{}': a box is six numbers x0,y0,z0,x1,y1,z1", what, text));
    }
    std::array<double, 6> box{};
    for (std::size_t i = 0; i < 6; ++i) {
        box[i] = parse_number<double>(numbers[i], what);
    }
    for (std::size_t a = 0; a < 3; ++a) {
        if (box[a] > box[a + 3]) {
            std::swap(box[a], box[a + 3]);
        }
    }
    return box;
}

std::string sequence_path(const std::string& out, std::size_t step) {
    const std::filesystem::path path = out;
    auto name = path.stem().string() + fmt::format("_{:04d}", step) + path.extension().string();
    return (path.parent_path() / name).string();
}

StepSpan parse_step_span(std::string_view text) {
    const auto colon = text.find(':');
    if (colon == std::string_view::npos) {
        throw ValueError(fmt::format("--steps '{}': expected FIRST:LAST", text));
    }
    StepSpan span;
    if (colon > 0) {
        span.first = parse_number<std::uint64_t>(text.substr(0, colon), "--steps");
    }
    if (colon + 1 < text.size()) {
        span.last = parse_number<std::uint64_t>(text.substr(colon + 1), "--steps");
    }
    return span;
}

std::pair<std::size_t, std::size_t> StepSpan::within(std::size_t count) const {
    const std::size_t a = first.value_or(0);
    const std::size_t b = last.value_or(count == 0 ? 0 : count - 1);
    if (a > b || b >= count) {
        throw ValueError(fmt::format("--steps {}:{} do not fit the store's {} steps", a, b, count));
    }
    return {a, b};
}

}  // namespace granary::cli
