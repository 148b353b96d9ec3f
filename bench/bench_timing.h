#pragma once
// Timing shared by the store benchmarks: wall and CPU time of one measurement, and medians.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace granary::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// CPU time of all the process's threads.
inline double cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Wall time, and CPU time of all the process's threads, of one measurement.
struct Times {
    double wall = 0.0;
    double cpu = 0.0;
};

struct Stopwatch {
    Clock::time_point wall = Clock::now();
    double cpu = cpu_seconds();
    [[nodiscard]] Times elapsed() const { return {seconds_since(wall), cpu_seconds() - cpu}; }
};

}  // namespace granary::bench
