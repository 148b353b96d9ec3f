#pragma once
// What the geometry grammar (geometry_grammar.cpp) reads, independent of the encoding: keyword
// and description lines, counts, arrays of floats and ints, the two tables whose ASCII layout
// interleaves ids with data (EnSight 6 node and element lines), and structured data to skip.
// One virtual call per line or array, never per value. The ASCII implementation is
// geometry_ascii_tokens.cpp, the C / Fortran binary one geometry_binary_tokens.cpp.
//
// Errors: fail() names the item read last (ASCII: its line; binary: the byte it starts at);
// fail_at() names one value of an array read earlier, through the ArraySpot its read returned.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "formats/ensight/geometry_keywords.h"
#include "formats/ensight/geometry_reader.h"

namespace granary::ensight {

/// Where an array lies in the file, to name the place of one bad value in it.
struct ArraySpot {
    /// Binary: the byte of value 0. ASCII: the line of value 0.
    std::size_t start = 0;
    /// ASCII: values per line, when every line holds as many.
    std::size_t per_row = 1;
    /// ASCII: values on each line, when they vary (polygons, polyhedron faces).
    std::span<const std::int32_t> rows;
};

/// How many values a structured part stores after its dimensions, section by section.
struct StructuredSizes {
    std::uint64_t coordinates = 0;
    std::uint64_t iblanks = 0;  // 0 unless iblanked
    std::uint64_t ghosts = 0;   // 0 unless with_ghost
    std::uint64_t points = 0;   // for optional node_ids
    std::uint64_t cells = 0;    // for optional element_ids
};

class GeometryTokens {
  public:
    GeometryTokens() = default;
    GeometryTokens(const GeometryTokens&) = delete;
    GeometryTokens& operator=(const GeometryTokens&) = delete;
    virtual ~GeometryTokens() = default;

    /// Whether the step began with BEGIN TIME STEP (so it must end with END TIME STEP).
    [[nodiscard]] virtual bool in_step() const = 0;
    /// Lines can carry more than one item (Gold ASCII writes "part 3" on one line).
    [[nodiscard]] virtual bool line_based() const = 0;

    /// The next keyword, trimmed and in lower case (ASCII skips blank lines before it); nullopt
    /// at the clean end of the file.
    virtual std::optional<std::string> next_keyword(std::string_view what) = 0;
    /// The same without consuming it.
    virtual std::optional<std::string> peek_keyword() = 0;
    /// A description or id-mode line as written, trimmed (may be empty).
    virtual std::string text(std::string_view what) = 0;
    /// Gold's part number; `node_ids` says whether the part's node list will carry ids.
    virtual int part_number(bool node_ids, std::string_view what) = 0;
    /// A count of items of `values_per_item` values, checked against what the rest of the file
    /// can hold before anyone allocates for it.
    virtual std::size_t count(std::size_t values_per_item, std::string_view what) = 0;
    /// A node count (3 coordinates, and an id when `ids`).
    virtual std::size_t node_count(bool ids, std::string_view what) = 0;
    /// The most values the rest of the file can hold.
    [[nodiscard]] virtual std::size_t values_left() const = 0;

    /// Fills `out`: one array (binary), `per_row` values to a line (ASCII).
    virtual ArraySpot floats(std::span<float> out, std::size_t per_row, std::string_view what) = 0;
    virtual ArraySpot ints(std::span<std::int32_t> out, std::size_t per_row,
                           std::string_view what) = 0;
    /// Ints whose ASCII lines hold `rows[i]` values each.
    virtual ArraySpot int_rows(std::span<std::int32_t> out, std::span<const std::int32_t> rows,
                               std::string_view what) = 0;
    /// EnSight 6's node list: ids (empty when none are listed) and interleaved x y z. Returns
    /// where the ids lie.
    virtual ArraySpot node_table(std::span<std::int32_t> ids, std::span<float> xyz,
                                 std::string_view what) = 0;
    /// An element block's ids (empty when none are listed) and connectivity, `npe` nodes per
    /// element. Returns where the connectivity lies.
    virtual ArraySpot element_table(std::span<std::int32_t> ids, std::span<std::int32_t> conn,
                                    std::size_t npe, std::string_view ids_what,
                                    std::string_view conn_what) = 0;
    /// Skips a structured part's data after its dimensions.
    virtual void skip_structured(const BlockShape& shape, const StructuredSizes& sizes,
                                 std::string_view what) = 0;

    /// Records where reading stopped (and a binary file's byte order) in `g`.
    virtual void finish(Geometry& g) const = 0;

    [[noreturn]] virtual void fail(std::string_view what) const = 0;
    [[noreturn]] virtual void fail_at(const ArraySpot& spot, std::size_t index,
                                      std::string_view what) const = 0;
};

std::unique_ptr<GeometryTokens> ascii_geometry_tokens(const StepSource& source, Dialect dialect);
std::unique_ptr<GeometryTokens> binary_geometry_tokens(const StepSource& source, Dialect dialect);

}  // namespace granary::ensight
