#include "core/staged_directory.h"

#include <fmt/format.h>
#include <unistd.h>

#include "core/durable_io.h"
#include "core/error.h"
#include "core/staging_registry.h"
#include "core/stale_staging.h"

namespace fs = std::filesystem;

namespace granary {
namespace {

fs::path sibling(const fs::path& target, const char* tag) {
    return target.parent_path() /
           fmt::format(".{}.{}-{}", target.filename().string(), tag, ::getpid());
}

fs::path folder_of(const fs::path& path) {
    return path.parent_path().empty() ? fs::path(".") : path.parent_path();
}

}  // namespace

StagedDirectory::StagedDirectory(fs::path target, bool replace)
    : target_(std::move(target)), replace_(replace) {
    if (target_.filename().empty()) {
        target_ = target_.parent_path();
    }
    if (fs::exists(target_) && !replace_) {
        throw ValueError(fmt::format(
            "output folder '{}' already exists (pass --force to replace it)", target_.string()));
    }
    if (!target_.parent_path().empty()) {
        std::error_code ec;
        fs::create_directories(target_.parent_path(), ec);
        if (ec) {
            throw IoError(fmt::format("cannot create folder '{}': {}",
                                      target_.parent_path().string(), ec.message()));
        }
    }
    remove_stale_staging(folder_of(target_), target_.filename().string());
    staging_ = sibling(target_, "partial");
    std::error_code ec;
    fs::remove_all(staging_, ec);
    if (!fs::create_directory(staging_, ec) || ec) {
        throw IoError(fmt::format("cannot create staging folder '{}': {}", staging_.string(),
                                  ec ? ec.message() : "already exists"));
    }
    staging::register_folder(staging_);
}

StagedDirectory::~StagedDirectory() {
    staging::forget_folder(staging_);
    if (!committed_) {
        std::error_code ec;
        fs::remove_all(staging_, ec);
    }
}

void StagedDirectory::commit() {
    // Every file's data and every name inside on disk before the folder gets its final name.
    durable::sync_filesystem_of(staging_);
    fs::path old;
    if (fs::exists(target_)) {
        if (!replace_) {
            throw ValueError(
                fmt::format("output folder '{}' appeared while writing", target_.string()));
        }
        old = sibling(target_, "old");
        durable::rename_durably(target_, old);
    }
    durable::rename_durably(staging_, target_);
    committed_ = true;
    staging::forget_folder(staging_);
    if (!old.empty()) {
        std::error_code ec;
        fs::remove_all(old, ec);
    }
}

}  // namespace granary
