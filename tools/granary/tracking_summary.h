#pragma once
// How `granary convert` and `granary info` report what the tracker did (--ids track), in
// words and as JSON, from the counts the store's manifest keeps.

#include <nlohmann/json.hpp>
#include <string>

#include "formats/store/manifest.h"

namespace granary::cli {

/// "6000 links, 3 ambiguous, 0 born, 0 ended; estimated accuracy 99.98 % (about 1 wrong link)".
std::string tracking_words(const store::IdInfo& ids);

/// {linked, ambiguous, born, ended, expected_wrong, estimated_accuracy}.
nlohmann::json tracking_json(const store::IdInfo& ids);

}  // namespace granary::cli
