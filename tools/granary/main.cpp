// `granary`: the command line. Only this layer catches exceptions and chooses exit codes.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <malloc.h>

#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "tools/granary/command_table.h"

using granary::cli::ExitCode;

namespace {

int run(int argc, char** argv) {
    CLI::App app{"granary: fast, exact visualisation and measurement of DEM particle runs"};
    app.require_subcommand(1, 1);
    app.fallthrough(false);
    app.footer("Run 'granary <command> --help' for a command's options.");

    granary::cli::Action action;
    for (const auto& command : granary::cli::commands()) {
        CLI::App* sub = app.add_subcommand(std::string(command.name), std::string(command.help));
        auto run = command.setup(*sub);
        sub->callback([&action, run] { action = run; });
    }

    // An unknown first word is the most common slip: name it and suggest the closest command.
    if (argc > 1 && argv[1][0] != '-') {
        const std::string_view word = argv[1];
        bool known = false;
        std::vector<std::string_view> names;
        for (const auto& command : granary::cli::commands()) {
            known = known || command.name == word;
            names.push_back(command.name);
        }
        if (!known) {
            const auto suggestion = granary::cli::closest_command(word);
            granary::log::error(
                "unknown command '{}'{}; the commands are: {}", word,
                suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion),
                fmt::join(names, ", "));
            return ExitCode::kUsage;
        }
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        granary::log::error("{}", e.what());
        granary::log::info("run 'granary --help' for the commands and options");
        return ExitCode::kUsage;
    }

    try {
        return action();
    } catch (const granary::ValueError& e) {
        granary::log::error("{}", e.full_message());
        return ExitCode::kUsage;
    } catch (const granary::Error& e) {
        granary::log::error("{}", e.full_message());
        return ExitCode::kFailure;
    } catch (const std::exception& e) {
        granary::log::error("unexpected: {}", e.what());
        return ExitCode::kFailure;
    }
}

}  // namespace

int main(int argc, char** argv) {
    // Step-sized buffers are freed and allocated again for every step; left to its defaults
    // glibc hands them back to the system and the next step faults them in anew (about 5 µs a
    // 4 KiB page on the reference machine: a quarter of a conversion's time). Keep them.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    try {
        return run(argc, argv);
    } catch (...) {
        // Only reachable if setting up the command table itself fails.
        return ExitCode::kFailure;
    }
}
