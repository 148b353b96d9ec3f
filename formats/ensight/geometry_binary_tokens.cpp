// GeometryTokens over a C binary or Fortran binary geometry file (ensight-format.md §5):
// 80-byte strings, int32 counts and arrays, float32 arrays; Fortran frames each in record
// markers. A C binary file does not state its byte order, so it is decided from the first
// count or part number whose two readings differ, preferring the order under which the file's
// structure holds together. Errors name the file and byte offset.

#include <fmt/format.h>

#include <bit>
#include <cstring>

#include "core/error.h"
#include "formats/ensight/binary_input.h"
#include "formats/ensight/geometry_tokens.h"
#include "formats/ensight/step_cursor.h"

namespace granary::ensight {
namespace {

class BinaryGeometryTokens final : public GeometryTokens {
  public:
    BinaryGeometryTokens(const StepSource& source, Dialect dialect)
        : in_(open_binary_step(source, in_step_)),
          dialect_(dialect),
          fortran_(source.encoding == Encoding::fortran_binary) {}

    [[nodiscard]] bool in_step() const override { return in_step_; }
    [[nodiscard]] bool line_based() const override { return false; }

    std::optional<std::string> next_keyword(std::string_view what) override {
        last_ = in_.offset();
        if (in_.at_end()) {
            return std::nullopt;
        }
        if (in_.bytes_left() < (fortran_ ? 88u : 80u)) {
            fail(fmt::format("the file ends {} bytes in, inside what should be {}",
                             in_.bytes_left(), what));
        }
        return lower_trim(in_.string80(what));
    }

    std::optional<std::string> peek_keyword() override {
        const auto s = in_.peek_string80();
        return s ? std::optional(lower_trim(*s)) : std::nullopt;
    }

    std::string text(std::string_view what) override {
        last_ = in_.offset();
        return in_.string80(what);
    }

    int part_number(bool node_ids, std::string_view what) override {
        // The number, the description and "coordinates": check the node count after them.
        decide_order([&](ByteOrder o) {
            const auto at = in_.offset() + 4 + 80;
            return raw_keyword(at) == "coordinates" && coordinates_fit(at + 80, o, node_ids);
        });
        last_ = in_.offset();
        return in_.int32(what);
    }

    std::size_t count(std::size_t values_per_item, std::string_view what) override {
        last_ = in_.offset();
        return in_.count(4 * values_per_item, what);
    }

    std::size_t node_count(bool ids, std::string_view what) override {
        decide_order([&](ByteOrder o) { return coordinates_fit(in_.offset(), o, ids); });
        return count(ids ? 4 : 3, what);
    }

    [[nodiscard]] std::size_t values_left() const override { return in_.bytes_left() / 4; }

    ArraySpot floats(std::span<float> out, std::size_t /*per_row*/,
                     std::string_view what) override {
        const auto spot = here();
        in_.float32s(out, what);
        return spot;
    }

    ArraySpot ints(std::span<std::int32_t> out, std::size_t /*per_row*/,
                   std::string_view what) override {
        decide_order([](ByteOrder) { return false; });  // block dimensions come unannounced
        const auto spot = here();
        in_.int32s(out, what);
        return spot;
    }

    ArraySpot int_rows(std::span<std::int32_t> out, std::span<const std::int32_t> /*rows*/,
                       std::string_view what) override {
        return ints(out, 1, what);
    }

    ArraySpot node_table(std::span<std::int32_t> ids, std::span<float> xyz,
                         std::string_view what) override {
        const auto spot = here();
        if (!ids.empty()) {
            in_.int32s(ids, fmt::format("the ids of {}", what));
        }
        floats(xyz, 3, fmt::format("the coordinates of {}", what));
        return spot;
    }

    ArraySpot element_table(std::span<std::int32_t> ids, std::span<std::int32_t> conn,
                            std::size_t /*npe*/, std::string_view ids_what,
                            std::string_view conn_what) override {
        if (!ids.empty()) {
            ints(ids, 1, ids_what);
        }
        return ints(conn, 1, conn_what);
    }

    void skip_structured(const BlockShape& shape, const StructuredSizes& sizes,
                         std::string_view what) override;

    void finish(Geometry& g) const override {
        g.byte_order = in_.byte_order().value_or(ByteOrder::little);
        g.end_offset = in_.offset();
    }

    [[noreturn]] void fail(std::string_view what) const override {
        throw FormatError(in_.file().path().string(), std::nullopt, last_, std::string(what));
    }

    [[noreturn]] void fail_at(const ArraySpot& spot, std::size_t index,
                              std::string_view what) const override {
        throw FormatError(in_.file().path().string(), std::nullopt, spot.start + 4 * index,
                          std::string(what));
    }

  private:
    // Where the values of the next item start (past a Fortran record marker).
    ArraySpot here() {
        last_ = in_.offset();
        return ArraySpot{in_.offset() + (fortran_ ? 4 : 0), 1, {}};
    }

    [[nodiscard]] std::optional<std::int32_t> raw_int(std::size_t at, ByteOrder order) const;
    [[nodiscard]] std::optional<std::string> raw_keyword(std::size_t at) const;
    [[nodiscard]] bool coordinates_fit(std::size_t at, ByteOrder order, bool ids) const;
    template <typename Structure>
    void decide_order(Structure&& structure);
    bool optional_keyword(std::string_view word);
    void skip_values(std::uint64_t n, const std::string& what);
    void skip_fortran_records(std::size_t bytes, const std::string& what);

    bool in_step_ = false;
    BinaryInput in_;
    Dialect dialect_;
    bool fortran_;
    std::size_t last_ = 0;  // where the item read last starts
};

std::optional<std::int32_t> BinaryGeometryTokens::raw_int(std::size_t at, ByteOrder order) const {
    const auto& f = in_.file();
    if (at > f.size() || f.size() - at < 4) {
        return std::nullopt;
    }
    std::uint32_t v = 0;
    std::memcpy(&v, f.data() + at, 4);
    if ((order == ByteOrder::big) != (std::endian::native == std::endian::big)) {
        v = __builtin_bswap32(v);
    }
    return static_cast<std::int32_t>(v);
}

std::optional<std::string> BinaryGeometryTokens::raw_keyword(std::size_t at) const {
    const auto& f = in_.file();
    if (at > f.size() || f.size() - at < 80) {
        return std::nullopt;
    }
    std::string_view text(f.data() + at, 80);
    return lower_trim(text.substr(0, std::min(text.find('\0'), text.size())));
}

// Whether a node list whose count is at `at`, read in `order`, fits the file and is followed by
// what may follow it: the end, END TIME STEP, a part or an element section.
bool BinaryGeometryTokens::coordinates_fit(std::size_t at, ByteOrder order, bool ids) const {
    const auto nn = raw_int(at, order);
    const std::uint64_t per_node = ids ? 16 : 12;
    if (!nn || *nn < 0 || static_cast<std::uint64_t>(*nn) * per_node > in_.file().size()) {
        return false;
    }
    const std::uint64_t next = at + 4 + static_cast<std::uint64_t>(*nn) * per_node;
    if (next == in_.file().size()) {
        return true;
    }
    const auto kw = raw_keyword(static_cast<std::size_t>(next));
    return kw && (*kw == "end time step" || starts_with_word(*kw, "part") ||
                  parse_element_keyword(*kw, dialect_));
}

// Decides an unknown byte order from the next int32, a count or part number, when its two
// readings differ. An order under which the file's structure holds together (`structure`)
// wins; else the smaller non-negative reading (a small number read in the wrong order is huge
// or negative).
template <typename Structure>
void BinaryGeometryTokens::decide_order(Structure&& structure) {
    if (in_.byte_order() || fortran_) {
        return;
    }
    const auto little = raw_int(in_.offset(), ByteOrder::little);
    const auto big = raw_int(in_.offset(), ByteOrder::big);
    if (!little || *little == *big) {
        return;  // reads the same either way; decide later
    }
    const bool little_ok = structure(ByteOrder::little);
    const bool big_ok = structure(ByteOrder::big);
    bool big_wins = *big >= 0 && (*little < 0 || *big < *little);
    if (little_ok != big_ok) {
        big_wins = big_ok;
    }
    const std::int32_t chosen = big_wins ? *big : *little;
    in_.decide_order([chosen](std::int32_t v) { return v == chosen; });
}

// Binary sizes are exact, so the block is skipped value by value count, not searched through.
void BinaryGeometryTokens::skip_structured(const BlockShape& shape, const StructuredSizes& sizes,
                                           std::string_view what) {
    const auto data = fmt::format("the data of {}", what);
    skip_values(sizes.coordinates, data);
    skip_values(sizes.iblanks, data);
    if (shape.with_ghost) {
        optional_keyword("ghost_flags");
        skip_values(sizes.ghosts, data);
    }
    if (optional_keyword("node_ids")) {
        skip_values(sizes.points, data);
    }
    if (optional_keyword("element_ids")) {
        skip_values(sizes.cells, data);
    }
}

bool BinaryGeometryTokens::optional_keyword(std::string_view word) {
    if (peek_keyword() == word) {
        in_.string80(word);
        return true;
    }
    return false;
}

// Skips `n` 4-byte values: raw bytes in C binary, whole records in Fortran.
void BinaryGeometryTokens::skip_values(std::uint64_t n, const std::string& what) {
    if (n > in_.bytes_left() / 4) {
        in_.fail(fmt::format("expected {} ({} values) but only {} bytes are left", what, n,
                             in_.bytes_left()));
    }
    const auto bytes = static_cast<std::size_t>(4 * n);
    if (fortran_) {
        skip_fortran_records(bytes, what);
    } else {
        in_.skip(bytes, what);
    }
}

// A Fortran writer may split one section into several records: skip records until `bytes` are.
void BinaryGeometryTokens::skip_fortran_records(std::size_t bytes, const std::string& what) {
    while (bytes > 0) {
        const auto marker = raw_int(in_.offset(), in_.byte_order().value_or(ByteOrder::little));
        if (!marker) {
            in_.fail(fmt::format("expected a Fortran record marker in {}", what));
        }
        const auto m = static_cast<std::uint32_t>(*marker);
        if (m == 0 || m % 4 != 0 || m > bytes) {
            in_.fail(
                fmt::format("Fortran record of {} bytes inside {} where at most {} bytes "
                            "remain of it",
                            m, what, bytes));
        }
        in_.skip(m, what);
        bytes -= m;
    }
}

}  // namespace

std::unique_ptr<GeometryTokens> binary_geometry_tokens(const StepSource& source, Dialect dialect) {
    return std::make_unique<BinaryGeometryTokens>(source, dialect);
}

}  // namespace granary::ensight
