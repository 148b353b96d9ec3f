#pragma once
// Running programs from tests as a user would: a shell command whose exit code and output are
// kept, or a program started in the background with its output to a log file.

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace granary::testing {

struct CommandRun {
    int rc = -1;  ///< the exit code, -1 when the command did not exit normally
    std::string output;
};

/// Runs `command` through the shell and keeps what it writes to stdout.
CommandRun run_command(const std::string& command);

/// Starts `program` with `args`, its stdout and stderr to `log`; the child's pid, or -1 (after
/// a test failure naming why) when it cannot start.
pid_t spawn_logged(const std::string& program, const std::vector<std::string>& args,
                   const std::filesystem::path& log);

}  // namespace granary::testing
