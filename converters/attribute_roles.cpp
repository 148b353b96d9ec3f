#include "converters/attribute_roles.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>
#include <utility>

namespace granary::convert {
namespace {

// Lower case, without VTK's "_n" (point data) or "_c" (cell data) suffix.
std::string plain_name(std::string_view name) {
    std::string s(name);
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (s.size() > 2 && s[s.size() - 2] == '_' && (s.back() == 'n' || s.back() == 'c')) {
        s.resize(s.size() - 2);
    }
    return s;
}

}  // namespace

std::optional<AttributeRole> attribute_role(std::string_view name) {
    static const std::array<std::pair<std::string_view, AttributeRole>, 15> kNames{{
        {"velocity", AttributeRole::velocity},
        {"vel", AttributeRole::velocity},
        {"v", AttributeRole::velocity},
        {"radius", AttributeRole::radius},
        {"r", AttributeRole::radius},
        {"diameter", AttributeRole::diameter},
        {"d", AttributeRole::diameter},
        {"angular_velocity", AttributeRole::angular_velocity},
        {"angularvelocity", AttributeRole::angular_velocity},
        {"omega", AttributeRole::angular_velocity},
        {"type", AttributeRole::kind},
        {"material", AttributeRole::kind},
        {"mat", AttributeRole::kind},
        {"mass", AttributeRole::mass},
        {"m", AttributeRole::mass},
    }};
    const auto plain = plain_name(name);
    for (const auto& [word, role] : kNames) {
        if (plain == word) {
            return role;
        }
    }
    return std::nullopt;
}

bool id_like_name(std::string_view name) {
    const auto plain = plain_name(name);
    return plain == "id" || plain == "particle_id" || plain == "atom_id";
}

}  // namespace granary::convert
