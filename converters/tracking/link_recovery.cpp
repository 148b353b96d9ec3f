#include "converters/tracking/link_recovery.h"

#include <fmt/format.h>

#include "core/error.h"

namespace granary::tracking {

double LinkRecovery::rate() const {
    return true_links == 0 ? 1.0 : static_cast<double>(recovered) / static_cast<double>(true_links);
}

void LinkScorer::add_step(std::span<const std::int64_t> truth,
                          std::span<const std::uint64_t> tracked) {
    if (truth.size() != tracked.size()) {
        throw ValueError(fmt::format("link scorer: {} true IDs for {} tracked ones", truth.size(),
                                     tracked.size()));
    }
    std::map<std::int64_t, std::uint64_t> now;
    for (std::size_t k = 0; k < truth.size(); ++k) {
        if (!now.emplace(truth[k], tracked[k]).second) {
            throw ValueError(fmt::format("link scorer: true ID {} given twice", truth[k]));
        }
    }
    if (!first_) {
        std::size_t links = 0;
        for (const auto& [id, track] : now) {
            const auto was = before_.find(id);
            if (was == before_.end()) {
                ++result_.true_born;
                continue;
            }
            ++links;
            result_.recovered += was->second == track ? 1 : 0;
        }
        result_.true_links += links;
        result_.true_ended += before_.size() - links;
        for (const auto& [id, track] : now) {
            const auto was = owner_.find(track);
            result_.false_links += was != owner_.end() && was->second != id ? 1 : 0;
        }
    }
    first_ = false;
    owner_.clear();
    for (const auto& [id, track] : now) {
        owner_[track] = id;
    }
    before_ = std::move(now);
}

}  // namespace granary::tracking
