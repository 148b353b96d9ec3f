#pragma once
// A program run as a fresh process with what the grid benchmark reads off it: wall time, CPU time
// (user + system) and peak resident memory of the child alone (bench_process.h's run_process
// gives the first two; peak RSS needs the child's own rusage from wait4, since
// getrusage(RUSAGE_CHILDREN) keeps the largest of all children so far), its standard output
// kept in a file (the --json summary).

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_timing.h"

extern char** environ;

namespace granary::bench {

struct ProcessUsage {
    double wall = 0.0;          ///< s, spawn to exit
    double cpu = 0.0;           ///< s, user + system of the child
    double peak_rss_mib = 0.0;  ///< the child's largest resident set
};

/// Runs `program args...` with its standard output written to `stdout_file`, and waits for it.
/// Throws std::runtime_error when it cannot start or exits non-zero.
inline ProcessUsage run_measured(const std::string& program, const std::vector<std::string>& args,
                                 const std::filesystem::path& stdout_file) {
    std::vector<std::string> words = {program};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& w : words) {
        argv.push_back(w.data());
    }
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    const auto start = Clock::now();
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) {
        throw std::runtime_error("cannot start " + program);
    }
    int status = 0;
    rusage usage{};
    if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::string line;
        for (const auto& w : words) {
            line += w + " ";
        }
        throw std::runtime_error(line + "failed");
    }
    const double wall = seconds_since(start);
    auto tv = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    return {wall, tv(usage.ru_utime) + tv(usage.ru_stime),
            static_cast<double>(usage.ru_maxrss) / 1024.0};  // ru_maxrss is in KiB on Linux
}

}  // namespace granary::bench
