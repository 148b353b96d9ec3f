#include "filters/store_attributes.h"

namespace granary::filters {

std::optional<std::string> attribute_with_role(const store::Store& store,
                                               convert::AttributeRole role) {
    for (const auto& name : store.attribute_names({})) {
        if (convert::attribute_role(name) == role) {
            return name;
        }
    }
    return std::nullopt;
}

std::optional<SizeAttribute> size_attribute(const store::Store& store) {
    if (auto r = attribute_with_role(store, convert::AttributeRole::radius)) {
        return SizeAttribute{std::move(*r), false};
    }
    if (auto d = attribute_with_role(store, convert::AttributeRole::diameter)) {
        return SizeAttribute{std::move(*d), true};
    }
    return std::nullopt;
}

void radii_from(const SizeAttribute& size, std::span<const float> values, std::vector<float>& out) {
    out.assign(values.begin(), values.end());
    if (size.is_diameter) {
        for (auto& r : out) {
            r *= 0.5f;
        }
    }
}

}  // namespace granary::filters
