// GeometryTokens over an ASCII geometry file (ensight-format.md §3.1, §4.1): one item per line,
// integers in %8d (EnSight 6) or %10d (Gold) columns, reals in %12.5e columns, with a blank-split
// fallback (ascii_input.h). Errors name the file and line.

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "formats/ensight/ascii_input.h"
#include "formats/ensight/geometry_tokens.h"
#include "formats/ensight/step_cursor.h"

namespace granary::ensight {
namespace {

// Characters a structured block's number lines may hold.
bool numeric_line(std::string_view s) {
    return std::all_of(s.begin(), s.end(), [](char c) {
        return (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E' ||
               c == 'd' || c == 'D' || c == ' ' || c == '\t' || c == '\r';
    });
}

class AsciiGeometryTokens final : public GeometryTokens {
  public:
    AsciiGeometryTokens(const StepSource& source, Dialect dialect)
        : in_(open_ascii_step(source, in_step_)),
          dialect_(dialect),
          iw_(dialect == Dialect::ensight6 ? 8 : 10) {}

    [[nodiscard]] bool in_step() const override { return in_step_; }
    [[nodiscard]] bool line_based() const override { return true; }

    std::optional<std::string> next_keyword(std::string_view what) override {
        if (!skip_blank_lines()) {
            return std::nullopt;
        }
        return lower_trim(in_.line(what));
    }

    std::optional<std::string> peek_keyword() override {
        if (!skip_blank_lines()) {
            return std::nullopt;
        }
        return lower_trim(*in_.peek_line());
    }

    std::string text(std::string_view what) override {
        return std::string(trim_blanks(in_.line(what)));
    }

    int part_number(bool /*node_ids*/, std::string_view what) override {
        const auto text = in_.line(what);
        const auto v = parse_int32(text);
        if (!v) {
            in_.fail(fmt::format("expected {}, found '{}'", what, trim_blanks(text)));
        }
        return *v;
    }

    std::size_t count(std::size_t values_per_item, std::string_view what) override {
        return in_.count_line(values_left() / values_per_item, what);
    }

    std::size_t node_count(bool ids, std::string_view what) override {
        return count(ids ? 4 : 3, what);
    }

    // Each number needs a character and a separator (blank or line end), except the very last:
    // a count implying more cannot be right, so nothing is allocated from it.
    [[nodiscard]] std::size_t values_left() const override {
        return (in_.file().size() - std::min(in_.offset(), in_.file().size()) + 1) / 2;
    }

    ArraySpot floats(std::span<float> out, std::size_t per_row, std::string_view what) override {
        const ArraySpot spot{in_.line_number() + 1, per_row, {}};
        in_.floats(out, static_cast<int>(per_row), 12, what);
        return spot;
    }

    ArraySpot ints(std::span<std::int32_t> out, std::size_t per_row,
                   std::string_view what) override {
        const ArraySpot spot{in_.line_number() + 1, per_row, {}};
        in_.ints(out, static_cast<int>(per_row), iw_, what);
        return spot;
    }

    ArraySpot int_rows(std::span<std::int32_t> out, std::span<const std::int32_t> rows,
                       std::string_view what) override {
        const ArraySpot spot{in_.line_number() + 1, 1, rows};
        std::size_t at = 0;
        for (const auto n : rows) {
            const auto row = out.subspan(at, static_cast<std::size_t>(n));
            in_.split_ints(in_.line(what), row, iw_, what);
            at += row.size();
        }
        return spot;
    }

    ArraySpot node_table(std::span<std::int32_t> ids, std::span<float> xyz,
                         std::string_view what) override;
    ArraySpot element_table(std::span<std::int32_t> ids, std::span<std::int32_t> conn,
                            std::size_t npe, std::string_view ids_what,
                            std::string_view conn_what) override;
    void skip_structured(const BlockShape& shape, const StructuredSizes& sizes,
                         std::string_view what) override;

    void finish(Geometry& g) const override {
        g.end_offset = in_.offset();
        g.end_line = in_.line_number() + 1;
    }

    [[noreturn]] void fail(std::string_view what) const override { in_.fail(what); }

    [[noreturn]] void fail_at(const ArraySpot& spot, std::size_t index,
                              std::string_view what) const override {
        std::size_t line = spot.start + index / std::max<std::size_t>(spot.per_row, 1);
        if (!spot.rows.empty()) {
            std::size_t row = 0;
            for (std::size_t seen = 0; row < spot.rows.size(); ++row) {
                seen += static_cast<std::size_t>(spot.rows[row]);
                if (index < seen) {
                    break;
                }
            }
            line = spot.start + row;
        }
        throw FormatError(in_.file().path().string(), line, std::nullopt, std::string(what));
    }

  private:
    // Consumes blank lines; false at the end of the file.
    bool skip_blank_lines() {
        while (const auto l = in_.peek_line()) {
            if (!trim_blanks(*l).empty()) {
                return true;
            }
            in_.line("a blank line");
        }
        return false;
    }

    bool in_step_ = false;
    AsciiInput in_;
    Dialect dialect_;
    int iw_;
};

// One node per line: [id] x y z.
ArraySpot AsciiGeometryTokens::node_table(std::span<std::int32_t> ids, std::span<float> xyz,
                                          std::string_view what) {
    const ArraySpot spot{in_.line_number() + 1, 1, {}};
    const bool has_ids = !ids.empty();
    std::int32_t id = 0;
    for (std::size_t i = 0; i < xyz.size() / 3; ++i) {
        const auto text = in_.line(what);
        const auto body = text.substr(0, text.find_last_not_of(" \t\r") + 1);
        if (!split_node_line(body, has_ids, id, std::span<float, 3>(xyz.data() + 3 * i, 3))) {
            in_.fail(fmt::format("expected a node line ({}x y z) of {}, found '{}'",
                                 has_ids ? "id " : "", what, text.substr(0, 120)));
        }
        if (has_ids) {
            ids[i] = id;
        }
    }
    return spot;
}

// EnSight 6 puts each element on one line, its id first; Gold lists the ids one per line and
// then one element per line.
ArraySpot AsciiGeometryTokens::element_table(std::span<std::int32_t> ids,
                                             std::span<std::int32_t> conn, std::size_t npe,
                                             std::string_view ids_what,
                                             std::string_view conn_what) {
    if (dialect_ == Dialect::gold) {
        if (!ids.empty()) {
            in_.ints(ids, 1, iw_, ids_what);
        }
        return ints(conn, npe, conn_what);
    }
    const ArraySpot spot{in_.line_number() + 1, npe, {}};
    const std::size_t lead = ids.empty() ? 0 : 1;
    std::array<std::int32_t, 21> row{};
    const auto fields = std::span(row).first(npe + lead);
    for (std::size_t e = 0; e < conn.size() / npe; ++e) {
        in_.split_ints(in_.line(conn_what), fields, iw_, conn_what);
        if (lead > 0) {
            ids[e] = row[0];
        }
        std::copy(fields.begin() + static_cast<std::ptrdiff_t>(lead), fields.end(),
                  conn.begin() + static_cast<std::ptrdiff_t>(e * npe));
    }
    return spot;
}

// The lines up to the next part must hold only numbers or the block's own keywords: without
// decoding them, that is as much as can be checked.
void AsciiGeometryTokens::skip_structured(const BlockShape& /*shape*/,
                                          const StructuredSizes& /*sizes*/, std::string_view what) {
    while (const auto peek = in_.peek_line()) {
        const auto l = lower_trim(*peek);
        if (l == "end time step" || starts_with_word(l, "part")) {
            break;
        }
        const auto text = in_.line(what);
        if (!numeric_line(text) && l != "ghost_flags" && l != "node_ids" && l != "element_ids") {
            in_.fail(
                fmt::format("unexpected line '{}' in {} (structured parts are not "
                            "supported, only skipped)",
                            trim_blanks(text).substr(0, 80), what));
        }
    }
}

}  // namespace

std::unique_ptr<GeometryTokens> ascii_geometry_tokens(const StepSource& source, Dialect dialect) {
    return std::make_unique<AsciiGeometryTokens>(source, dialect);
}

}  // namespace granary::ensight
