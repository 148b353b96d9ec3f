#include "formats/ensight/element_type.h"

#include <array>

namespace granary::ensight {
namespace {

struct TypeInfo {
    ElementType type;
    std::string_view keyword;
    int nodes;
};

constexpr std::array<TypeInfo, 17> kTypes{{
    {ElementType::point, "point", 1},
    {ElementType::bar2, "bar2", 2},
    {ElementType::bar3, "bar3", 3},
    {ElementType::tria3, "tria3", 3},
    {ElementType::tria6, "tria6", 6},
    {ElementType::quad4, "quad4", 4},
    {ElementType::quad8, "quad8", 8},
    {ElementType::tetra4, "tetra4", 4},
    {ElementType::tetra10, "tetra10", 10},
    {ElementType::pyramid5, "pyramid5", 5},
    {ElementType::pyramid13, "pyramid13", 13},
    {ElementType::penta6, "penta6", 6},
    {ElementType::penta15, "penta15", 15},
    {ElementType::hexa8, "hexa8", 8},
    {ElementType::hexa20, "hexa20", 20},
    {ElementType::nsided, "nsided", 0},
    {ElementType::nfaced, "nfaced", 0},
}};

const TypeInfo& info(ElementType type) {
    return kTypes[static_cast<std::size_t>(type)];
}

}  // namespace

std::string_view keyword(ElementType type) {
    return info(type).keyword;
}

int nodes_per_element(ElementType type) {
    return info(type).nodes;
}

std::optional<ElementType> element_type_from_keyword(std::string_view word) {
    for (const auto& t : kTypes) {
        if (t.keyword == word) {
            return t.type;
        }
    }
    return std::nullopt;
}

}  // namespace granary::ensight
