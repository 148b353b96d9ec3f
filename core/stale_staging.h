#pragma once
// Staged output (a StagedFile's temporary, a StagedDirectory's folder) carries the id of the
// process writing it in its name. A process that is killed leaves it behind; a later writer of
// the same output removes what belongs to processes that are gone and leaves alone what a
// running process is still writing.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace granary {

/// What a staged name `.<target>.<tag>-<pid>` or `.<target>.<tag>-<pid>-<n>` says.
struct StagingName {
    std::string target;  ///< the final name it is staged for
    std::string tag;     ///< partial, tmp, old, array3, ...
    std::int64_t pid = 0;
};

/// The parts of `file_name` if it is a staged name, else nothing.
[[nodiscard]] std::optional<StagingName> parse_staging_name(std::string_view file_name);

/// Whether process `pid` exists (kill(pid, 0) does not fail with ESRCH; a process of another
/// user counts as running).
[[nodiscard]] bool process_running(std::int64_t pid);

/// Removes the entries of `folder` (files or whole folders) staged by processes that are not
/// running: with `target`, only those staged for that name. Logs and returns what it removed;
/// throws IoError if one cannot be removed. A folder that does not exist holds nothing.
std::vector<std::filesystem::path> remove_stale_staging(
    const std::filesystem::path& folder, std::optional<std::string_view> target = std::nullopt);

}  // namespace granary
