#pragma once
// Persistent particle IDs for runs whose files carry none (or carry only file-order numbers):
// each step's particles are linked one-to-one with the previous step's, optimally over all
// candidate links near their predicted positions.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace granary::tracking {

namespace detail {
struct TrackerWorkspace;  // buffers kept between calls, defined in particle_tracker.cpp
}  // namespace detail

/// How the tracker scores and gates candidate links (particle_tracker.cpp says how).
struct TrackerOptions {
    /// A previous-step particle and a next-step one may be linked when the next one's
    /// back-prediction x1 − v1·dt/2 lies within search_fraction × (the previous particle's
    /// radius) of the previous one's forward prediction x0 + v0·dt/2 (one step's velocity alone
    /// takes the whole dt; without velocities, the positions). Real collisional flow misses the
    /// trapezoid prediction by several radii (up to 14 on the chute run), hence the wide gate: the
    /// linking is optimal over all candidates, so a wide gate costs search time, not accuracy.
    double search_fraction = 8.0;
    /// The absolute gate (m) used when the previous step has no radii.
    double search_radius = 0.0;
    /// Candidates kept per previous-step particle, nearest first.
    std::size_t candidates = 6;
    /// Weights of the velocity and angular-velocity changes in a link's cost, relative to the
    /// prediction miss, each scaled by the mean sizes the previous step's links had.
    double velocity_weight = 0.3;
    double spin_weight = 0.3;
    /// The velocity-jump pass links what is left within jump_fraction × radius of the segment
    /// between v0·dt and v1·dt.
    double jump_fraction = 1.0;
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
    /// Links whose chance of being wrong (see expected_wrong) is 1 % or more.
    std::size_t ambiguous = 0;
    /// Next-step particles with no predecessor (on the first call: every particle).
    std::size_t born = 0;
    /// Previous-step particles with no successor.
    std::size_t ended = 0;
    /// Links (counted in `linked` too) found only by allowing the velocity to jump within the
    /// step, as at an impact: the displacement lies between the two steps' velocities × dt.
    std::size_t velocity_jumps = 0;
    /// The expected number of wrong links among `linked`: the sum over links of the chance
    /// that the best linking without the link is the true one, from its regret (how much
    /// more that linking costs) and the spread of the links' own costs.
    double expected_wrong = 0.0;

    /// 1 − expected_wrong / linked (1 without links).
    [[nodiscard]] double estimated_accuracy() const;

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
    /// Puts the next step in cell order into the workspace (the grid over its predictions).
    void sort_next_step(const StepParticles& step, double dt);
    /// Links the kept previous step to the sorted next one, into the workspace's links.
    TrackingStats link_steps(double dt);
    /// Makes the next step the kept one.
    void commit(std::uint64_t next_id, const TrackingStats& stats);

    TrackerOptions options_;
    std::uint64_t next_id_ = 1;
    // The previous step, copied (the caller's spans end with the call) in grid-cell order, so
    // that the next step's searches run through memory nearly in order.
    std::vector<float> xyz_;
    std::vector<float> velocity_;
    std::vector<float> radius_;
    std::vector<float> angular_velocity_;
    std::vector<float> kind_;
    std::vector<std::uint64_t> ids_;
    TrackingStats total_;
    TrackingStats last_;
    std::unique_ptr<detail::TrackerWorkspace> work_;
};

}  // namespace granary::tracking
