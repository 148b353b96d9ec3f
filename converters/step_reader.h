#pragma once
// The steps of an EnSight run as the store holds them: the particles (from measured data or
// from the particle part) with their attributes and IDs, and the other parts as surfaces with
// their variables. Steps are read in order; memory is one step.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "converters/id_source.h"
#include "converters/particle_part.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/manifest.h"
#include "formats/store/step_content.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_writer.h"

namespace granary::convert {

/// The per-particle and per-part variables a step holds, in the order of the case file
/// (complex variables as their real and imaginary parts).
struct VariableLayout {
    std::vector<store::AttributeInfo> attributes;  ///< [0] position
    std::vector<store::PartVariableInfo> part_variables;
};

/// The layout of `run`: measured variables become attributes, or with a particle part its node
/// and element variables (also kept as part variables when `other_parts` exist); the ID variable
/// becomes the IDs and is not kept.
[[nodiscard]] VariableLayout layout_of(const ensight::EnsightRun& run, const IdChoice& ids,
                                       bool particle_part, bool other_parts,
                                       const store::StoreOptions& options);

/// Reads the run's steps in order and turns each into what the store holds.
class StepReader {
  public:
    /// `particles`: the particle part, or nothing for measured data. The references must
    /// outlive the reader.
    StepReader(const ensight::EnsightRun& run, const VariableLayout& layout,
               std::optional<ParticlePart> particles, IdResolver& ids);

    /// Step `step` into `c`, whose arrays are reused: the particle arrays are swapped with the
    /// reader's, so that a converter cycling a few StepContents through its pipeline reads
    /// every step into memory it has touched before. `topology_changed` says whether its parts
    /// differ from the last step's.
    void next_into(std::size_t step, store::StepContent& c, bool& topology_changed);

    /// --append with --ids track: the tracker continues from the store's last step.
    void resume_tracking(const store::Store& s);

  private:
    void measured_particles(store::ParticleStep& p, IdInput& in);
    void part_particles(store::ParticleStep& p, IdInput& in, std::size_t k);
    [[nodiscard]] store::PartStep part(std::size_t k) const;
    [[nodiscard]] bool same_topology(const std::vector<store::PartStep>& parts) const;
    [[nodiscard]] tracking::StepParticles track_view(const store::ParticleStep& p);

    struct Topology {
        int number;
        std::string name;
        std::size_t coordinates;
        std::vector<store::PartElements> elements;
    };

    const ensight::EnsightRun& run_;
    const VariableLayout& layout_;
    std::optional<ParticlePart> particles_;
    IdResolver& ids_;
    ensight::StepData data_;
    PartParticles gathered_;
    std::vector<float> id_values_;
    std::vector<float> scratch_;
    std::vector<std::string> names_;  // the attributes after position, for the tracker
    std::vector<int> components_;
    std::vector<Topology> previous_;
};

}  // namespace granary::convert
