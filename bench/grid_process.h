#pragma once
// A program run as a fresh process with what the grid benchmark reads off it: wall time, CPU time
// (user + system) and peak resident memory of the child alone, its standard output kept in a file
// (the --json summary). bench_process.h's run_process gives the first two; the peak RSS comes
// through grid_rss_launcher (beside this benchmark), since a child the benchmark spawns itself
// reports the benchmark's own peak (see grid_rss_launcher.cpp).

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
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

/// Runs `program args...` through `launcher` (grid_rss_launcher) with its standard output
/// written to `stdout_file`, its report to `report_file`, and waits for it; `one_cpu` pins it to
/// one CPU. Throws std::runtime_error when it cannot start or exits non-zero.
inline ProcessUsage run_measured(const std::string& launcher, const std::string& program,
                                 const std::vector<std::string>& args,
                                 const std::filesystem::path& stdout_file,
                                 const std::filesystem::path& report_file, bool one_cpu = false) {
    std::vector<std::string> words = {launcher};
    if (one_cpu) {
        words.emplace_back("--one-cpu");
    }
    words.insert(words.end(), {report_file.string(), program});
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
    const int spawned =
        posix_spawn(&pid, launcher.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) {
        throw std::runtime_error("cannot start " + launcher);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::string line;
        for (std::size_t i = one_cpu ? 3 : 2; i < words.size(); ++i) {
            line += words[i] + " ";
        }
        throw std::runtime_error(line + "failed");
    }
    ProcessUsage u;
    u.wall = seconds_since(start);
    double rss_kib = 0.0, user = 0.0, system = 0.0;
    std::ifstream report(report_file);
    if (!(report >> rss_kib >> user >> system)) {
        throw std::runtime_error("no report in " + report_file.string());
    }
    u.cpu = user + system;
    u.peak_rss_mib = rss_kib / 1024.0;
    return u;
}

}  // namespace granary::bench
