#pragma once
// EnSight 6's global node list (ensight-format.md §3): the file has one coordinate list and
// elements name global nodes, by id when ids are given, else by 1-based position. Each part we
// return holds only the nodes its elements use, in ascending global position (file order);
// `source_nodes` keeps those global 0-based positions and connectivity becomes part-local.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "formats/ensight/ensight_data.h"

namespace granary::ensight {

/// An id → 0-based position map: open addressing with linear probing in two flat arrays,
/// sized from the number of ids (never from their values).
class IdIndex {
  public:
    /// Builds the map; returns the position of the first id listed twice, if any.
    std::optional<std::size_t> build(std::span<const std::int32_t> ids) {
        std::size_t cap = 16;
        while (cap < 2 * ids.size()) {
            cap *= 2;
        }
        keys_.assign(cap, 0);
        values_.assign(cap, -1);
        mask_ = cap - 1;
        for (std::size_t i = 0; i < ids.size(); ++i) {
            std::size_t h = slot(ids[i]);
            while (values_[h] >= 0) {
                if (keys_[h] == ids[i]) {
                    return i;
                }
                h = (h + 1) & mask_;
            }
            keys_[h] = ids[i];
            values_[h] = static_cast<std::int32_t>(i);
        }
        return std::nullopt;
    }
    [[nodiscard]] std::int32_t find(std::int32_t id) const {
        if (values_.empty()) {
            return -1;
        }
        std::size_t h = slot(id);
        while (values_[h] >= 0) {
            if (keys_[h] == id) {
                return values_[h];
            }
            h = (h + 1) & mask_;
        }
        return -1;
    }

  private:
    [[nodiscard]] std::size_t slot(std::int32_t id) const {
        std::uint32_t h = static_cast<std::uint32_t>(id) * 2654435761u;
        h ^= h >> 15;
        return static_cast<std::size_t>(h) & mask_;
    }

    std::vector<std::int32_t> keys_;
    std::vector<std::int32_t> values_;
    std::size_t mask_ = 0;
};

/// EnSight 6's global coordinate list and the bookkeeping to cut parts out of it.
struct GlobalNodes {
    std::vector<float> xyz;  // interleaved
    std::vector<std::int32_t> ids;
    bool by_id = false;  // connectivity names ids (node id given)
    IdIndex index;
    std::vector<std::int32_t> local_of;  // scratch: global position → local index, else -1

    [[nodiscard]] std::size_t size() const { return xyz.size() / 3; }
};

/// Turns a finished EnSight 6 part, whose connectivity still holds global 0-based positions, into
/// one holding only its nodes with local connectivity (`keep_ids`: copy their node ids too).
void localize_es6_part(Part& part, GlobalNodes& g, bool keep_ids);

}  // namespace granary::ensight
