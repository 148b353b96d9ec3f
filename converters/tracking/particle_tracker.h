#pragma once
// Persistent particle IDs for runs whose files carry none (or carry only file-order numbers):
// each step's particles are matched one-to-one with the previous step's by predicted position.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace granary::tracking {

namespace detail {
struct TrackerWorkspace;  // buffers kept between calls, defined in particle_tracker.cpp
}  // namespace detail

/// How far a particle may lie from where it was predicted and still be linked.
struct TrackerOptions {
    /// A previous-step particle and a next-step one are linked when the next one lies within
    /// search_fraction × (the previous particle's radius) of the predicted position x + v·dt,
    /// v the mean of the two particles' velocities (one step's alone if only it has them; x
    /// itself without velocities).
    double search_fraction = 0.5;
    /// The absolute search radius (m) used when the previous step has no radii.
    double search_radius = 0.0;
};

/// One step's particles, in file order. The spans need only stay valid during the call.
struct StepParticles {
    std::span<const float> xyz;       ///< interleaved x y z, 3 per particle
    std::span<const float> velocity;  ///< interleaved, 3 per particle, or empty
    std::span<const float> radius;    ///< 1 per particle, or empty
    /// Interleaved, 3 per particle, or empty.
    std::span<const float> angular_velocity;
    /// 1 per particle, or empty: a type or material number that a particle keeps, so that
    /// only particles of equal kind are linked.
    std::span<const float> kind;
};

/// What the matching did, as counts of particles.
struct TrackingStats {
    /// Next-step particles that kept the ID of a previous-step one.
    std::size_t linked = 0;
    /// Links made although a second candidate lay within the search radius of either end.
    std::size_t ambiguous = 0;
    /// Next-step particles with no predecessor (on the first call: every particle).
    std::size_t born = 0;
    /// Previous-step particles with no successor.
    std::size_t ended = 0;
    /// Links (counted in `linked` too) found only by allowing the velocity to jump within the
    /// step, as at an impact: the displacement lies between the two steps' velocities × dt.
    std::size_t velocity_jumps = 0;

    TrackingStats& operator+=(const TrackingStats& other);
};

/// Gives the particles of consecutive steps persistent IDs; particle_tracker.cpp says how.
class ParticleTracker {
  public:
    /// Throws ValueError for a non-positive search_fraction or a negative search_radius.
    explicit ParticleTracker(TrackerOptions options = {});
    ~ParticleTracker();
    /// A moved-from tracker may only be assigned to or destroyed.
    ParticleTracker(ParticleTracker&&) noexcept;
    ParticleTracker& operator=(ParticleTracker&&) noexcept;

    /// IDs for the next step's particles, in its order: a particle linked to one of the previous
    /// step keeps that particle's ID; an unlinked one gets a new ID (1, 2, 3, … in order of first
    /// appearance, never reused). The first call numbers all particles 1..n. `dt` is the time
    /// from the previous step to this one. Throws ValueError for inconsistent input, which
    /// leaves the tracker as it was.
    std::vector<std::uint64_t> next(const StepParticles& step, double dt);

    /// Continues from a step read back instead of tracked here (the last step of a store that
    /// more steps are appended to): its particles, their IDs, and the next unused ID. Throws
    /// ValueError for inconsistent sizes, leaving the tracker as it was.
    void resume(const StepParticles& step, std::span<const std::uint64_t> ids,
                std::uint64_t next_id);

    /// Totals over all calls.
    [[nodiscard]] const TrackingStats& stats() const { return total_; }
    /// Counts for the last call.
    [[nodiscard]] const TrackingStats& last_stats() const { return last_; }

  private:
    TrackerOptions options_;
    std::uint64_t next_id_ = 1;
    // The previous step, copied (the caller's spans end with the call) in grid-cell order, so
    // that the next step's searches run through memory nearly in order.
    std::vector<float> xyz_;
    std::vector<float> velocity_;
    std::vector<float> radius_;
    std::vector<std::uint64_t> ids_;
    TrackingStats total_;
    TrackingStats last_;
    std::unique_ptr<detail::TrackerWorkspace> work_;
};

}  // namespace granary::tracking
