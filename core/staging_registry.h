#pragma once
// The staging folders this process is filling (StagedDirectory). A file committed inside one is
// not visible under its final path until the whole folder is committed, which flushes the folder
// to disk at once: so such a file needs only its rename, not an fsync of its own. One flush per
// file costs several milliseconds on real disks (a generated run of 73 files: 0.8 s of 0.9 s).

#include <filesystem>

namespace granary::staging {

/// Marks `folder` as a staging folder being filled (until forget_folder).
void register_folder(const std::filesystem::path& folder);
void forget_folder(const std::filesystem::path& folder);
/// Whether `path` lies inside a registered staging folder (compared as absolute, normal paths).
[[nodiscard]] bool inside_registered_folder(const std::filesystem::path& path);

}  // namespace granary::staging
