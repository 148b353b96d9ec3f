#pragma once
// Pathlines from a store: the trajectories of chosen particles over a range of steps, cut into
// polylines where a particle is absent (it left the domain, or had not entered yet), streamed
// to a sink in batches of particles so that every particle of a large run never needs to be
// held at once.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "formats/store/store_reader.h"

namespace granary::filters {

/// Which particles, which steps.
struct PathlineRequest {
    /// Particles by ID; or `all`; or those inside `select_box` at step `select_step`.
    std::vector<std::uint64_t> ids;
    bool all = false;
    std::optional<store::Box> select_box;
    std::size_t select_step = 0;
    /// Steps first..last (inclusive), every `every`-th of them.
    std::size_t first_step = 0;
    std::optional<std::size_t> last_step;
    std::size_t every = 1;
    /// Attributes carried along the lines (names; all of them when empty).
    std::vector<std::string> attributes;
    /// Memory for one batch of trajectories.
    std::size_t batch_bytes = std::size_t{256} << 20;
};

/// One polyline: a particle's consecutive samples.
struct Pathline {
    std::uint64_t id = 0;
    std::span<const std::size_t> steps;
    std::span<const double> times;
    std::span<const float> xyz;                  ///< 3 per sample
    std::vector<std::span<const float>> values;  ///< per attribute, components per sample
};

class PathlineSink {
  public:
    virtual ~PathlineSink() = default;
    /// Whether the sink lays out its output by the number of samples all lines will hold
    /// together (a VTP file does). Only such sinks are told it: for a selection other than
    /// `all` that spans several batches, counting it costs a pass over the trajectories.
    [[nodiscard]] virtual bool needs_sample_count() const { return false; }
    /// The number of samples of every line together; called before begin(), and only when
    /// needs_sample_count().
    virtual void expect_samples(std::uint64_t /*samples*/) {}
    /// Called once before any line.
    virtual void begin(const std::vector<std::string>& attributes,
                       const std::vector<int>& components) = 0;
    virtual void line(const Pathline& line) = 0;
    virtual void finish() = 0;
};

struct PathlineSummary {
    std::size_t particles = 0;  ///< particles asked for
    std::size_t lines = 0;
    std::size_t samples = 0;
    std::size_t batches = 0;
};

/// The IDs `request` selects (sorted, unique).
[[nodiscard]] std::vector<std::uint64_t> select_particles(const store::Store& store,
                                                          const PathlineRequest& request);

/// Streams the pathlines of `request` into `sink`, particles in ascending ID order.
PathlineSummary extract_pathlines(const store::Store& store, const PathlineRequest& request,
                                  PathlineSink& sink, bool progress = false);

}  // namespace granary::filters
