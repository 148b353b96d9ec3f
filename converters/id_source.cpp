#include "converters/id_source.h"

#include <fmt/format.h>

#include <cmath>

#include "converters/attribute_roles.h"
#include "core/error.h"
#include "core/huge_pages.h"

namespace granary::convert {
namespace {

using ensight::VariableLocation;

// The largest whole number every smaller one of which a float holds exactly.
constexpr float kLargestFloatId = 16777216.0f;

bool particle_location(VariableLocation l, bool particle_part) {
    return particle_part ? (l == VariableLocation::node || l == VariableLocation::element)
                         : l == VariableLocation::measured_node;
}

bool scalar_particle_variable(const ensight::VariableEntry& v, const IdOffer& offer) {
    return v.shape == ensight::VariableShape::scalar &&
           particle_location(v.location, offer.particle_part);
}

void check_id_variable(const std::string& name, const IdOffer& offer) {
    std::string names;
    for (const auto& v : offer.run->variables) {
        if (scalar_particle_variable(v, offer)) {
            if (v.name == name) {
                return;
            }
            names += fmt::format("{}{}", names.empty() ? "" : ", ", v.name);
        }
    }
    throw ValueError(
        fmt::format("--id-variable '{}': the run has no such scalar variable {} (it has {})", name,
                    offer.particle_part ? "per node or per element" : "per measured node",
                    names.empty() ? "none" : names));
}

IdChoice default_ids(const IdOffer& offer) {
    if (!offer.particle_part) {
        return {IdSource::file, "", false};
    }
    for (const auto& v : offer.run->variables) {
        if (scalar_particle_variable(v, offer) && id_like_name(v.name)) {
            return {IdSource::variable, v.name, true};
        }
    }
    if (offer.node_ids_given) {
        return {IdSource::file, "", false};
    }
    throw ValueError(
        "the particle part has no node ids (its geometry says 'node id off', 'assign' or "
        "'ignore') and no variable with an ID-like name (id, id_n, particle_id, atom_id): use "
        "--id-variable NAME, --ids order or --ids track");
}

std::string step_words(const IdInput& in) {
    return fmt::format("step {} (t = {})", in.step, in.time);
}

}  // namespace

std::string id_source_name(IdSource source) {
    switch (source) {
        case IdSource::automatic:
        case IdSource::file:
            return "file";
        case IdSource::variable:
            return "variable";
        case IdSource::order:
            return "order";
        case IdSource::track:
            return "track";
    }
    return "file";
}

IdChoice choose_ids(IdSource requested, const std::string& variable, const IdOffer& offer) {
    if (requested == IdSource::variable || !variable.empty()) {
        if (variable.empty()) {
            throw ValueError("--ids variable needs --id-variable NAME");
        }
        check_id_variable(variable, offer);
        return {IdSource::variable, variable, false};
    }
    if (requested == IdSource::automatic) {
        return default_ids(offer);
    }
    if (requested == IdSource::file && offer.particle_part && !offer.node_ids_given) {
        throw ValueError(
            "--ids file: the particle part's geometry has no node ids (it says 'node id off', "
            "'assign' or 'ignore'): use --id-variable NAME, --ids order or --ids track");
    }
    return {requested, "", false};
}

IdResolver::IdResolver(IdChoice choice, const tracking::TrackerOptions& tracker)
    : choice_(std::move(choice)), tracker_(tracker) {}

void IdResolver::resolve(const IdInput& in, std::vector<std::uint64_t>& ids) {
    switch (choice_.source) {
        case IdSource::automatic:
        case IdSource::file:
            from_file(in, ids);
            return;
        case IdSource::variable:
            from_variable(in, ids);
            return;
        case IdSource::order:
            by_order(in, ids);
            return;
        case IdSource::track:
            ids = tracker_.next(in.track, in.dt);
            return;
    }
}

void IdResolver::resume_tracking(const tracking::StepParticles& last,
                                 std::span<const std::uint64_t> ids, std::uint64_t next_id) {
    tracker_.resume(last, ids, next_id);
}

void IdResolver::from_file(const IdInput& in, std::vector<std::uint64_t>& ids) const {
    if (in.file_ids.size() != in.count) {
        throw ValueError(fmt::format("{}: the file lists {} ids for {} particles", step_words(in),
                                     in.file_ids.size(), in.count));
    }
    resize_large(ids, in.count);
    for (std::size_t i = 0; i < in.count; ++i) {
        const auto id = in.file_ids[i];
        if (id < 0) {
            throw ValueError(fmt::format(
                "{}: particle {} in the file has ID {}; IDs must not be negative (use --ids "
                "order or --ids track)",
                step_words(in), i + 1, id));
        }
        ids[i] = static_cast<std::uint64_t>(id);
    }
}

void IdResolver::from_variable(const IdInput& in, std::vector<std::uint64_t>& ids) {
    if (in.id_values.size() != in.count) {
        throw ValueError(fmt::format("{}: --id-variable '{}' has {} values for {} particles",
                                     step_words(in), choice_.variable, in.id_values.size(),
                                     in.count));
    }
    seen_.resize(static_cast<std::size_t>(kLargestFloatId) / 64 + 1);
    resize_large(ids, in.count);
    for (std::size_t i = 0; i < in.count; ++i) {
        const float f = in.id_values[i];
        if (!(f >= 0.0f) || f > kLargestFloatId || std::floor(f) != f) {
            throw ValueError(fmt::format(
                "{}: particle {} in the file has '{}' = {}, which is not an ID (a whole number "
                "from 0 to 2^24 that a float holds exactly)",
                step_words(in), i + 1, choice_.variable, f));
        }
        ids[i] = static_cast<std::uint64_t>(f);
        auto& word = seen_[ids[i] / 64];
        const std::uint64_t bit = std::uint64_t{1} << (ids[i] % 64);
        if ((word & bit) != 0) {
            std::size_t first = 0;
            while (ids[first] != ids[i]) {
                ++first;
            }
            throw ValueError(fmt::format(
                "{}: particles {} and {} in the file both have '{}' = {}: IDs must be unique "
                "within a step",
                step_words(in), first + 1, i + 1, choice_.variable, f));
        }
        word |= bit;
    }
    for (const auto id : ids) {
        seen_[id / 64] = 0;
    }
}

void IdResolver::by_order(const IdInput& in, std::vector<std::uint64_t>& ids) {
    if (first_count_ && in.count != *first_count_) {
        throw ValueError(fmt::format(
            "--ids order needs the same particle count at every step: the first has {}, {} has "
            "{} (use --ids track)",
            *first_count_, step_words(in), in.count));
    }
    first_count_ = in.count;
    resize_large(ids, in.count);
    for (std::size_t i = 0; i < in.count; ++i) {
        ids[i] = i + 1;
    }
}

tracking::StepParticles tracker_input(std::span<const float> xyz,
                                      std::span<const std::string> names,
                                      std::span<const int> components,
                                      std::span<const std::vector<float>> values,
                                      std::vector<float>& scratch) {
    tracking::StepParticles sp;
    sp.xyz = xyz;
    const std::size_t n = xyz.size() / 3;
    for (std::size_t a = 0; a < names.size(); ++a) {
        const auto role = attribute_role(names[a]);
        const auto& v = values[a];
        const bool vector = components[a] == 3 && v.size() == 3 * n;
        const bool scalar = components[a] == 1 && v.size() == n;
        if (role == AttributeRole::velocity && vector && sp.velocity.empty()) {
            sp.velocity = v;
        } else if (role == AttributeRole::angular_velocity && vector) {
            sp.angular_velocity = v;
        } else if (role == AttributeRole::radius && scalar) {
            sp.radius = v;
        } else if (role == AttributeRole::diameter && scalar && sp.radius.empty()) {
            scratch.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                scratch[i] = 0.5f * v[i];
            }
            sp.radius = scratch;
        } else if (role == AttributeRole::kind && scalar) {
            sp.kind = v;
        }
    }
    return sp;
}

}  // namespace granary::convert
