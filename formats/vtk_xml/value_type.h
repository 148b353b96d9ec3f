#pragma once
// The value types a VTK XML DataArray can hold here, and the mapping from C++ element types, so
// that a caller's array is checked against its declared type at compile time where possible and
// at run time otherwise.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

namespace granary::vtk_xml {

/// The element type of one array, as written in the file's `type` attribute.
enum class ValueType { float32, float64, int32, uint32, int64, uint64, uint8 };

/// One declared array: its name, element type and components per tuple.
struct ArraySpec {
    std::string name;
    ValueType type = ValueType::float32;
    int components = 1;
};

/// Bytes per value.
[[nodiscard]] std::size_t size_of(ValueType type);
/// The name VTK uses in the `type` attribute ("Float32", "UInt64", ...).
[[nodiscard]] std::string_view vtk_name(ValueType type);

/// The ValueType of a C++ element type; fails to compile for types VTK XML cannot hold here.
template <typename T>
consteval ValueType value_type_of() {
    using U = std::remove_cv_t<T>;
    if constexpr (std::is_same_v<U, float>) {
        return ValueType::float32;
    } else if constexpr (std::is_same_v<U, double>) {
        return ValueType::float64;
    } else if constexpr (std::is_integral_v<U> && !std::is_same_v<U, bool> &&
                         !std::is_same_v<U, char>) {
        // By size and signedness, so that long and long long both map to Int64.
        if constexpr (sizeof(U) == 1 && std::is_unsigned_v<U>) {
            return ValueType::uint8;
        } else if constexpr (sizeof(U) == 4) {
            return std::is_signed_v<U> ? ValueType::int32 : ValueType::uint32;
        } else if constexpr (sizeof(U) == 8) {
            return std::is_signed_v<U> ? ValueType::int64 : ValueType::uint64;
        } else {
            static_assert(sizeof(U) == 0, "VTK XML arrays hold 8-bit unsigned, 32- or 64-bit ints");
        }
    } else {
        static_assert(sizeof(U) == 0, "VTK XML arrays hold float, double or fixed-size integers");
    }
}

}  // namespace granary::vtk_xml
