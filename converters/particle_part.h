#pragma once
// Runs that write their particles as a geometry part instead of measured data: VTK's
// vtkEnSightWriter (ParaView's "Save Data" as EnSight) and many exporters write one part whose
// elements are `point`, or a part of nodes without elements, with per-node variables. This
// chooses that part and gathers a step's particles and their values from it.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "formats/ensight/ensight_run.h"

namespace granary::convert {

/// The part taken as the particles.
struct ParticlePart {
    int number = 0;
    std::string name;
    std::size_t nodes = 0;
    std::size_t point_elements = 0;  ///< 0 for a part of nodes without elements
    bool requested = false;          ///< named by --particles rather than found

    /// "part 1 'VTK Part' (6000 point elements)" or "(… nodes, no elements)".
    [[nodiscard]] std::string description() const;
};

/// Whether `part` can hold particles: only `point` elements, or nodes and no elements.
[[nodiscard]] bool holds_only_points(const ensight::Part& part);

/// The parts of `geometry` that could hold particles, in file order.
[[nodiscard]] std::vector<ParticlePart> particle_part_candidates(const ensight::Geometry& geometry);

/// Chooses the particle part from the first step's geometry: the part `request` names (its
/// name or its number), else, when `has_measured` is false, the one candidate. Returns nothing
/// for a measured run without a request. Throws ValueError listing the parts (and saying to use
/// --particles) for an unknown name, for several candidates or for none.
[[nodiscard]] std::optional<ParticlePart> choose_particle_part(const ensight::Geometry& geometry,
                                                               const std::string& request,
                                                               bool has_measured);

/// Where the particle part lies in one step's geometry; throws ValueError when it is absent.
[[nodiscard]] std::size_t find_particle_part(const ensight::Geometry& geometry,
                                             const ParticlePart& part, std::size_t step);

/// One step's particles read off the particle part: the node of each point element in element
/// order (or every node, for a part without elements).
class PartParticles {
  public:
    /// Gathers the particles of `part` (throws ValueError when it is not only points).
    void gather(const ensight::Part& part);

    [[nodiscard]] std::size_t count() const { return nodes_.size(); }
    /// Interleaved x y z.
    [[nodiscard]] const std::vector<float>& xyz() const { return xyz_; }
    /// The `node id given` ids, in particle order; empty when the file has none.
    [[nodiscard]] const std::vector<std::int32_t>& node_ids() const { return node_ids_; }
    /// A node or element variable's values of the part, `components` per particle, in particle
    /// order. Throws ValueError when their count does not fit the part.
    void values(const ensight::VariableData& variable, std::size_t part_index,
                std::vector<float>& out) const;

  private:
    std::vector<std::size_t> nodes_;  // the part-local node of each particle
    std::vector<float> xyz_;
    std::vector<std::int32_t> node_ids_;
    std::size_t node_count_ = 0;
};

}  // namespace granary::convert
