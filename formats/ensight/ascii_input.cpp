#include "formats/ensight/ascii_input.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <vector>

#include "core/error.h"

namespace granary::ensight {
namespace {

std::string_view strip(std::string_view s) {
    const auto first = s.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) {
        return {};
    }
    const auto last = s.find_last_not_of(" \t\r");
    return s.substr(first, last - first + 1);
}

template <typename T, typename Parse>
bool split_fixed(std::string_view text, std::span<T> out, int width, Parse parse) {
    const auto w = static_cast<std::size_t>(width);
    const auto body = text.substr(0, text.find_last_not_of(" \t\r") + 1);
    // Fixed columns only if the line is exactly the fields (trailing blanks allowed).
    if (body.size() > out.size() * w || body.size() + w <= out.size() * w) {
        return false;
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto v = parse(i * w < body.size() ? body.substr(i * w, w) : std::string_view{});
        if (!v) {
            return false;
        }
        out[i] = static_cast<T>(*v);
    }
    return true;
}

template <typename T, typename Parse>
bool split_blanks(std::string_view text, std::span<T> out, Parse parse) {
    std::size_t n = 0;
    std::size_t i = 0;
    while (i < text.size()) {
        while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) {
            ++i;
        }
        if (i == text.size()) {
            break;
        }
        const std::size_t start = i;
        while (i < text.size() && text[i] != ' ' && text[i] != '\t' && text[i] != '\r') {
            ++i;
        }
        if (n == out.size()) {
            return false;
        }
        const auto v = parse(text.substr(start, i - start));
        if (!v) {
            return false;
        }
        out[n++] = static_cast<T>(*v);
    }
    return n == out.size();
}

// Splits `text` on blanks into exactly `out.size()` tokens; false for any other number.
template <std::size_t N>
bool blank_tokens(std::string_view text, std::array<std::string_view, N>& out, std::size_t want) {
    std::size_t n = 0;
    std::size_t at = 0;
    for (auto f = next_blank_field(text, at); !f.empty(); f = next_blank_field(text, at)) {
        if (n == want) {
            return false;
        }
        out[n++] = f;
    }
    return n == want;
}

bool fixed_xyz(std::string_view rest, std::span<float, 3> xyz) {
    return parse_float_fields(rest, 12, xyz);
}

bool free_xyz(std::string_view rest, std::span<float, 3> xyz) {
    std::array<std::string_view, 3> t;
    if (!blank_tokens(rest, t, 3)) {
        return false;
    }
    for (std::size_t k = 0; k < 3; ++k) {
        const auto v = parse_float(t[k]);
        if (!v) {
            return false;
        }
        xyz[k] = *v;
    }
    return true;
}

// The id in the first `width` columns, the coordinates after it in columns or between blanks.
bool id_then_xyz(std::string_view body, std::size_t width, std::int32_t& id,
                 std::span<float, 3> xyz) {
    if (width == 0 || width >= body.size()) {
        return false;
    }
    const auto v = parse_int32(body.substr(0, width));
    if (!v) {
        return false;
    }
    const auto rest = body.substr(width);
    if (!(rest.size() == 36 && fixed_xyz(rest, xyz)) && !free_xyz(rest, xyz)) {
        return false;
    }
    id = *v;
    return true;
}

}  // namespace

bool split_node_line(std::string_view body, bool has_id, std::int32_t& id,
                     std::span<float, 3> xyz) {
    if (!has_id) {
        // Columns when the line is three fields (the last one possibly cut short), else blanks.
        return (body.size() > 24 && body.size() <= 36 && fixed_xyz(body, xyz)) ||
               free_xyz(body, xyz);
    }
    // The writers' own layout first: it is the common case and the cheapest.
    if (body.size() == 44 && id_then_xyz(body, 8, id, xyz)) {
        return true;
    }
    std::array<std::string_view, 4> t;
    if (blank_tokens(body, t, 4)) {
        const auto v = parse_int32(t[0]);
        std::array<float, 3> f{};
        bool ok = v.has_value();
        for (std::size_t k = 0; k < 3 && ok; ++k) {
            const auto x = parse_float(t[k + 1]);
            ok = x.has_value();
            f[k] = x.value_or(0.0f);
        }
        if (ok) {
            id = *v;
            std::copy(f.begin(), f.end(), xyz.begin());
            return true;
        }
    }
    // An id wider than its 8 columns pushes the coordinates right: count them from the right.
    return id_then_xyz(body, 8, id, xyz) ||
           (body.size() > 36 && id_then_xyz(body, body.size() - 36, id, xyz));
}

AsciiInput::AsciiInput(std::shared_ptr<const FileBytes> file, std::size_t offset,
                       std::size_t first_line)
    : file_(std::move(file)), pos_(offset), line_(first_line - 1) {}

void AsciiInput::fail(std::string_view what) const {
    throw FormatError(file_->path().string(), std::max<std::size_t>(line_, 1), std::nullopt,
                      std::string(what));
}

std::optional<std::string_view> AsciiInput::peek_line() const {
    if (at_end()) {
        return std::nullopt;
    }
    const auto text = file_->view();
    auto end = text.find('\n', pos_);
    if (end == std::string_view::npos) {
        end = text.size();
    }
    auto s = text.substr(pos_, end - pos_);
    if (!s.empty() && s.back() == '\r') {
        s.remove_suffix(1);
    }
    return s;
}

std::string_view AsciiInput::line(std::string_view what) {
    if (at_end()) {
        ++line_;
        fail(fmt::format("the file ends where {} was expected", what));
    }
    const auto text = file_->view();
    auto end = text.find('\n', pos_);
    const std::size_t next = end == std::string_view::npos ? text.size() : end + 1;
    if (end == std::string_view::npos) {
        end = text.size();
    }
    auto s = text.substr(pos_, end - pos_);
    if (!s.empty() && s.back() == '\r') {
        s.remove_suffix(1);
    }
    pos_ = next;
    ++line_;
    return s;
}

std::size_t AsciiInput::count_line(std::size_t limit, std::string_view what) {
    const auto text = line(what);
    const auto v = parse_int(text);
    if (!v) {
        fail(fmt::format("expected {} (an integer), found '{}'", what, strip(text)));
    }
    if (*v < 0 || static_cast<std::uint64_t>(*v) > limit) {
        fail(fmt::format("{} is {}, outside 0 .. {} (the most the rest of the file can hold)", what,
                         *v, limit));
    }
    return static_cast<std::size_t>(*v);
}

void AsciiInput::split_floats(std::string_view text, std::span<float> out, int width,
                              std::string_view what) const {
    if (!split_fixed(text, out, width, parse_float) && !split_blanks(text, out, parse_float)) {
        fail(fmt::format("expected {} value{} of {}, found '{}'", out.size(),
                         out.size() == 1 ? "" : "s", what, text.substr(0, 120)));
    }
}

void AsciiInput::split_ints(std::string_view text, std::span<std::int32_t> out, int width,
                            std::string_view what) const {
    auto parse32 = [](std::string_view f) { return parse_int32(f); };
    if (!split_fixed(text, out, width, parse32) && !split_blanks(text, out, parse32)) {
        fail(fmt::format("expected {} integer{} of {}, found '{}'", out.size(),
                         out.size() == 1 ? "" : "s", what, text.substr(0, 120)));
    }
}

void AsciiInput::floats(std::span<float> out, int per_line, int width, std::string_view what) {
    const auto k = static_cast<std::size_t>(per_line);
    for (std::size_t i = 0; i < out.size(); i += k) {
        const std::size_t n = std::min(k, out.size() - i);
        split_floats(line(what), out.subspan(i, n), width, what);
    }
}

void AsciiInput::ints(std::span<std::int32_t> out, int per_line, int width, std::string_view what) {
    const auto k = static_cast<std::size_t>(per_line);
    for (std::size_t i = 0; i < out.size(); i += k) {
        const std::size_t n = std::min(k, out.size() - i);
        split_ints(line(what), out.subspan(i, n), width, what);
    }
}

}  // namespace granary::ensight
