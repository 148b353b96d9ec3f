#include "formats/ensight/number_field.h"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <limits>

namespace granary::ensight {
namespace {

bool is_blank(char c) {
    return c == ' ' || c == '\t' || c == '\r';
}

// Narrows [b, e) to the number: blanks cut off both ends, one leading '+' dropped (from_chars
// refuses it) unless a second sign follows it. False when nothing is left.
bool narrow(const char*& b, const char*& e) {
    while (b < e && is_blank(*b)) {
        ++b;
    }
    while (e > b && is_blank(e[-1])) {
        --e;
    }
    if (b < e && *b == '+' && e - b > 1 && b[1] != '-' && b[1] != '+') {
        ++b;
    }
    return b < e;
}

bool is_mantissa_char(char c) {
    return (c >= '0' && c <= '9') || c == '.';
}

// The Fortran spellings rewritten as 'e' into `buf`: the first D/d, or else the first sign that
// follows a digit or point (the letterless exponent). False when neither is there, or the field
// is too long to be a number anyway.
template <std::size_t N>
bool rewrite_exponent(const char* b, const char* e, std::array<char, N>& buf, std::size_t& out) {
    const auto n = static_cast<std::size_t>(e - b);
    if (n + 1 > buf.size()) {
        return false;
    }
    out = 0;
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
        const char c = b[i];
        if (!changed && (c == 'd' || c == 'D')) {
            buf[out++] = 'e';
            changed = true;
            continue;
        }
        if (!changed && (c == 'e' || c == 'E')) {
            return false;  // a plain exponent the fast path refused: not a number
        }
        if (!changed && (c == '+' || c == '-') && i > 0 && is_mantissa_char(b[i - 1])) {
            buf[out++] = 'e';
            changed = true;
        }
        buf[out++] = c;
    }
    return changed;
}

template <typename T>
bool parse_real(const char* b, const char* e, T& v) {
    if (!narrow(b, e)) {
        return false;
    }
    // The plain spelling takes this path alone: no copy, one fast_float call.
    const auto r = fast_float::from_chars(b, e, v);
    if (r.ptr == e && r.ec == std::errc()) {
        return true;
    }
    std::array<char, 64> buf{};
    std::size_t n = 0;
    if (!rewrite_exponent(b, e, buf, n)) {
        return false;
    }
    const auto f = fast_float::from_chars(buf.data(), buf.data() + n, v);
    return f.ptr == buf.data() + n && f.ec == std::errc();
}

}  // namespace

std::string_view next_blank_field(std::string_view text, std::size_t& at) {
    while (at < text.size() && is_blank(text[at])) {
        ++at;
    }
    const std::size_t start = at;
    while (at < text.size() && !is_blank(text[at])) {
        ++at;
    }
    return text.substr(start, at - start);
}

bool parse_float_field(const char* b, const char* e, float& v) {
    return parse_real(b, e, v);
}

bool parse_double_field(const char* b, const char* e, double& v) {
    return parse_real(b, e, v);
}

bool parse_int_field(const char* b, const char* e, std::int64_t& v) {
    if (!narrow(b, e)) {
        return false;
    }
    const auto r = std::from_chars(b, e, v);
    return r.ptr == e && r.ec == std::errc();
}

bool parse_int32_field(const char* b, const char* e, std::int32_t& v) {
    std::int64_t wide = 0;
    if (!parse_int_field(b, e, wide) || wide < std::numeric_limits<std::int32_t>::min() ||
        wide > std::numeric_limits<std::int32_t>::max()) {
        return false;
    }
    v = static_cast<std::int32_t>(wide);
    return true;
}

std::optional<float> parse_float(std::string_view field) {
    float v = 0.0f;
    return parse_float_field(field.data(), field.data() + field.size(), v) ? std::optional(v)
                                                                           : std::nullopt;
}

bool parse_float_fields(std::string_view text, std::size_t width, std::span<float> out) {
    for (std::size_t k = 0; k < out.size(); ++k) {
        const std::size_t at = std::min(k * width, text.size());
        const std::size_t end = std::min(at + width, text.size());
        if (!parse_real(text.data() + at, text.data() + end, out[k])) {
            return false;
        }
    }
    return true;
}

namespace {

// Blank-separated reals: how many, the first `out.size()` stored; nullopt at a non-number.
std::optional<std::size_t> parse_blank_separated(std::string_view text, std::span<float> out) {
    std::size_t n = 0;
    std::size_t at = 0;
    for (auto f = next_blank_field(text, at); !f.empty(); f = next_blank_field(text, at), ++n) {
        float dummy = 0.0f;
        if (!parse_real(f.data(), f.data() + f.size(), n < out.size() ? out[n] : dummy)) {
            return std::nullopt;
        }
    }
    return n;
}

}  // namespace

std::optional<std::size_t> parse_float_line(std::string_view text, std::size_t width,
                                            std::span<float> out) {
    if (width > 0 && text.size() % width == 0) {
        const std::size_t k = text.size() / width;
        bool ok = true;
        const char* p = text.data();
        for (std::size_t i = 0; i < k && ok; ++i, p += width) {
            float dummy = 0.0f;
            ok = parse_real(p, p + width, i < out.size() ? out[i] : dummy);
        }
        if (ok) {
            return k;
        }
    }
    return parse_blank_separated(text, out);
}

std::optional<double> parse_double(std::string_view field) {
    double v = 0.0;
    return parse_double_field(field.data(), field.data() + field.size(), v) ? std::optional(v)
                                                                            : std::nullopt;
}

std::optional<std::int64_t> parse_int(std::string_view field) {
    std::int64_t v = 0;
    return parse_int_field(field.data(), field.data() + field.size(), v) ? std::optional(v)
                                                                         : std::nullopt;
}

std::optional<std::int32_t> parse_int32(std::string_view field) {
    std::int32_t v = 0;
    return parse_int32_field(field.data(), field.data() + field.size(), v) ? std::optional(v)
                                                                           : std::nullopt;
}

}  // namespace granary::ensight
