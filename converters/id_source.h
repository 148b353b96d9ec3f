#pragma once
// Persistent particle IDs for `granary convert`: which source a run's IDs come from (the files'
// ids, a variable, the file order, or the tracker), and each step's IDs from it, checked.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "converters/tracking/particle_tracker.h"
#include "formats/ensight/case_file.h"

namespace granary::convert {

enum class IdSource {
    automatic,  ///< not chosen: file for measured runs; for a particle part see choose_ids
    file,       ///< the ids the files hold (measured ids, or a part's `node id given`)
    variable,   ///< a float variable holds them (per measured node, per node or per element)
    order,      ///< the position in the file, when every step has the same count
    track,      ///< matched between steps by predicted position
};

/// "file", "variable", "order" or "track", as the store's manifest names them.
[[nodiscard]] std::string id_source_name(IdSource source);

/// Where a conversion's IDs come from, once the run is known.
struct IdChoice {
    IdSource source = IdSource::file;
    std::string variable;  ///< for IdSource::variable
    bool by_name = false;  ///< the variable was taken for its ID-like name, not asked for
};

/// What the run offers for its IDs.
struct IdOffer {
    const ensight::CaseDefinition* run = nullptr;
    bool particle_part = false;   ///< the particles are a part, not measured data
    bool node_ids_given = false;  ///< the part's geometry has `node id given`
};

/// Resolves `requested` (and --id-variable `variable`) against the run: a given variable must
/// exist where the particles are (measured, or per node / per element for a part). By default a
/// measured run takes its files' ids; a particle part an ID-like variable (id, id_n,
/// particle_id, atom_id) before its node ids, which VTK writes as 0-based indices, not
/// identities. Throws ValueError naming what is missing and what to use instead.
[[nodiscard]] IdChoice choose_ids(IdSource requested, const std::string& variable,
                                  const IdOffer& offer);

/// One step's particles as ID resolution sees them.
struct IdInput {
    std::size_t step = 0;
    double time = 0.0;
    double dt = 0.0;  ///< from the previous step
    std::size_t count = 0;
    std::span<const std::int32_t> file_ids;
    std::span<const float> id_values;  ///< the ID variable's values, one per particle
    tracking::StepParticles track;     ///< for IdSource::track
};

/// Gives each step's particles their IDs from the chosen source, checking them.
class IdResolver {
  public:
    IdResolver(IdChoice choice, const tracking::TrackerOptions& tracker);

    /// The IDs of `in`'s particles, in their order. Throws ValueError naming the step (index
    /// and time), the particle's position in the file and the value for an ID that is negative,
    /// not a whole number, out of range or (from a variable) listed twice within the step.
    void resolve(const IdInput& in, std::vector<std::uint64_t>& ids);

    [[nodiscard]] const IdChoice& choice() const { return choice_; }
    /// --append with --ids order: every step must have the count the store's steps have.
    void expect_count(std::size_t n) { first_count_ = n; }
    /// --append with --ids track: continue from the store's last step.
    void resume_tracking(const tracking::StepParticles& last, std::span<const std::uint64_t> ids,
                         std::uint64_t next_id);
    [[nodiscard]] const tracking::TrackingStats& tracking() const { return tracker_.stats(); }

  private:
    void from_file(const IdInput& in, std::vector<std::uint64_t>& ids) const;
    void from_variable(const IdInput& in, std::vector<std::uint64_t>& ids);
    void by_order(const IdInput& in, std::vector<std::uint64_t>& ids);

    IdChoice choice_;
    tracking::ParticleTracker tracker_;
    std::optional<std::size_t> first_count_;
    std::vector<std::uint64_t> seen_;  // one bit per ID a variable can hold exactly
};

/// The tracker's view of a step: `xyz` and the attributes found by attribute_role among
/// `names` (with `components` and `values` per attribute). A diameter is halved into `scratch`.
[[nodiscard]] tracking::StepParticles tracker_input(std::span<const float> xyz,
                                                    std::span<const std::string> names,
                                                    std::span<const int> components,
                                                    std::span<const std::vector<float>> values,
                                                    std::vector<float>& scratch);

}  // namespace granary::convert
