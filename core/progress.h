#pragma once
// A progress bar on stderr for work that takes more than a moment. It draws only when stderr is
// a terminal, so logs and CI output stay clean.

#include <chrono>
#include <cstdint>
#include <string>

namespace granary {

/// Counts units of work and redraws a one-line bar at most ten times a second.
class ProgressBar {
  public:
    ProgressBar(std::string label, std::uint64_t total, bool enabled = true);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    /// Records `units` more units done.
    void advance(std::uint64_t units = 1);
    /// Draws the final state and ends the line (also done by the destructor).
    void finish();

  private:
    void draw(bool final);

    std::string label_;
    std::uint64_t total_;
    std::uint64_t done_ = 0;
    bool enabled_;
    bool finished_ = false;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace granary
