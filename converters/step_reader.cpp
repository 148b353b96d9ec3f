#include "converters/step_reader.h"

#include <fmt/format.h>

#include "core/error.h"

namespace granary::convert {
namespace {

using ensight::VariableLocation;

// The names a case variable is read under: complex ones as their real and imaginary parts.
std::vector<std::string> read_names(const ensight::VariableEntry& v) {
    if (v.imaginary_file) {
        return {v.name + "_r", v.name + "_i"};
    }
    return {v.name};
}

bool on_parts(VariableLocation l) {
    return l == VariableLocation::node || l == VariableLocation::element;
}

}  // namespace

VariableLayout layout_of(const ensight::EnsightRun& run, const IdChoice& ids, bool particle_part,
                         bool other_parts, const store::StoreOptions& options) {
    VariableLayout l;
    l.attributes.push_back(
        {"position", store::ValueType::float32, 3, options.position_codec, {}, {}});
    const bool id_variable = ids.source == IdSource::variable;
    for (const auto& v : run.definition().variables) {
        const int nc = ensight::component_count(v.shape);
        for (const auto& n : read_names(v)) {
            if (id_variable && n == ids.variable) {
                continue;  // it becomes the IDs
            }
            const bool particles = particle_part ? on_parts(v.location)
                                                 : v.location == VariableLocation::measured_node;
            if (particles) {
                l.attributes.push_back(
                    {n, store::ValueType::float32, nc, options.column_codec, {}, {}});
            }
            if (on_parts(v.location) && (!particle_part || other_parts)) {
                l.part_variables.push_back({n, nc, v.location == VariableLocation::element});
            }
        }
    }
    return l;
}

StepReader::StepReader(const ensight::EnsightRun& run, const VariableLayout& layout,
                       std::optional<ParticlePart> particles, IdResolver& ids)
    : run_(run), layout_(layout), particles_(std::move(particles)), ids_(ids) {
    for (std::size_t a = 1; a < layout_.attributes.size(); ++a) {
        names_.push_back(layout_.attributes[a].name);
        components_.push_back(layout_.attributes[a].components);
    }
}

void StepReader::next_into(std::size_t step, store::StepContent& c, bool& topology_changed) {
    run_.load_into(step, {}, data_);
    c.particles.time = data_.time;
    c.parts.clear();
    IdInput in;
    in.step = step;
    in.time = data_.time;
    in.dt = step > 0 ? run_.times()[step] - run_.times()[step - 1] : 0.0;
    std::optional<std::size_t> particle_index;
    if (particles_) {
        if (!data_.geometry) {
            throw ValueError(fmt::format("step {}: no geometry, so no particle part", step));
        }
        particle_index = find_particle_part(*data_.geometry, *particles_, step);
        part_particles(c.particles, in, *particle_index);
    } else {
        measured_particles(c.particles, in);
    }
    if (ids_.choice().source == IdSource::track) {
        in.track = track_view(c.particles);
    }
    ids_.resolve(in, c.particles.ids);
    if (data_.geometry) {
        for (std::size_t k = 0; k < data_.geometry->parts.size(); ++k) {
            if (k != particle_index) {
                c.parts.push_back(part(k));
            }
        }
    }
    topology_changed = !c.parts.empty() && !same_topology(c.parts);
    if (topology_changed) {
        previous_.clear();
        for (const auto& p : c.parts) {
            previous_.push_back({p.number, p.name, p.xyz.size(), p.elements});
        }
    }
}

void StepReader::measured_particles(store::ParticleStep& p, IdInput& in) {
    in.count = data_.particles ? data_.particles->count() : 0;
    if (data_.particles) {
        p.position.swap(data_.particles->xyz);
        in.file_ids = data_.particles->ids;
    } else {
        p.position.clear();
    }
    p.attributes.resize(names_.size());
    for (std::size_t a = 0; a < names_.size(); ++a) {
        if (auto* v = data_.find_variable(names_[a])) {
            p.attributes[a].swap(v->particle_values);
        } else {
            p.attributes[a].clear();
        }
    }
    if (ids_.choice().source == IdSource::variable) {
        const auto* v = data_.find_variable(ids_.choice().variable);
        if (v == nullptr || v->location != VariableLocation::measured_node || v->components != 1) {
            throw ValueError(
                fmt::format("step {}: --id-variable '{}' is not a scalar per "
                            "measured node here",
                            in.step, ids_.choice().variable));
        }
        in.id_values = v->particle_values;
    }
}

void StepReader::part_particles(store::ParticleStep& p, IdInput& in, std::size_t k) {
    gathered_.gather(data_.geometry->parts[k]);
    in.count = gathered_.count();
    p.position = gathered_.xyz();
    in.file_ids = gathered_.node_ids();
    p.attributes.resize(names_.size());
    for (std::size_t a = 0; a < names_.size(); ++a) {
        p.attributes[a].clear();
        if (const auto* v = data_.find_variable(names_[a])) {
            gathered_.values(*v, k, p.attributes[a]);
        }
    }
    if (ids_.choice().source == IdSource::variable) {
        const auto* v = data_.find_variable(ids_.choice().variable);
        if (v == nullptr || v->components != 1) {
            throw ValueError(
                fmt::format("step {}: --id-variable '{}' is not a scalar of the "
                            "particle part here",
                            in.step, ids_.choice().variable));
        }
        gathered_.values(*v, k, id_values_);
        in.id_values = id_values_;
    }
}

tracking::StepParticles StepReader::track_view(const store::ParticleStep& p) {
    return tracker_input(p.position, names_, components_, p.attributes, scratch_);
}

void StepReader::resume_tracking(const store::Store& s) {
    const auto& m = s.manifest();
    const auto last = s.read_step(m.steps.size() - 1);
    const auto names = s.attribute_names({});
    std::vector<int> components;
    components.reserve(names.size());
    for (const auto& n : names) {
        components.push_back(m.attribute(n)->components);
    }
    std::vector<float> scratch;
    const auto sp = tracker_input(last.position, names, components, last.attributes, scratch);
    ids_.resume_tracking(sp, last.ids, m.ids.max + 1);
}

store::PartStep StepReader::part(std::size_t k) const {
    const auto& g = data_.geometry->parts[k];
    store::PartStep s;
    s.number = g.number;
    s.name = g.name;
    s.xyz.resize(3 * g.node_count());
    for (std::size_t i = 0; i < g.node_count(); ++i) {
        s.xyz[3 * i] = g.x[i];
        s.xyz[3 * i + 1] = g.y[i];
        s.xyz[3 * i + 2] = g.z[i];
    }
    for (const auto& b : g.blocks) {
        s.elements.push_back({std::string(ensight::keyword(b.type)), b.element_count(),
                              b.connectivity, b.counts, b.face_counts});
    }
    for (const auto& v : layout_.part_variables) {
        const auto* d = data_.find_variable(v.name);
        s.values.push_back(d && k < d->part_values.size() ? d->part_values[k]
                                                          : std::vector<float>{});
    }
    return s;
}

bool StepReader::same_topology(const std::vector<store::PartStep>& parts) const {
    if (parts.size() != previous_.size()) {
        return false;
    }
    for (std::size_t k = 0; k < parts.size(); ++k) {
        const auto& a = parts[k];
        const auto& b = previous_[k];
        if (a.number != b.number || a.name != b.name || a.xyz.size() != b.coordinates ||
            a.elements != b.elements) {
            return false;
        }
    }
    return true;
}

}  // namespace granary::convert
