#include "tools/granary/tracking_summary.h"

#include <fmt/format.h>

#include <cmath>

namespace granary::cli {
namespace {

/// 1 − expected wrong / links: the tracker's own estimate (ParticleTracker's stats).
double estimated_accuracy(const store::IdInfo& ids) {
    return ids.linked == 0 ? 1.0 : 1.0 - ids.expected_wrong / static_cast<double>(ids.linked);
}

}  // namespace

std::string tracking_words(const store::IdInfo& ids) {
    const auto wrong = static_cast<long long>(std::llround(ids.expected_wrong));
    return fmt::format(
        "{} links, {} ambiguous, {} born, {} ended; estimated accuracy {:.3f} % (about {} wrong "
        "link{})",
        ids.linked, ids.ambiguous, ids.born, ids.ended, 100.0 * estimated_accuracy(ids), wrong,
        wrong == 1 ? "" : "s");
}

nlohmann::json tracking_json(const store::IdInfo& ids) {
    return {{"linked", ids.linked},
            {"ambiguous", ids.ambiguous},
            {"born", ids.born},
            {"ended", ids.ended},
            {"expected_wrong", ids.expected_wrong},
            {"estimated_accuracy", estimated_accuracy(ids)}};
}

}  // namespace granary::cli
