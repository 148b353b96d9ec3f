#include "formats/ensight/geometry_keywords.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "formats/ensight/number_field.h"

namespace granary::ensight {
namespace {

constexpr std::string_view kBlanks = " \t\r\n";

}  // namespace

std::string_view trim_blanks(std::string_view s) {
    const auto first = s.find_first_not_of(kBlanks);
    if (first == std::string_view::npos) {
        return {};
    }
    return s.substr(first, s.find_last_not_of(kBlanks) - first + 1);
}

// One allocation per keyword, never per value.
std::string lower_trim(std::string_view s) {
    std::string out(trim_blanks(s));
    for (auto& c : out) {
        if (c >= 'A' && c <= 'Z') {
            c = static_cast<char>(c - 'A' + 'a');
        }
    }
    return out;
}

bool starts_with_word(std::string_view text, std::string_view word) {
    return text.substr(0, word.size()) == word &&
           (text.size() == word.size() || text[word.size()] == ' ' || text[word.size()] == '\t');
}

std::string dialect_name(Dialect d) {
    return d == Dialect::ensight6 ? "EnSight 6" : "EnSight Gold";
}

std::optional<IdMode> parse_id_mode(const std::string& lower, std::string_view prefix) {
    if (!starts_with_word(lower, prefix)) {
        return std::nullopt;
    }
    const auto mode = trim_blanks(std::string_view(lower).substr(prefix.size()));
    if (mode == "off") {
        return IdMode::off;
    }
    if (mode == "given") {
        return IdMode::given;
    }
    if (mode == "assign") {
        return IdMode::assign;
    }
    if (mode == "ignore") {
        return IdMode::ignore;
    }
    return std::nullopt;
}

bool ids_listed(IdMode mode) {
    return mode == IdMode::given || mode == IdMode::ignore;
}

std::optional<int> es6_part_number(std::string_view lower) {
    const auto v = parse_int(lower.substr(std::min<std::size_t>(4, lower.size())));
    if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
        return std::nullopt;
    }
    return static_cast<int>(*v);
}

std::optional<ElementType> parse_element_keyword(const std::string& lower, Dialect dialect) {
    std::string_view word = lower;
    if (dialect == Dialect::gold && word.substr(0, 2) == "g_") {
        word.remove_prefix(2);
    }
    const auto type = element_type_from_keyword(word);
    if (type && dialect == Dialect::ensight6 &&
        (*type == ElementType::nsided || *type == ElementType::nfaced)) {
        return std::nullopt;  // EnSight 6 has no polygons or polyhedra
    }
    return type;
}

std::optional<BlockShape> parse_block(const std::string& lower, std::string& bad) {
    if (!starts_with_word(lower, "block")) {
        return std::nullopt;
    }
    BlockShape s;
    std::string_view rest = std::string_view(lower).substr(5);
    while (!(rest = trim_blanks(rest)).empty()) {
        const auto end = std::min(rest.find_first_of(kBlanks), rest.size());
        const auto word = rest.substr(0, end);
        rest.remove_prefix(end);
        if (word == "rectilinear") {
            s.rectilinear = true;
        } else if (word == "uniform") {
            s.uniform = true;
        } else if (word == "iblanked") {
            s.iblanked = true;
        } else if (word == "with_ghost") {
            s.with_ghost = true;
        } else if (word == "range") {
            s.range = true;
        } else if (word != "curvilinear") {
            bad = fmt::format("unknown qualifier '{}' in '{}'", word, lower);
            return s;
        }
    }
    return s;
}

}  // namespace granary::ensight
