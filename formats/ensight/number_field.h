#pragma once
// The one reading of a number field used by every EnSight parser (geometry, variables, case
// file), so that a spelling one of them accepts, all of them accept (ensight-format.md §3.1, §8).
//
// Accepted: blanks (space, tab, CR) around the number, one leading '+' or '-', and for reals
// every exponent spelling Fortran writers emit: 1.5e-03, 1.5E-03, 1.5D-03, 1.5d-03, and the
// exponent without its letter that Ew.d writes for three-digit exponents (1.5-03, 1.5+103).
// Refused: an empty field, a dangling exponent (1.5e, 1.5-), doubled signs (--1, +-1) and
// anything else that is not entirely one number.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace granary::ensight {

/// Parses the real in [b, e) into `v`; false (v unspecified) when the field is not one number.
bool parse_float_field(const char* b, const char* e, float& v);
bool parse_double_field(const char* b, const char* e, double& v);
/// Parses the integer in [b, e); false when it is not one integer or does not fit int64.
bool parse_int_field(const char* b, const char* e, std::int64_t& v);
/// The same, also false when the value does not fit int32.
bool parse_int32_field(const char* b, const char* e, std::int32_t& v);

/// The next blank-separated field of `text` from `at` (blanks: space, tab, CR), moving `at` past
/// it; empty when only blanks are left. The one way lines are cut at blanks.
std::string_view next_blank_field(std::string_view text, std::size_t& at);

std::optional<float> parse_float(std::string_view field);
/// `out.size()` reals in consecutive `width`-column fields of `text` (the last may be cut short
/// by the line's end); false when one is not a number. One call per line, not per value: the
/// field parser stays inlined in the loop.
bool parse_float_fields(std::string_view text, std::size_t width, std::span<float> out);
/// The reals on one line: `width`-column fields when the line is exactly such fields, else
/// blank-separated numbers. Stores the first `out.size()` values and returns how many the line
/// holds; nullopt when something on it is not a number.
std::optional<std::size_t> parse_float_line(std::string_view text, std::size_t width,
                                            std::span<float> out);
std::optional<double> parse_double(std::string_view field);
std::optional<std::int64_t> parse_int(std::string_view field);
std::optional<std::int32_t> parse_int32(std::string_view field);

}  // namespace granary::ensight
