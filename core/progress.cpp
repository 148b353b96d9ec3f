#include "core/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace granary {

ProgressBar::ProgressBar(std::string label, std::uint64_t total, bool enabled)
    : label_(std::move(label)),
      total_(std::max<std::uint64_t>(total, 1)),
      enabled_(enabled && isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() {
    finish();
}

void ProgressBar::advance(std::uint64_t units) {
    done_ = std::min(total_, done_ + units);
    if (!enabled_) {
        return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_draw_ >= std::chrono::milliseconds(100)) {
        last_draw_ = now;
        draw(false);
    }
}

void ProgressBar::finish() {
    if (finished_) {
        return;
    }
    finished_ = true;
    if (enabled_) {
        draw(true);
        std::fputc('\n', stderr);
    }
}

void ProgressBar::draw(bool final) {
    constexpr int kWidth = 30;
    const double fraction = static_cast<double>(done_) / static_cast<double>(total_);
    const int filled = static_cast<int>(fraction * kWidth);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double remaining = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    const std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
    const std::string tail =
        final ? fmt::format("{:.1f} s", elapsed) : fmt::format("{:.1f} s left", remaining);
    fmt::print(stderr, "\r{} [{}] {}/{} {:3.0f}% {}   ", label_, bar, done_, total_,
               fraction * 100.0, tail);
    std::fflush(stderr);
}

}  // namespace granary
