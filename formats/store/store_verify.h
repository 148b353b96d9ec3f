#pragma once
// `granary verify`: every block of a store read and checked against its checksum, and every step
// the manifest lists checked for the blocks it needs and read back with the particle count the
// manifest gives. Problems are collected, not thrown: one damaged block does not hide another.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "formats/store/store_reader.h"

namespace granary::store {

/// One thing wrong with a store.
struct VerifyProblem {
    /// The file it is in, relative to the store ("chunks/c000003.gch", "manifest.json").
    std::string file;
    /// The step (of the store, not of the chunk) it damages; absent for chunk-wide blocks and
    /// for a chunk that cannot be opened at all.
    std::optional<std::size_t> step;
    /// The block, e.g. "column 'velocity' brick 2", "brick counts", "sorted ids 0"; empty when
    /// the problem is not one block's.
    std::string block;
    /// What is wrong, e.g. "fails its checksum".
    std::string reason;
};

struct VerifyReport {
    std::size_t chunks = 0;           ///< chunks the manifest lists
    std::size_t steps = 0;            ///< steps the manifest lists
    std::size_t blocks_checked = 0;   ///< blocks read and checked against their checksums
    std::uint64_t bytes_checked = 0;  ///< their stored bytes
    std::size_t steps_intact = 0;     ///< steps with every block intact that read back whole
    /// The first `max_problems` problems, in chunk and block order.
    std::vector<VerifyProblem> problems;
    /// Every problem found, also those beyond `max_problems`.
    std::size_t problems_found = 0;

    [[nodiscard]] bool intact() const { return problems_found == 0; }
};

/// Called after each chunk: chunks done, chunks in all.
using VerifyProgress = std::function<void(std::size_t done, std::size_t total)>;

/// Checks `store` against its manifest: opens every chunk (size and directory checksum against
/// the manifest's seal), reads and checksums every block, checks that every listed step has its
/// blocks (brick counts and bounds, one column block per brick and attribute of the right size,
/// presence when some rows are absent, part coordinates) and that they agree with the manifest's
/// particle count, and reads every step back with `Store::read_step`. Keeps going after a
/// problem; throws only for what is not the store's fault (std::bad_alloc).
[[nodiscard]] VerifyReport verify_store(const Store& store, const VerifyProgress& progress = {},
                                        std::size_t max_problems = 100);

/// One line for a problem: "chunks/c000001.gch: step 3: column 'position' brick 0: reason".
[[nodiscard]] std::string describe(const VerifyProblem& problem);

}  // namespace granary::store
