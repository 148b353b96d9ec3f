#pragma once
// Timing shared by the benchmarks: wall and CPU time of one measurement, medians, and
// interleaved repetitions.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <functional>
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

/// Runs the measurements `reps` rounds, each round starting at a different one so that none
/// always follows the same other, and returns the median wall and CPU time of each. Each
/// function returns the times it measured (set-up outside its timed part is not counted).
inline std::vector<Times> interleaved(const std::vector<std::function<Times()>>& fns, int reps) {
    const std::size_t n = fns.size();
    std::vector<std::vector<double>> wall(n);
    std::vector<std::vector<double>> cpu(n);
    for (int r = 0; r < reps; ++r) {
        for (std::size_t k = 0; k < n; ++k) {
            const std::size_t i = (k + static_cast<std::size_t>(r)) % n;
            const Times t = fns[i]();
            wall[i].push_back(t.wall);
            cpu[i].push_back(t.cpu);
        }
    }
    std::vector<Times> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        out.push_back({median(wall[i]), median(cpu[i])});
    }
    return out;
}

}  // namespace granary::bench
