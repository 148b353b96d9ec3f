#pragma once
// EnSight element types, their keywords and node counts (ensight-format.md §3.1, §4.1).

#include <optional>
#include <string_view>

namespace granary::ensight {

/// The element types: the fixed-size ones shared by EnSight 6 and Gold, then Gold's polygons
/// (nsided) and polyhedra (nfaced).
enum class ElementType {
    point,
    bar2,
    bar3,
    tria3,
    tria6,
    quad4,
    quad8,
    tetra4,
    tetra10,
    pyramid5,
    pyramid13,
    penta6,
    penta15,
    hexa8,
    hexa20,
    nsided,
    nfaced,
};

/// The keyword as written in geometry files ("tria3").
std::string_view keyword(ElementType type);
/// Nodes per element of `type`; 0 for nsided and nfaced, whose elements vary.
int nodes_per_element(ElementType type);
/// The type whose keyword is exactly `word`, if any.
std::optional<ElementType> element_type_from_keyword(std::string_view word);

}  // namespace granary::ensight
