#pragma once
// The subcommand table of `granary`: each entry declares its options on a CLI11 sub-app and
// returns the action to run after parsing, so parsing and --help are one declaration.

#include <CLI/CLI.hpp>

#include <functional>
#include <string_view>
#include <vector>

namespace granary::cli {

/// Exit codes of the granary command line.
enum ExitCode : int { kOk = 0, kFailure = 1, kUsage = 2 };

/// Runs a parsed command; returns its exit code.
using Action = std::function<int()>;

struct Command {
    std::string_view name;
    std::string_view help;
    /// Declares the command's options on `app` and returns what to run once parsed.
    Action (*setup)(CLI::App& app);
};

/// Every command, in help order.
const std::vector<Command>& commands();

/// The closest command name to `word` by edit distance, or empty if none is close.
std::string_view closest_command(std::string_view word);

Action setup_generate(CLI::App& app);
Action setup_demo(CLI::App& app);
Action setup_info(CLI::App& app);
Action setup_convert(CLI::App& app);
Action setup_pathlines(CLI::App& app);
Action setup_export(CLI::App& app);
Action setup_verify(CLI::App& app);
Action setup_compare(CLI::App& app);
Action setup_render(CLI::App& app);
Action setup_grid(CLI::App& app);
Action setup_streamlines(CLI::App& app);
Action setup_isosurface(CLI::App& app);

}  // namespace granary::cli
