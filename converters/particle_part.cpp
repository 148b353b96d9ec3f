#include "converters/particle_part.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <limits>

#include "core/error.h"

namespace granary::convert {
namespace {

using ensight::ElementType;

std::size_t point_count(const ensight::Part& part) {
    std::size_t n = 0;
    for (const auto& b : part.blocks) {
        n += b.element_count();
    }
    return n;
}

ParticlePart describe_part(const ensight::Part& part) {
    return {part.number, part.name, part.node_count(), point_count(part), false};
}

// "parts 1 'wall', 2 'particles'" for error messages.
std::string part_list(const ensight::Geometry& geometry) {
    std::string text;
    for (const auto& p : geometry.parts) {
        text += fmt::format("{}{} '{}'", text.empty() ? "" : ", ", p.number, p.name);
    }
    return text.empty() ? "no parts" : (geometry.parts.size() == 1 ? "part " : "parts ") + text;
}

bool names_part(const ensight::Part& part, const std::string& request) {
    if (part.name == request) {
        return true;
    }
    int number = 0;
    const auto* end = request.data() + request.size();
    const auto [at, ec] = std::from_chars(request.data(), end, number);
    return ec == std::errc() && at == end && number == part.number;
}

ParticlePart requested_part(const ensight::Geometry& geometry, const std::string& request) {
    for (const auto& p : geometry.parts) {
        if (names_part(p, request)) {
            if (!holds_only_points(p)) {
                throw ValueError(fmt::format(
                    "--particles '{}': part {} '{}' holds elements other than points; the run "
                    "has {}",
                    request, p.number, p.name, part_list(geometry)));
            }
            auto chosen = describe_part(p);
            chosen.requested = true;
            return chosen;
        }
    }
    throw ValueError(
        fmt::format("--particles '{}': the run has no such part (by name or number); "
                    "it has {}",
                    request, part_list(geometry)));
}

}  // namespace

std::string ParticlePart::description() const {
    if (point_elements == 0) {
        return fmt::format("part {} '{}' ({} nodes, no elements)", number, name, nodes);
    }
    return fmt::format("part {} '{}' ({} point elements)", number, name, point_elements);
}

bool holds_only_points(const ensight::Part& part) {
    if (part.blocks.empty()) {
        return part.node_count() > 0;
    }
    return std::all_of(part.blocks.begin(), part.blocks.end(),
                       [](const auto& b) { return b.type == ElementType::point; });
}

std::vector<ParticlePart> particle_part_candidates(const ensight::Geometry& geometry) {
    std::vector<ParticlePart> found;
    for (const auto& p : geometry.parts) {
        if (holds_only_points(p)) {
            found.push_back(describe_part(p));
        }
    }
    return found;
}

std::optional<ParticlePart> choose_particle_part(const ensight::Geometry& geometry,
                                                 const std::string& request, bool has_measured) {
    if (!request.empty()) {
        return requested_part(geometry, request);
    }
    if (has_measured) {
        return std::nullopt;
    }
    const auto found = particle_part_candidates(geometry);
    if (found.size() == 1) {
        return found.front();
    }
    if (found.empty()) {
        throw ValueError(fmt::format(
            "the run has no measured (particle) data and no part of only point elements or "
            "only nodes; it has {}: name the particles' part with --particles PART",
            part_list(geometry)));
    }
    std::string names;
    for (const auto& c : found) {
        names += fmt::format("{}{}", names.empty() ? "" : ", ", c.description());
    }
    throw ValueError(
        fmt::format("the run has no measured (particle) data and {} parts that "
                    "could hold the particles ({}): choose one with --particles PART",
                    found.size(), names));
}

std::size_t find_particle_part(const ensight::Geometry& geometry, const ParticlePart& part,
                               std::size_t step) {
    for (std::size_t k = 0; k < geometry.parts.size(); ++k) {
        if (geometry.parts[k].number == part.number) {
            return k;
        }
    }
    throw ValueError(fmt::format("step {}: the particle part {} '{}' is missing (the step has {})",
                                 step, part.number, part.name, part_list(geometry)));
}

void PartParticles::gather(const ensight::Part& part) {
    if (!holds_only_points(part)) {
        throw ValueError(fmt::format("part {} '{}' now holds elements other than points",
                                     part.number, part.name));
    }
    node_count_ = part.node_count();
    nodes_.clear();
    for (const auto& b : part.blocks) {
        nodes_.insert(nodes_.end(), b.connectivity.begin(), b.connectivity.end());
    }
    if (part.blocks.empty()) {
        nodes_.resize(node_count_);
        for (std::size_t i = 0; i < node_count_; ++i) {
            nodes_[i] = i;
        }
    }
    xyz_.resize(3 * nodes_.size());
    node_ids_.resize(part.node_ids.empty() ? 0 : nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const auto n = nodes_[i];
        xyz_[3 * i] = part.x[n];
        xyz_[3 * i + 1] = part.y[n];
        xyz_[3 * i + 2] = part.z[n];
        if (!node_ids_.empty()) {
            node_ids_[i] = part.node_ids[n];
        }
    }
}

void PartParticles::values(const ensight::VariableData& variable, std::size_t part_index,
                           std::vector<float>& out) const {
    const auto nc = static_cast<std::size_t>(variable.components);
    const auto& in = part_index < variable.part_values.size() ? variable.part_values[part_index]
                                                              : std::vector<float>{};
    const bool per_element = variable.location == ensight::VariableLocation::element;
    const std::size_t expected = nc * (per_element ? nodes_.size() : node_count_);
    if (in.empty()) {  // a part of nodes without elements has no element values
        out.assign(nc * nodes_.size(), std::numeric_limits<float>::quiet_NaN());
        return;
    }
    if (in.size() != expected) {
        throw ValueError(fmt::format(
            "variable '{}' has {} values on the particle part, not the {} "
            "its {} hold",
            variable.name, in.size(), expected, per_element ? "point elements" : "nodes"));
    }
    out.resize(nc * nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        const auto from = per_element ? i : nodes_[i];
        std::copy_n(in.begin() + static_cast<std::ptrdiff_t>(nc * from), nc,
                    out.begin() + static_cast<std::ptrdiff_t>(nc * i));
    }
}

}  // namespace granary::convert
