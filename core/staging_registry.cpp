#include "core/staging_registry.h"

#include <algorithm>
#include <mutex>
#include <vector>

namespace fs = std::filesystem;

namespace granary::staging {
namespace {

struct Registry {
    std::mutex mutex;
    std::vector<fs::path> folders;
};

Registry& registry() {
    static Registry r;
    return r;
}

fs::path normal(const fs::path& p) {
    std::error_code ec;
    const auto absolute = fs::absolute(p, ec);
    auto n = (ec ? p : absolute).lexically_normal();
    // "a/b/" names the folder a/b: without the empty last element, so that it contains a/b/c.
    return n.has_filename() || !n.has_parent_path() ? n : n.parent_path();
}

bool contains(const fs::path& folder, const fs::path& path) {
    const auto [f, p] = std::mismatch(folder.begin(), folder.end(), path.begin(), path.end());
    return f == folder.end() && p != path.end();
}

}  // namespace

void register_folder(const fs::path& folder) {
    auto& r = registry();
    const std::lock_guard lock(r.mutex);
    r.folders.push_back(normal(folder));
}

void forget_folder(const fs::path& folder) {
    auto& r = registry();
    const auto key = normal(folder);
    const std::lock_guard lock(r.mutex);
    const auto it = std::find(r.folders.begin(), r.folders.end(), key);
    if (it != r.folders.end()) {
        r.folders.erase(it);
    }
}

bool inside_registered_folder(const fs::path& path) {
    auto& r = registry();
    const auto key = normal(path);
    const std::lock_guard lock(r.mutex);
    return std::any_of(r.folders.begin(), r.folders.end(),
                       [&](const fs::path& folder) { return contains(folder, key); });
}

}  // namespace granary::staging
