#include "core/stale_staging.h"

#include <signal.h>

#include <cerrno>
#include <charconv>
#include <climits>
#include <system_error>

#include "core/error.h"
#include "core/log.h"

namespace fs = std::filesystem;

namespace granary {
namespace {

// A whole non-empty run of decimal digits, as a positive value a pid can have.
std::optional<std::int64_t> positive_number(std::string_view text) {
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty() || text[0] == '+' ||
        text[0] == '-' || value <= 0 || value > INT_MAX) {
        return std::nullopt;
    }
    return value;
}

// A lower-case word, digits allowed after its first letter ("partial", "tmp", "array3").
bool is_tag(std::string_view text) {
    if (text.empty() || text[0] < 'a' || text[0] > 'z') {
        return false;
    }
    for (const char c : text) {
        if ((c < 'a' || c > 'z') && (c < '0' || c > '9')) {
            return false;
        }
    }
    return true;
}

}  // namespace

std::optional<StagingName> parse_staging_name(std::string_view file_name) {
    if (file_name.size() < 2 || file_name[0] != '.') {
        return std::nullopt;
    }
    const auto dot = file_name.rfind('.');
    if (dot == 0 || dot + 1 >= file_name.size()) {
        return std::nullopt;
    }
    const auto suffix = file_name.substr(dot + 1);  // tag-pid or tag-pid-n
    const auto dash = suffix.find('-');
    if (dash == std::string_view::npos || !is_tag(suffix.substr(0, dash))) {
        return std::nullopt;
    }
    auto numbers = suffix.substr(dash + 1);
    const auto second = numbers.find('-');
    if (second != std::string_view::npos) {
        std::uint64_t serial = 0;
        const auto rest = numbers.substr(second + 1);
        const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), serial);
        if (rest.empty() || ec != std::errc() || end != rest.data() + rest.size()) {
            return std::nullopt;
        }
        numbers = numbers.substr(0, second);
    }
    const auto pid = positive_number(numbers);
    if (!pid) {
        return std::nullopt;
    }
    return StagingName{std::string(file_name.substr(1, dot - 1)),
                       std::string(suffix.substr(0, dash)), *pid};
}

bool process_running(std::int64_t pid) {
    if (pid <= 0 || pid > INT_MAX) {
        return false;  // kill() would signal a process group, not ask about one process
    }
    return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
}

std::vector<fs::path> remove_stale_staging(const fs::path& folder,
                                           std::optional<std::string_view> target) {
    std::vector<fs::path> stale;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const auto name = parse_staging_name(it->path().filename().string());
        if (name && (!target || name->target == *target) && !process_running(name->pid)) {
            stale.push_back(it->path());
        }
    }
    if (ec && ec != std::errc::no_such_file_or_directory) {
        throw IoError(fmt::format("cannot list '{}': {}", folder.string(), ec.message()));
    }
    for (const auto& path : stale) {
        fs::remove_all(path, ec);
        if (ec) {
            throw IoError(fmt::format("cannot remove '{}', left by a process that is gone: {}",
                                      path.string(), ec.message()));
        }
        log::info("removed '{}', left by process {} that is gone", path.string(),
                  parse_staging_name(path.filename().string())->pid);
    }
    return stale;
}

}  // namespace granary
