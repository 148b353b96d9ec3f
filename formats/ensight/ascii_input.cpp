#include "formats/ensight/ascii_input.h"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <charconv>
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

}  // namespace

std::optional<float> parse_float(std::string_view field) {
    field = strip(field);
    if (field.empty()) {
        return std::nullopt;
    }
    float v = 0.0f;
    const auto r = fast_float::from_chars(field.data(), field.data() + field.size(), v);
    if (r.ec != std::errc() || r.ptr != field.data() + field.size()) {
        return std::nullopt;
    }
    return v;
}

std::optional<std::int64_t> parse_int(std::string_view field) {
    field = strip(field);
    if (!field.empty() && field.front() == '+') {
        field.remove_prefix(1);
    }
    std::int64_t v = 0;
    const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
    if (field.empty() || r.ec != std::errc() || r.ptr != field.data() + field.size()) {
        return std::nullopt;
    }
    return v;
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
    auto parse32 = [](std::string_view f) -> std::optional<std::int64_t> {
        const auto v = parse_int(f);
        if (!v || *v < INT32_MIN || *v > INT32_MAX) {
            return std::nullopt;
        }
        return v;
    };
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
