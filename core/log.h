#pragma once
// The one logging facility: messages for people go to stderr through here, never std::cout.

#include <fmt/format.h>

#include <string_view>

namespace granary::log {

enum class Level { debug, info, warn, error, off };

/// Sets the lowest level that is printed (default: info).
void set_level(Level level);
/// Writes one already-formatted line at `level`.
void write(Level level, std::string_view message);

template <typename... Args>
void debug(fmt::format_string<Args...> f, Args&&... args) {
    write(Level::debug, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void info(fmt::format_string<Args...> f, Args&&... args) {
    write(Level::info, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void warn(fmt::format_string<Args...> f, Args&&... args) {
    write(Level::warn, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void error(fmt::format_string<Args...> f, Args&&... args) {
    write(Level::error, fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace granary::log
