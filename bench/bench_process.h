#pragma once
// Runs a program as a fresh process, as a user runs the CLI: the benchmarks time `granary`
// itself (its start, its default heap, its exit) against baselines measured in the same run.

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_timing.h"

extern char** environ;

namespace granary::bench {

/// Runs `program args...` and waits for it: wall time from spawn to exit and the child's CPU
/// time (user + system). Throws std::runtime_error when it cannot start or exits non-zero.
inline Times run_process(const std::string& program, const std::vector<std::string>& args) {
    std::vector<std::string> words = {program};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& w : words) {
        argv.push_back(w.data());
    }
    argv.push_back(nullptr);
    const auto start = Clock::now();
    pid_t pid = 0;
    if (posix_spawn(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
        throw std::runtime_error("cannot start " + program);
    }
    int status = 0;
    rusage usage{};
    if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw std::runtime_error(program + " " + (args.empty() ? "" : args.front()) + " failed");
    }
    const double wall = seconds_since(start);
    auto tv = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    return {wall, tv(usage.ru_utime) + tv(usage.ru_stime)};
}

}  // namespace granary::bench
