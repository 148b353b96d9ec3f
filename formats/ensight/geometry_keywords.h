#pragma once
// The words of a geometry file (ensight-format.md §3, §4): keyword lines compared trimmed and in
// lower case, id modes, part numbers, element types and structured `block` qualifiers. Shared by
// the grammar and the binary tokens (which look ahead at keywords to decide a byte order).

#include <optional>
#include <string>
#include <string_view>

#include "formats/ensight/element_type.h"
#include "formats/ensight/ensight_data.h"

namespace granary::ensight {

std::string_view trim_blanks(std::string_view s);
/// Trimmed and in lower case: how keywords are compared.
std::string lower_trim(std::string_view s);
/// Whether `text` is `word` alone or followed by a blank.
bool starts_with_word(std::string_view text, std::string_view word);
std::string dialect_name(Dialect d);

/// "node id given" → given; nullopt if `lower` is not "<prefix> off|given|assign|ignore".
std::optional<IdMode> parse_id_mode(const std::string& lower, std::string_view prefix);
/// Whether the file lists ids in this mode (given, or listed and then ignored).
bool ids_listed(IdMode mode);
/// The number of an EnSight 6 "part 12" line (lower case); nullopt if missing or not an int.
std::optional<int> es6_part_number(std::string_view lower);
/// The element type a keyword line names (Gold ghost types g_<type> read as <type>).
std::optional<ElementType> parse_element_keyword(const std::string& lower, Dialect dialect);

/// The qualifiers of a structured part's `block` line.
struct BlockShape {
    bool rectilinear = false;
    bool uniform = false;
    bool iblanked = false;
    bool with_ghost = false;
    bool range = false;
};

/// nullopt if the line is not a block line; an unknown qualifier leaves its error in `bad`.
std::optional<BlockShape> parse_block(const std::string& lower, std::string& bad);

}  // namespace granary::ensight
