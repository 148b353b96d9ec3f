#pragma once
// `granary convert`: an EnSight run into a Granary store. The particles are the run's measured
// data or a geometry part of points (particle_part.h); steps are read in order (step_reader.h,
// IDs resolved there: id_source.h), grouped into chunks, and chunks are encoded and written in
// parallel (TBB pipeline) with a bounded number in flight, so memory does not grow with the
// number of steps.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "converters/id_source.h"
#include "converters/particle_part.h"
#include "converters/tracking/particle_tracker.h"
#include "formats/store/manifest.h"
#include "formats/store/store_writer.h"

namespace granary::convert {

struct ConvertOptions {
    /// automatic: see choose_ids (id_source.h).
    IdSource ids = IdSource::automatic;
    std::string id_variable;
    /// The part that holds the particles, by name or number (--particles); empty: measured
    /// data, or the one part of only points when the run has none.
    std::string particles;
    tracking::TrackerOptions tracker;
    store::StoreOptions store;
    bool replace = false;
    /// Add the steps of the run that the store does not have yet.
    bool append = false;
    /// When another process writes the store (an append, or the store --force replaces).
    store::WhenLocked when_locked = store::WhenLocked::fail;
    bool progress = true;
    /// Steps held in memory at once (read, being added to their chunk, waiting to be listed),
    /// besides the two the chunk being built keeps.
    std::size_t steps_in_flight = 2;
};

struct ConvertSummary {
    std::size_t steps_written = 0;
    std::size_t steps_total = 0;
    std::size_t chunks_written = 0;
    std::uint64_t particles_written = 0;  ///< over the steps written
    std::uint64_t stored_bytes = 0;       ///< of the whole store
    std::uint64_t raw_bytes = 0;          ///< of the whole store, decoded
    store::IdInfo ids;
    /// The ID variable was taken for its ID-like name (no --ids, no --id-variable).
    bool id_variable_by_name = false;
    /// The part taken as the particles; nothing for measured particles.
    std::optional<ParticlePart> particle_part;
    double seconds = 0.0;
};

/// Converts `case_file` into the store at `store_path`. Throws ValueError for options that do
/// not fit the run (no IDs in the files, counts that change with --ids order, no particles or
/// an unknown --particles part, an appended run whose attributes differ), FormatError / IoError
/// from the reader and writer.
ConvertSummary convert_ensight(const std::filesystem::path& case_file,
                               const std::filesystem::path& store_path,
                               const ConvertOptions& options);

}  // namespace granary::convert
