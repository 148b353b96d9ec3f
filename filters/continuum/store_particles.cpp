#include "filters/continuum/store_particles.h"

#include <fmt/format.h>

#include <algorithm>
#include <numbers>

#include "core/error.h"
#include "filters/store_attributes.h"

namespace granary::continuum {
namespace {

using convert::AttributeRole;
using filters::attribute_with_role;
using filters::size_attribute;

const store::AttributeInfo& info(const store::Store& store, const std::string& name) {
    for (const auto& a : store.manifest().attributes) {
        if (a.name == name) {
            return a;
        }
    }
    throw ValueError(fmt::format("'{}' has no attribute '{}'", store.path().string(), name));
}

struct Reads {
    std::vector<std::string> names;
    filters::SizeAttribute size;
    std::optional<std::string> mass;
    std::optional<std::string> velocity;
    std::optional<std::string> angular_velocity;
};

bool needs(const std::vector<FieldRequest>& fields, std::initializer_list<Field> any) {
    return std::any_of(fields.begin(), fields.end(), [&](const FieldRequest& f) {
        return std::find(any.begin(), any.end(), f.field) != any.end();
    });
}

// The attribute that sizes the particles; the coarse-graining cannot go without.
filters::SizeAttribute required_size(const store::Store& store) {
    auto size = size_attribute(store);
    if (!size) {
        throw ValueError(
            fmt::format("'{}' has no radius or diameter attribute; the coarse-"
                        "graining needs particle sizes",
                        store.path().string()));
    }
    return std::move(*size);
}

Reads plan_reads(const store::Store& store, const std::vector<FieldRequest>& fields) {
    Reads r;
    r.size = required_size(store);
    r.names.push_back(r.size.name);
    if ((r.mass = attribute_with_role(store, AttributeRole::mass))) {
        r.names.push_back(*r.mass);
    }
    using F = Field;
    if (needs(fields, {F::momentum, F::velocity, F::granular_temperature, F::kinetic_stress,
                       F::kinetic_pressure}) &&
        (r.velocity = attribute_with_role(store, AttributeRole::velocity))) {
        r.names.push_back(*r.velocity);
    }
    if (needs(fields, {F::angular_velocity}) &&
        (r.angular_velocity = attribute_with_role(store, AttributeRole::angular_velocity))) {
        r.names.push_back(*r.angular_velocity);
    }
    for (const auto& f : fields) {
        if (f.field == F::mean_attribute) {
            (void)info(store, f.attribute);  // a clear error for an unknown name
            r.names.push_back(f.attribute);
        }
    }
    std::sort(r.names.begin(), r.names.end());
    r.names.erase(std::unique(r.names.begin(), r.names.end()), r.names.end());
    return r;
}

std::span<const float> column(const store::Store& store, const CgStep& s,
                              const std::vector<std::string>& read, const std::string& name,
                              int components) {
    const auto names = store.attribute_names(read);
    const auto at = std::find(names.begin(), names.end(), name) - names.begin();
    const auto& values = s.step.attributes[static_cast<std::size_t>(at)];
    if (info(store, name).components != components) {
        throw ValueError(fmt::format("attribute '{}' has {} components (expected {})", name,
                                     info(store, name).components, components));
    }
    return values;
}

}  // namespace

void load_cg_step(const store::Store& store, std::size_t step,
                  const std::vector<FieldRequest>& fields, const CgReadOptions& options,
                  CgStep& out) {
    const Reads r = plan_reads(store, fields);
    store.read_step_into(step, r.names, options.box, out.step);
    const std::size_t n = out.step.count();
    filters::radii_from(r.size, column(store, out, r.names, r.size.name, 1), out.radius);
    out.mass_from_density = !r.mass;
    if (r.mass) {
        const auto m = column(store, out, r.names, *r.mass, 1);
        out.mass.assign(m.begin(), m.end());
    } else {
        out.mass.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const double ri = out.radius[i];
            const double v = 4.0 / 3.0 * std::numbers::pi * ri * ri * ri;
            out.mass[i] = static_cast<float>(options.particle_density * v);
        }
    }
    CgParticles& p = out.particles;
    p = CgParticles{};
    p.position = out.step.position;
    p.radius = out.radius;
    p.mass = out.mass;
    p.grain_density = out.mass_from_density ? options.particle_density : 0.0;
    if (r.velocity) {
        p.velocity = column(store, out, r.names, *r.velocity, 3);
    }
    if (r.angular_velocity) {
        p.angular_velocity = column(store, out, r.names, *r.angular_velocity, 3);
    }
    for (const auto& f : fields) {
        if (f.field == Field::mean_attribute) {
            const int c = info(store, f.attribute).components;
            p.attributes.push_back({f.attribute, c, column(store, out, r.names, f.attribute, c)});
        }
    }
}

double median_diameter(const store::Store& store, std::size_t step) {
    const auto size = required_size(store);
    std::vector<float> radius;
    filters::radii_from(size, store.read_step(step, {size.name}).attributes.front(), radius);
    if (radius.empty()) {
        throw ValueError(
            fmt::format("step {} of '{}' has no particles", step, store.path().string()));
    }
    auto mid = radius.begin() + static_cast<std::ptrdiff_t>(radius.size() / 2);
    std::nth_element(radius.begin(), mid, radius.end());
    return 2.0 * *mid;
}

}  // namespace granary::continuum
