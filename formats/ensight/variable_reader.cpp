#include "formats/ensight/variable_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "core/error.h"
#include "formats/ensight/ascii_input.h"
#include "formats/ensight/binary_input.h"
#include "formats/ensight/number_field.h"
#include "formats/ensight/step_cursor.h"

namespace granary::ensight {
namespace {

constexpr float kUndefined = std::numeric_limits<float>::quiet_NaN();
constexpr std::size_t kField = 12;  // %12.5e

// ---------------------------------------------------------------------------------------------
// Text helpers

bool is_blank(char c) {
    return c == ' ' || c == '\t' || c == '\r';
}

std::string_view trim(std::string_view s) {
    std::size_t b = 0;
    std::size_t e = s.size();
    while (b < e && is_blank(s[b])) {
        ++b;
    }
    while (e > b && is_blank(s[e - 1])) {
        --e;
    }
    return s.substr(b, e - b);
}

std::string_view rtrim(std::string_view s) {
    std::size_t e = s.size();
    while (e > 0 && is_blank(s[e - 1])) {
        --e;
    }
    return s.substr(0, e);
}

char lower(char c) {
    return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                              [](char x, char y) { return lower(x) == lower(y); });
}

/// The first blank-separated word of `s` and the trimmed rest.
std::pair<std::string_view, std::string_view> split_word(std::string_view s) {
    s = trim(s);
    std::size_t i = 0;
    while (i < s.size() && !is_blank(s[i])) {
        ++i;
    }
    return {s.substr(0, i), trim(s.substr(i))};
}

bool is_part_keyword(std::string_view s) {
    return iequals(split_word(s).first, "part");
}

std::string shorten(std::string_view s) {
    return std::string(s.substr(0, 80));
}

const char* plural(std::size_t n) {
    return n == 1 ? "" : "s";
}

// ---------------------------------------------------------------------------------------------
// Number lines (the fields themselves: number_field.h)

bool parse_int_text(std::string_view s, std::int32_t& v) {
    return parse_int32_field(s.data(), s.data() + s.size(), v);
}

// ---------------------------------------------------------------------------------------------
// Byte order of arrays that no count announces

std::uint32_t load32(const char* p, ByteOrder order) {
    std::uint32_t v = 0;
    std::memcpy(&v, p, 4);
    if ((order == ByteOrder::big) != (std::endian::native == std::endian::big)) {
        v = __builtin_bswap32(v);
    }
    return v;
}

/// How far a float's binary exponent lies from 1: real data sit near it, while the same bytes
/// read in the wrong order give huge, tiny, denormal or non-finite values.
unsigned implausibility(std::uint32_t raw) {
    const unsigned e = (raw >> 23) & 0xFFu;
    if (e == 0) {
        return (raw & 0x7FFFFFu) == 0 ? 0u : 150u;  // zero, or a denormal
    }
    if (e == 0xFFu) {
        return 150u;  // inf or NaN
    }
    return e > 127u ? e - 127u : 127u - e;
}

/// The byte order in which the `n` floats at `p` look more like data: a spread of up to 4096
/// of them, or all when those do not decide. nullopt when nothing decides (all zero, say:
/// such bytes read the same either way).
std::optional<ByteOrder> guess_float_order(const char* p, std::size_t n) {
    auto score = [&](std::size_t stride) {
        std::uint64_t little = 0;
        std::uint64_t big = 0;
        for (std::size_t i = 0; i < n; i += stride) {
            little += implausibility(load32(p + 4 * i, ByteOrder::little));
            big += implausibility(load32(p + 4 * i, ByteOrder::big));
        }
        return std::pair{little, big};
    };
    auto [little, big] = score(std::max<std::size_t>(1, n / 4096));
    if (little == big && n > 4096) {
        std::tie(little, big) = score(1);
    }
    if (little == big) {
        return std::nullopt;
    }
    return big < little ? ByteOrder::big : ByteOrder::little;
}

// ---------------------------------------------------------------------------------------------
// A cursor over one step of a variable or measured file, ASCII or binary.

class Cursor {
  public:
    explicit Cursor(const StepSource& source) : file_(source.file) {
        check_step_source(source, "variable reader");
        bool in_step = false;
        if (source.encoding == Encoding::ascii) {
            ascii_.emplace(open_ascii_step(source, in_step));
            return;
        }
        framing_ =
            source.encoding == Encoding::fortran_binary ? Framing::fortran : Framing::c_binary;
        bin_.emplace(open_binary_step(source, in_step));
    }

    [[nodiscard]] bool binary() const { return bin_.has_value(); }
    [[nodiscard]] bool fortran() const { return framing_ == Framing::fortran; }
    AsciiInput& ascii() { return *ascii_; }
    BinaryInput& bin() { return *bin_; }
    [[nodiscard]] std::optional<ByteOrder> byte_order() const {
        return bin_ ? bin_->byte_order() : std::nullopt;
    }

    [[noreturn]] void fail(std::string_view what) const {
        if (bin_) {
            bin_->fail(what);
        }
        ascii_->fail(what);
    }

    /// A description: one line as it is, or one 80-byte string.
    std::string description(std::string_view what) {
        if (bin_) {
            return bin_->string80(what);
        }
        return std::string(trim(ascii_->line(what)));
    }

    /// The next keyword (blank lines skipped in ASCII), trimmed; nullopt at the end of the file.
    std::optional<std::string> peek_keyword() {
        if (bin_) {
            return bin_->peek_string80();
        }
        skip_blank_lines();
        const auto l = ascii_->peek_line();
        return l ? std::optional<std::string>(trim(*l)) : std::nullopt;
    }

    std::string keyword(std::string_view what) {
        if (bin_) {
            return bin_->string80(what);
        }
        skip_blank_lines();
        return std::string(trim(ascii_->line(what)));
    }

    /// True at the end of the file or of the step (END TIME STEP next, not consumed).
    bool at_step_end() {
        if (bin_ && bin_->at_end()) {
            return true;
        }
        const auto k = peek_keyword();
        if (!k) {
            // ASCII: nothing but blank lines left. Binary: a stub shorter than a string is a
            // truncated file, reported by the caller's next read.
            return ascii_.has_value();
        }
        return is_end_step(*k);
    }

    /// Consumes END TIME STEP if it comes next.
    void finish_step() {
        const auto k = peek_keyword();
        if (k && is_end_step(*k)) {
            keyword("END TIME STEP");
        }
    }

    /// Gold's part number: an int (binary, deciding the byte order through `plausible`) or a
    /// line holding one integer.
    template <typename Plausible>
    std::int32_t part_number(Plausible plausible) {
        if (bin_) {
            bin_->decide_order(plausible);
            return bin_->int32("the part number");
        }
        skip_blank_lines();
        const auto text = ascii_->line("the part number");
        std::int32_t v = 0;
        if (!parse_int_text(text, v)) {
            ascii_->fail(fmt::format("expected the part number (an integer), found '{}'",
                                     shorten(trim(text))));
        }
        return v;
    }

    /// A count of items that must follow (`limit` at most), each taking ≥ 2 bytes in ASCII.
    std::size_t count(std::size_t limit, std::string_view what) {
        std::size_t n = 0;
        if (bin_) {
            n = bin_->count(4, what);
        } else {
            skip_blank_lines();
            n = ascii_->count_line((file_->size() - ascii_->offset()) / 2 + 1, what);
        }
        if (n > limit) {
            fail(fmt::format("{} is {}, more than the {} there are", what, n, limit));
        }
        return n;
    }

    /// Integers: one int32 array, or blank-separated integers on as many lines as needed.
    void ints(std::span<std::int32_t> out, std::string_view what) {
        if (bin_) {
            bin_->int32s(out, what);
            return;
        }
        std::size_t n = 0;
        while (n < out.size()) {
            if (!skip_blank_lines()) {
                ascii_->fail(fmt::format("expected {} integer{} of {}, found {}: the file ends",
                                         out.size(), plural(out.size()), what, n));
            }
            const auto text = ascii_->line(what);
            std::size_t at = 0;
            for (auto f = next_blank_field(text, at); !f.empty(); f = next_blank_field(text, at)) {
                if (n == out.size()) {
                    ascii_->fail(fmt::format("more than the {} integer{} of {} expected",
                                             out.size(), plural(out.size()), what));
                }
                if (!parse_int32_field(f.data(), f.data() + f.size(), out[n])) {
                    ascii_->fail(fmt::format("expected {} integer{} of {}, found {} and then '{}'",
                                             out.size(), plural(out.size()), what, n, shorten(f)));
                }
                ++n;
            }
        }
    }

    /// Floats: one float32 array (one record), or numbers on as many lines as needed (12-column
    /// fields, or blank-separated). `allow_extra`: the last line may hold more than needed.
    void floats(std::span<float> out, std::string_view what, bool allow_extra = false) {
        if (bin_) {
            binary_floats(out, what);
        } else {
            ascii_floats(out, what, allow_extra);
        }
    }

    /// Replaces `out` with `n` values; binary arrays go straight from the file into `out`.
    void float_vector(std::vector<float>& out, std::size_t n, std::string_view what) {
        if (bin_) {
            // The same checks as binary_floats, without a zero-filled array to read into.
            const std::size_t framing = fortran() ? 8 : 0;
            if (n * 4 + framing > bin_->bytes_left()) {
                out.resize(n);
                binary_floats(out, what);  // reports the shortfall
            }
            decide_float_order(n);
            bin_->read_into(out, n, what);
            return;
        }
        out.resize(n);
        ascii_floats(out, what, false);
    }

    float one_float(std::string_view what) {
        float v = 0.0f;
        floats(std::span<float>(&v, 1), what);
        return v;
    }

    /// Decides an unknown byte order from the floats that follow (at most `n` of them); stays
    /// undecided (reading little-endian) while they do not tell.
    void decide_float_order(std::size_t n) {
        if (!bin_ || bin_->byte_order()) {
            return;
        }
        const std::size_t skip = fortran() ? 4 : 0;
        const std::size_t left = bin_->bytes_left();
        const std::size_t avail = left > skip ? (left - skip) / 4 : 0;
        const auto order =
            guess_float_order(file_->data() + bin_->offset() + skip, std::min(n, avail));
        if (order) {
            bin_.emplace(file_, framing_, order, bin_->offset());
        }
    }

    /// Skips what follows up to the next `part` keyword, END TIME STEP or the end of the file.
    void skip_to_next_part() {
        if (ascii_) {
            while (skip_blank_lines()) {
                const auto l = *ascii_->peek_line();
                if (is_part_keyword(l) || is_end_step(l)) {
                    return;
                }
                ascii_->line("a section to skip");
            }
            return;
        }
        const std::size_t size = file_->size();
        const std::size_t lead = fortran() ? 4 : 0;
        for (std::size_t p = bin_->offset(); p + lead + 80 <= size; p += 4) {
            const char* s = file_->data() + p + lead;
            if (s[0] != 'p' && s[0] != 'P' && s[0] != 'E' && s[0] != 'e') {
                continue;
            }
            if (fortran() &&
                load32(file_->data() + p, bin_->byte_order().value_or(ByteOrder::little)) != 80) {
                continue;
            }
            std::string_view text(s, 80);
            text = text.substr(0, std::min(text.find('\0'), text.size()));
            if (is_part_keyword(text) || is_end_step(text)) {
                bin_->seek(p);
                return;
            }
        }
        bin_->seek(size);
    }

  private:
    /// Consumes blank lines; false at the end of the file.
    bool skip_blank_lines() {
        while (true) {
            const auto l = ascii_->peek_line();
            if (!l) {
                return false;
            }
            if (!trim(*l).empty()) {
                return true;
            }
            ascii_->line("a blank line");
        }
    }

    void binary_floats(std::span<float> out, std::string_view what) {
        const std::size_t framing = fortran() ? 8 : 0;
        const std::size_t need = out.size() * 4 + framing;
        if (need > bin_->bytes_left()) {
            const std::size_t left = bin_->bytes_left();
            const std::size_t found = left > framing ? (left - framing) / 4 : 0;
            bin_->fail(fmt::format(
                "expected {} value{} of {} ({} bytes{}), but only {} bytes are "
                "left: {} value{} found",
                out.size(), plural(out.size()), what, out.size() * 4,
                fortran() ? " and 8 of Fortran record markers" : "", left, found, plural(found)));
        }
        decide_float_order(out.size());
        bin_->float32s(out, what);
    }

    void ascii_floats(std::span<float> out, std::string_view what, bool allow_extra) {
        auto& in = *ascii_;
        std::size_t n = 0;
        while (n < out.size()) {
            if (in.at_end()) {
                in.fail(fmt::format("expected {} value{} of {}, found {}: the file ends",
                                    out.size(), plural(out.size()), what, n));
            }
            const auto body = rtrim(in.line(what));
            if (body.empty()) {
                continue;
            }
            const auto k = parse_float_line(body, kField, out.subspan(n));
            if (!k) {
                in.fail(fmt::format("expected {} value{} of {}, found {} and then '{}'", out.size(),
                                    plural(out.size()), what, n, shorten(trim(body))));
            }
            if (*k > out.size() - n && !allow_extra) {
                in.fail(
                    fmt::format("this line holds {} values, but only {} more of the {} "
                                "values of {} were expected",
                                *k, out.size() - n, out.size(), what));
            }
            n += std::min(*k, out.size() - n);
        }
    }

    std::shared_ptr<const FileBytes> file_;
    Framing framing_ = Framing::c_binary;
    std::optional<AsciiInput> ascii_;
    std::optional<BinaryInput> bin_;
};

// ---------------------------------------------------------------------------------------------
// Shared pieces of the model-variable readers

std::size_t check_components(int components) {
    if (components != 1 && components != 3 && components != 6 && components != 9) {
        throw ValueError(fmt::format(
            "variables have 1, 3, 6 (symmetric tensor) or 9 components, not {}", components));
    }
    return static_cast<std::size_t>(components);
}

/// Part number → index into `parts` (the first part of a number wins).
std::unordered_map<std::int32_t, std::size_t> index_parts(std::span<const Part> parts) {
    std::unordered_map<std::int32_t, std::size_t> index;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        index.emplace(parts[i].number, i);
    }
    return index;
}

std::string part_list(std::span<const Part> parts) {
    std::string s;
    for (std::size_t i = 0; i < parts.size() && i < 20; ++i) {
        s += (i ? ", " : "") + std::to_string(parts[i].number);
    }
    if (parts.size() > 20) {
        s += ", ...";
    }
    return s.empty() ? "none" : s;
}

enum class Qualifier { none, undef, partial };

Qualifier parse_qualifier(Cursor& in, std::string_view rest, std::string_view section) {
    if (rest.empty()) {
        return Qualifier::none;
    }
    if (iequals(rest, "undef")) {
        return Qualifier::undef;
    }
    if (iequals(rest, "partial")) {
        return Qualifier::partial;
    }
    in.fail(fmt::format("unknown qualifier '{}' after '{}' (expected undef or partial)",
                        shorten(rest), section));
}

/// One Gold section's values for `n` items (nodes, or elements of a block), `nc` component
/// blocks, stored interleaved into `out` (n * nc values; left as they are where undefined).
void read_gold_values(Cursor& in, Qualifier q, std::size_t n, std::size_t nc, std::span<float> out,
                      std::string_view what) {
    float undef = 0.0f;
    std::vector<std::int32_t> index;
    std::size_t m = n;
    if (q == Qualifier::undef) {
        undef = in.one_float(fmt::format("the undef value of {}", what));
    } else if (q == Qualifier::partial) {
        m = in.count(n, fmt::format("the partial count of {}", what));
        index.resize(m);
        in.ints(index, fmt::format("the partial indices of {}", what));
        for (const auto i : index) {
            if (i < 1 || static_cast<std::size_t>(i) > n) {
                in.fail(fmt::format("partial index {} of {} is outside 1 .. {}", i, what, n));
            }
        }
    }
    std::vector<float> block(m);
    for (std::size_t c = 0; c < nc; ++c) {
        const auto label =
            nc == 1 ? std::string(what) : fmt::format("component {} of {}", c + 1, what);
        in.floats(block, label);
        if (q == Qualifier::undef) {
            for (auto& v : block) {
                if (v == undef) {
                    v = kUndefined;
                }
            }
        }
        if (q == Qualifier::partial) {
            for (std::size_t j = 0; j < m; ++j) {
                out[(static_cast<std::size_t>(index[j]) - 1) * nc + c] = block[j];
            }
        } else {
            for (std::size_t j = 0; j < m; ++j) {
                out[j * nc + c] = block[j];
            }
        }
    }
}

/// Reads the Gold part number, deciding an unknown byte order from it.
std::int32_t gold_part_number(Cursor& in,
                              const std::unordered_map<std::int32_t, std::size_t>& index) {
    return in.part_number(
        [&](std::int32_t v) { return index.count(v) > 0 || (v > 0 && v < 65536); });
}

/// EnSight 6's "part N".
std::int32_t es6_part_number(Cursor& in, std::string_view keyword) {
    const auto [word, rest] = split_word(keyword);
    std::int32_t v = 0;
    if (!iequals(word, "part") || !parse_int_text(rest, v)) {
        in.fail(fmt::format("expected 'part <number>', found '{}'", shorten(keyword)));
    }
    return v;
}

std::size_t part_index(Cursor& in, const std::unordered_map<std::int32_t, std::size_t>& index,
                       std::span<const Part> parts, std::int32_t number) {
    const auto it = index.find(number);
    if (it == index.end()) {
        in.fail(
            fmt::format("part {} is not in the geometry (parts: {})", number, part_list(parts)));
    }
    return it->second;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

MeasuredGeometry read_measured_geometry(const StepSource& source) {
    MeasuredGeometry g;
    read_measured_geometry(source, g);
    return g;
}

void read_measured_geometry(const StepSource& source, MeasuredGeometry& g) {
    Cursor in(source);
    g.byte_order.reset();
    g.description = in.description("the description");
    const auto keyword = in.keyword("'particle coordinates'");
    if (!iequals(trim(keyword), "particle coordinates")) {
        in.fail(fmt::format("expected 'particle coordinates', found '{}'", shorten(keyword)));
    }
    auto& p = g.particles;
    if (in.binary()) {
        auto& b = in.bin();
        // Each particle: an int32 id and three float32s.
        const std::size_t np = b.count(16, "the particle count");
        b.read_into(p.ids, np, "the particle ids");
        b.read_into(p.xyz, 3 * np, "the particle coordinates");
        g.byte_order = b.byte_order();
    } else {
        auto& a = in.ascii();
        // The shortest particle line is "1 0 0 0" and its line end.
        const std::size_t np =
            a.count_line((a.file().size() - a.offset() + 1) / 8, "the particle count");
        p.ids.resize(np);
        p.xyz.resize(3 * np);
        for (std::size_t i = 0; i < np; ++i) {
            if (a.at_end()) {
                a.fail(fmt::format("expected {} particle line{}, found {}: the file ends", np,
                                   plural(np), i));
            }
            const auto body = rtrim(a.line("a particle line"));
            if (!split_node_line(body, true, p.ids[i],
                                 std::span<float, 3>(p.xyz.data() + 3 * i, 3))) {
                a.fail(
                    fmt::format("expected particle {} of {}: an id (%8d) and x y z (%12.5e), "
                                "found '{}'",
                                i + 1, np, shorten(body)));
            }
        }
    }
    in.finish_step();
    if (in.binary()) {
        g.end_offset = in.bin().offset();
        g.end_line = 1;
    } else {
        g.end_offset = in.ascii().offset();
        g.end_line = in.ascii().line_number() + 1;
    }
}

std::vector<float> read_measured_variable(const StepSource& source, std::size_t count,
                                          int components) {
    std::vector<float> values;
    read_measured_variable(source, count, components, values);
    return values;
}

void read_measured_variable(const StepSource& source, std::size_t count, int components,
                            std::vector<float>& into) {
    if (components < 1 || components > 9) {
        throw ValueError(
            fmt::format("measured variables have 1 to 9 components, not {}", components));
    }
    Cursor in(source);
    in.description("the description");
    const auto nc = static_cast<std::size_t>(components);
    if (count > std::numeric_limits<std::size_t>::max() / (4 * nc)) {
        throw ValueError(fmt::format("measured variable: {} particles is too many", count));
    }
    const std::size_t n = count * nc;
    // Check the size before allocating: ASCII values take at least 2 bytes each.
    const std::size_t left =
        in.binary() ? in.bin().bytes_left() : (source.file->size() - in.ascii().offset() + 1) / 2;
    if ((in.binary() && n * 4 > left) || (!in.binary() && n > left)) {
        const std::string what = fmt::format("{} value{} ({} particle{} x {} component{})", n,
                                             plural(n), count, plural(count), nc, plural(nc));
        if (in.binary()) {
            in.fail(
                fmt::format("expected {} ({} bytes), but only {} bytes are left: {} values "
                            "found",
                            what, n * 4, left, left / 4));
        }
        in.fail(fmt::format("expected {}, but the rest of the file cannot hold that many", what));
    }
    in.float_vector(into, n, "the measured variable");
}

std::vector<std::vector<float>> read_node_variable(const StepSource& source, Dialect dialect,
                                                   std::span<const Part> parts, int components) {
    const std::size_t nc = check_components(components);
    std::vector<std::vector<float>> out(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
        out[i].assign(parts[i].node_count() * nc, kUndefined);
    }

    if (dialect == Dialect::ensight6) {
        // Where each part's nodes sit in the global list: source_nodes, or (for a part without
        // them, as built by hand) right after all the previous parts' nodes.
        std::vector<std::size_t> base(parts.size());
        std::size_t global = 0;
        std::size_t running = 0;
        for (std::size_t i = 0; i < parts.size(); ++i) {
            const auto& p = parts[i];
            base[i] = running;
            running += p.node_count();
            if (p.source_nodes.empty()) {
                global = std::max(global, running);
            } else if (p.source_nodes.size() != p.node_count()) {
                throw ValueError(fmt::format("part {}: {} source nodes for {} nodes", p.number,
                                             p.source_nodes.size(), p.node_count()));
            } else {
                for (const auto s : p.source_nodes) {
                    if (s < 0) {
                        throw ValueError(
                            fmt::format("part {}: negative source node {}", p.number, s));
                    }
                    global = std::max(global, static_cast<std::size_t>(s) + 1);
                }
            }
        }
        Cursor in(source);
        in.description("the description");
        std::vector<float> list;
        const std::size_t need = global * nc;
        if (in.binary() && in.fortran()) {
            // One record holds the whole list; it may cover nodes no part uses.
            auto& b = in.bin();
            if (b.bytes_left() < 4) {
                b.fail(
                    fmt::format("expected the record of {} node values, but only {} bytes "
                                "are left",
                                need, b.bytes_left()));
            }
            const auto at = b.file().data() + b.offset();
            const auto order = b.byte_order().value_or(ByteOrder::little);
            const std::size_t marker = load32(at, order);
            if (marker % 4 != 0 || marker / 4 < need || marker + 8 > b.bytes_left()) {
                b.fail(
                    fmt::format("expected a record of at least {} node values ({} bytes), "
                                "found a record marker of {} bytes with {} bytes left",
                                need, need * 4, marker, b.bytes_left()));
            }
            list.resize(marker / 4);
            in.floats(list, "the node values");
        } else {
            list.resize(need);
            in.floats(list, "the node values", /*allow_extra=*/true);
        }
        for (std::size_t i = 0; i < parts.size(); ++i) {
            const auto& p = parts[i];
            for (std::size_t j = 0; j < p.node_count(); ++j) {
                const std::size_t g = p.source_nodes.empty()
                                          ? base[i] + j
                                          : static_cast<std::size_t>(p.source_nodes[j]);
                std::copy_n(list.begin() + static_cast<std::ptrdiff_t>(g * nc), nc,
                            out[i].begin() + static_cast<std::ptrdiff_t>(j * nc));
            }
        }
        // Structured parts' `part`/`block` sections may follow; they are not read.
        return out;
    }

    Cursor in(source);
    in.description("the description");
    const auto index = index_parts(parts);
    while (!in.at_step_end()) {
        const auto word = in.keyword("'part'");
        if (!is_part_keyword(word)) {
            in.fail(
                fmt::format("expected 'part' or the end of the step, found '{}'", shorten(word)));
        }
        const std::int32_t number = gold_part_number(in, index);
        if (in.at_step_end()) {
            break;
        }
        const auto next = in.peek_keyword();
        if (next && is_part_keyword(*next)) {
            continue;  // a part with no section: its values stay undefined
        }
        const auto section = in.keyword("'coordinates' or 'block'");
        const auto [kw, rest] = split_word(section);
        if (iequals(kw, "block")) {
            if (index.count(number) > 0) {
                in.fail(
                    fmt::format("part {} is unstructured in the geometry, but the file gives "
                                "it a '{}' section",
                                number, shorten(section)));
            }
            in.skip_to_next_part();  // a structured part, not decoded
            continue;
        }
        if (!iequals(kw, "coordinates")) {
            in.fail(fmt::format("expected 'coordinates' for part {}, found '{}'", number,
                                shorten(section)));
        }
        const std::size_t i = part_index(in, index, parts, number);
        const auto q = parse_qualifier(in, rest, section);
        read_gold_values(in, q, parts[i].node_count(), nc, out[i],
                         fmt::format("part {}'s {} nodes", number, parts[i].node_count()));
    }
    return out;
}

std::vector<std::vector<float>> read_element_variable(const StepSource& source, Dialect dialect,
                                                      std::span<const Part> parts, int components) {
    const std::size_t nc = check_components(components);
    std::vector<std::vector<float>> out(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
        std::size_t n = 0;
        for (const auto& b : parts[i].blocks) {
            n += b.element_count();
        }
        out[i].assign(n * nc, kUndefined);
    }
    const auto index = index_parts(parts);
    const bool gold = dialect == Dialect::gold;

    Cursor in(source);
    in.description("the description");
    while (!in.at_step_end()) {
        const auto word = in.keyword("'part'");
        if (!is_part_keyword(word)) {
            in.fail(
                fmt::format("expected 'part' or the end of the step, found '{}'", shorten(word)));
        }
        const std::int32_t number = gold ? gold_part_number(in, index) : es6_part_number(in, word);
        const auto found = index.find(number);
        // The k-th section of a type goes to the part's k-th block of that type.
        std::array<std::size_t, 17> used{};
        while (!in.at_step_end()) {
            const auto next = in.peek_keyword();
            if (next && is_part_keyword(*next)) {
                break;
            }
            const auto section = in.keyword("an element type");
            const auto [kw, rest] = split_word(section);
            if (iequals(kw, "block")) {
                if (found != index.end()) {
                    in.fail(
                        fmt::format("part {} is unstructured in the geometry, but the file "
                                    "gives it a '{}' section",
                                    number, shorten(section)));
                }
                in.skip_to_next_part();  // a structured part, not decoded
                break;
            }
            const std::size_t pi = part_index(in, index, parts, number);
            const auto& part = parts[pi];
            const auto type = element_type_from_keyword(kw);
            if (!type) {
                in.fail(fmt::format("expected an element type for part {}, found '{}'", number,
                                    shorten(section)));
            }
            const auto t = static_cast<std::size_t>(*type);
            // Find the block: the (used[t] + 1)-th block of this type, and its first element.
            std::size_t first = 0;
            std::size_t seen = 0;
            const ElementBlock* block = nullptr;
            for (const auto& b : part.blocks) {
                if (b.type == *type && seen++ == used[t]) {
                    block = &b;
                    break;
                }
                first += b.element_count();
            }
            if (!block) {
                in.fail(seen == 0
                            ? fmt::format("part {} has no {} elements in the geometry", number, kw)
                            : fmt::format("part {} has {} {} block{} in the geometry, and the "
                                          "file has more {} sections",
                                          number, seen, kw, plural(seen), kw));
            }
            ++used[t];
            const std::size_t n = block->element_count();
            const auto what = fmt::format("part {}'s {} {} elements", number, n, kw);
            auto dest = std::span<float>(out[pi]).subspan(first * nc, n * nc);
            if (gold) {
                read_gold_values(in, parse_qualifier(in, rest, section), n, nc, dest, what);
            } else {
                if (!rest.empty()) {
                    in.fail(
                        fmt::format("unexpected '{}' after '{}' (EnSight 6 has no undef or "
                                    "partial values)",
                                    shorten(rest), kw));
                }
                in.floats(dest, what);
            }
        }
    }
    return out;
}

}  // namespace granary::ensight
