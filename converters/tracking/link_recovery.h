#pragma once
// Scores tracked IDs against true ones, step by step: for runs whose identities are known (a
// generated run, a real run that also exports its IDs), how many of the true frame-to-frame
// links the tracker kept, and how many it made falsely. Used by the tests and the benchmark.

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>

namespace granary::tracking {

/// Totals over the steps scored so far.
struct LinkRecovery {
    std::size_t true_links = 0;  ///< particles present in two consecutive steps
    std::size_t recovered = 0;   ///< of those, given the same tracked ID in both
    /// Particles given a tracked ID that a different true particle held in the step before: a
    /// newcomer continuing a particle that left, or two particles' lines swapped.
    std::size_t false_links = 0;
    std::size_t true_born = 0;  ///< after the first step
    std::size_t true_ended = 0;

    /// recovered / true_links (1 without links).
    [[nodiscard]] double rate() const;
};

class LinkScorer {
  public:
    /// Adds one step: each particle's true ID and tracked ID, in the same order. Throws
    /// ValueError for sizes that differ or a true ID given twice.
    void add_step(std::span<const std::int64_t> truth, std::span<const std::uint64_t> tracked);

    [[nodiscard]] const LinkRecovery& result() const { return result_; }

  private:
    std::map<std::int64_t, std::uint64_t> before_;  // true ID → tracked ID, previous step
    std::map<std::uint64_t, std::int64_t> owner_;   // tracked ID → true ID, previous step
    bool first_ = true;
    LinkRecovery result_;
};

}  // namespace granary::tracking
