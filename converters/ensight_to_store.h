#pragma once
// `granary convert`: an EnSight run into a Granary store. Steps are read in order (IDs are
// resolved there: from the file, from a variable, by order, or by tracking), grouped into
// chunks, and chunks are encoded and written in parallel (TBB pipeline) with a bounded number
// in flight, so memory does not grow with the number of steps.

#include <cstdint>
#include <filesystem>
#include <string>

#include "converters/tracking/particle_tracker.h"
#include "formats/store/manifest.h"
#include "formats/store/store_writer.h"

namespace granary::convert {

enum class IdSource {
    file,      ///< the IDs the measured files hold
    variable,  ///< a per-particle variable holds them (as floats)
    order,     ///< the position in the file, when every step has the same count
    track,     ///< matched between steps by predicted position
};

struct ConvertOptions {
    IdSource ids = IdSource::file;
    std::string id_variable;
    tracking::TrackerOptions tracker;
    store::StoreOptions store;
    bool replace = false;
    /// Add the steps of the run that the store does not have yet.
    bool append = false;
    /// When another process writes the store (an append, or the store --force replaces).
    store::WhenLocked when_locked = store::WhenLocked::fail;
    bool progress = true;
    /// Chunks held in memory at once (reading, encoding, waiting to be listed).
    std::size_t chunks_in_flight = 3;
};

struct ConvertSummary {
    std::size_t steps_written = 0;
    std::size_t steps_total = 0;
    std::size_t chunks_written = 0;
    std::uint64_t particles_written = 0;  ///< over the steps written
    std::uint64_t stored_bytes = 0;       ///< of the whole store
    std::uint64_t raw_bytes = 0;          ///< of the whole store, decoded
    store::IdInfo ids;
    double seconds = 0.0;
};

/// Converts `case_file` into the store at `store_path`. Throws ValueError for options that do
/// not fit the run (no IDs in the files, counts that change with --ids order, an appended run
/// whose attributes differ), FormatError / IoError from the reader and writer.
ConvertSummary convert_ensight(const std::filesystem::path& case_file,
                               const std::filesystem::path& store_path,
                               const ConvertOptions& options);

}  // namespace granary::convert
